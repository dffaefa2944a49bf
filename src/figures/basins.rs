//! The figure of `yawdyn basins`: the grid of initial states `(y(0), y'(0))`, each cell filled
//! with the colour of the attractor it reaches (one colour per label; diverged red, failed
//! pink), the legend naming each attractor's period or regime and its basin fraction ± its
//! sampling error, and the attractors' Poincaré points drawn on top (black dots: every point
//! of a cycle, the last point of a non-periodic attractor's first state).

use super::chart::{PlotError, Rgb, Series, Style};
use super::map::{CellGrid, DIVERGED, FAILED, draw_cells};
use crate::analysis::attractors::Attractor;
use crate::lyapunov::Regime;
use crate::output::basins::{AttractorRow, BasinCell};
use std::path::Path;

/// Stem of the basin figure.
pub const BASINS_FILE: &str = "basins";

/// Colours of the attractors with a response, in label order (qualitative, light enough for
/// the black Poincaré points to show on them).
const ATTRACTOR_COLOURS: [Rgb; 8] = [
    Rgb(166, 206, 227),
    Rgb(253, 191, 111),
    Rgb(178, 223, 138),
    Rgb(202, 178, 214),
    Rgb(255, 255, 153),
    Rgb(251, 154, 153),
    Rgb(31, 120, 180),
    Rgb(177, 89, 40),
];

/// What the basin figure draws.
#[derive(Debug, Clone)]
pub struct BasinsFigure<'a> {
    /// Title.
    pub title: String,
    /// The y(0) values, by index.
    pub y0: &'a [f64],
    /// The y'(0) values, by index.
    pub ydot0: &'a [f64],
    /// The states, in state order (`i = iv · ny + iy`).
    pub cells: &'a [BasinCell],
    /// The attractors, in label order.
    pub attractors: &'a [Attractor],
    /// Their rows (fractions).
    pub rows: &'a [AttractorRow],
}

/// The colour of each label: the palette in order for attractors with a response, red for
/// the diverged label, pink for the failed one.
pub fn label_colours(attractors: &[Attractor]) -> Vec<Rgb> {
    let mut k = 0;
    attractors
        .iter()
        .map(|a| match a.regime {
            Regime::Diverged => DIVERGED,
            Regime::Failed => FAILED,
            _ => {
                let c = ATTRACTOR_COLOURS[k % ATTRACTOR_COLOURS.len()];
                k += 1;
                c
            }
        })
        .collect()
}

/// Draws the basin figure of `b` into `path`.
pub fn basins(path: &Path, b: &BasinsFigure<'_>) -> Result<(), PlotError> {
    let colours = label_colours(b.attractors);
    let labels: Vec<String> = b.rows.iter().map(AttractorRow::describe).collect();
    let (mut px, mut py) = (Vec::new(), Vec::new());
    for a in b.attractors {
        for p in &a.points {
            px.push(p[0]);
            py.push(p[1]);
        }
    }
    let points = Series::new(
        px,
        py,
        Style::Points {
            color: Rgb(0, 0, 0),
            radius: 6,
        },
    )
    .with_label("Poincaré points");
    let g = CellGrid {
        title: &b.title,
        x_label: "y(0)",
        y_label: "y'(0)",
        x: b.y0,
        y: b.ydot0,
        x_log: false,
        y_log: false,
        bands: [None, None],
    };
    draw_cells(
        path,
        &g,
        "basins of attraction",
        b.cells.len(),
        |i| {
            let l = b.cells[i].label;
            (l, colours[l], labels[l].clone())
        },
        vec![points],
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::attractors::{Outcome, cluster};

    #[test]
    fn labels_and_colours() {
        let p = Outcome::of_response(Regime::Periodic, Some(3), &[[0.5, -0.25]; 6], -0.1, 0.5);
        let d = Outcome::failed(Regime::Diverged);
        let c = Outcome::of_response(Regime::Chaotic, None, &[[2.0, 1.0]; 3], 0.1, 2.0);
        let (att, _) = cluster(&[p, d, c], 1e-6);
        let col = label_colours(&att);
        assert_eq!(
            col,
            vec![ATTRACTOR_COLOURS[0], DIVERGED, ATTRACTOR_COLOURS[1]]
        );
        let rows: Vec<AttractorRow> = att.iter().map(|a| AttractorRow::of(a, 4)).collect();
        assert_eq!(rows[0].describe(), "A0: period 3, 25.0 ± 21.7 %");
        assert_eq!(rows[1].describe(), "A1: diverged, 25.0 ± 21.7 %");
        assert_eq!(rows[2].describe(), "A2: chaotic, 25.0 ± 21.7 %");
    }
}
