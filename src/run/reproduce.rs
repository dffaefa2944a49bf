//! The config-reading parts of `yawdyn reproduce` and `yawdyn params --sea-states`: the
//! manifest (`configs/reproduce.toml`) parsed and checked into a
//! [`crate::reproduce::Manifest`], and Table 3 (`configs/sea_states.toml`) mapped through a
//! ship's F/f.

use crate::config::sea_state::{self, SeaState};
use crate::reproduce::Manifest;
use std::path::{Path, PathBuf};

/// The largest manifest read, bytes.
pub const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// Why a manifest is unusable: the message names the file and, for a parse error, the line
/// and column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ManifestLoadError(pub String);

/// A loaded manifest: its items' configs resolved against the manifest's folder.
#[derive(Debug, Clone)]
pub struct LoadedManifest {
    /// The manifest, checked.
    pub manifest: Manifest,
    /// The manifest's path as given.
    pub path: PathBuf,
    /// Its text (for the run record).
    pub text: String,
}

impl LoadedManifest {
    /// The config path of an item, resolved against the manifest's folder.
    pub fn config_path(&self, config: &Path) -> PathBuf {
        normalize(&self.path.parent().unwrap_or(Path::new(".")).join(config))
    }

    /// The manifest with every item's config replaced by [`LoadedManifest::config_path`] (for
    /// the report, which names the configs as a user would pass them).
    pub fn resolved(&self) -> Manifest {
        let mut m = self.manifest.clone();
        for s in &mut m.section {
            for i in &mut s.item {
                i.config = self.config_path(&i.config);
            }
        }
        m
    }
}

/// `a/b/../c` -> `a/c` (lexically; a leading `..` stays).
fn normalize(p: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out.iter().collect()
}

/// Reads, parses and checks a manifest; every item's config must be a file.
pub fn load_manifest(path: &Path) -> Result<LoadedManifest, ManifestLoadError> {
    let err = |m: String| ManifestLoadError(format!("{}: {m}", path.display()));
    let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
    if !meta.is_file() || meta.len() > MAX_MANIFEST_BYTES {
        return Err(err(format!(
            "not a regular file of at most {MAX_MANIFEST_BYTES} bytes"
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let manifest: Manifest = toml::from_str(&text).map_err(|e| {
        let src = crate::config::Source::new(path, &text);
        let (l, c) = e.span().map_or((1, 1), |s| src.line_col(s.start));
        ManifestLoadError(format!(
            "{}:{l}:{c}: {}",
            path.display(),
            e.message().trim()
        ))
    })?;
    manifest.validate().map_err(|e| err(e.0))?;
    let loaded = LoadedManifest {
        manifest,
        path: path.to_path_buf(),
        text,
    };
    for (s, i) in loaded.manifest.items() {
        let p = loaded.config_path(&i.config);
        if !p.is_file() {
            return Err(err(format!(
                "section `{}`, item `{}`: config {} is not a file",
                s.name,
                i.name,
                p.display()
            )));
        }
    }
    Ok(loaded)
}

/// One band of Table 3 mapped to a ship's forcing.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaStateRow {
    /// The band.
    pub state: SeaState,
    /// Wave amplitudes f = H/2 at the band's edges and representative height, metres.
    pub f_min: f64,
    /// See [`SeaStateRow::f_min`] (`None` for the open top band).
    pub f_max: Option<f64>,
    /// See [`SeaStateRow::f_min`] (`None` when the band has no representative height).
    pub f_rep: Option<f64>,
    /// Eq 17's forcing F = (F/f) f at the same heights.
    pub forcing_min: f64,
    /// See [`SeaStateRow::forcing_min`].
    pub forcing_max: Option<f64>,
    /// See [`SeaStateRow::forcing_min`].
    pub forcing_rep: Option<f64>,
}

/// Table 3 for a ship whose Eq 17 forcing per metre of wave amplitude is `f_per_f`
/// (`F = f_per_f · H / 2`, ERRATA 10).
pub fn sea_state_table(f_per_f: f64) -> Vec<SeaStateRow> {
    sea_state::sea_states()
        .into_iter()
        .map(|s| {
            let f = |h: f64| h / 2.0;
            SeaStateRow {
                f_min: f(s.height_min_m),
                f_max: s.height_max_m.map(f),
                f_rep: s.representative_height_m.map(f),
                forcing_min: f_per_f * f(s.height_min_m),
                forcing_max: s.height_max_m.map(|h| f_per_f * f(h)),
                forcing_rep: s.representative_height_m.map(|h| f_per_f * f(h)),
                state: s,
            }
        })
        .collect()
}

/// The columns of `sea_states.csv`.
pub const SEA_STATE_HEADER: [&str; 11] = [
    "band",
    "wmo_code",
    "height_min_m",
    "height_max_m",
    "representative_height_m",
    "f_min_m",
    "f_max_m",
    "f_representative_m",
    "F_min",
    "F_max",
    "F_representative",
];

/// `sea_states.csv`: one row per band (an open bound or a missing representative height is an
/// empty field).
pub fn sea_state_csv(rows: &[SeaStateRow]) -> Vec<u8> {
    let opt = |x: Option<f64>| x.map(crate::output::num).unwrap_or_default();
    crate::output::csv_bytes(
        &SEA_STATE_HEADER,
        rows.iter().map(|r| {
            vec![
                r.state.name.clone(),
                r.state.wmo_code.to_string(),
                crate::output::num(r.state.height_min_m),
                opt(r.state.height_max_m),
                opt(r.state.representative_height_m),
                crate::output::num(r.f_min),
                opt(r.f_max),
                opt(r.f_rep),
                crate::output::num(r.forcing_min),
                opt(r.forcing_max),
                opt(r.forcing_rep),
            ]
        }),
    )
}

/// The same table as text, aligned.
pub fn sea_state_text(rows: &[SeaStateRow], f_per_f: f64) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "Sea states (Table 3; configs/sea_states.toml), f = H/2, F = (F/f) f with F/f = {f_per_f:.6}\n"
    );
    let _ = writeln!(
        s,
        "  {:<11} {:>4}  {:>13}  {:>6}  {:>7}  {:>17}  {:>8}",
        "band", "code", "height (m)", "H_rep", "f (m)", "F range", "F(H_rep)"
    );
    let o = |x: Option<f64>, p: usize| x.map_or_else(|| "-".to_string(), |v| format!("{v:.p$}"));
    for r in rows {
        let height = match r.state.height_max_m {
            Some(h) => format!("{:.2} to {h:.2}", r.state.height_min_m),
            None => format!("above {:.2}", r.state.height_min_m),
        };
        let forcing = match r.forcing_max {
            Some(h) => format!("{:.4} to {h:.4}", r.forcing_min),
            None => format!("above {:.4}", r.forcing_min),
        };
        let _ = writeln!(
            s,
            "  {:<11} {:>4}  {:>13}  {:>6}  {:>7}  {:>17}  {:>8}",
            r.state.name,
            r.state.wmo_code,
            height,
            o(r.state.representative_height_m, 2),
            o(r.f_rep, 3),
            forcing,
            o(r.forcing_rep, 4)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_manifest_loads() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/reproduce.toml");
        let m = load_manifest(&p).unwrap();
        assert!(m.manifest.section.len() >= 10);
    }

    #[test]
    fn parse_errors_name_line_and_column() {
        let dir = std::env::temp_dir().join(format!("yawdyn-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.toml");
        std::fs::write(&p, "title = \"x\"\n[[section]]\nname = 3\n").unwrap();
        let e = load_manifest(&p).unwrap_err().0;
        assert!(e.contains("m.toml:3:8"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn paths_are_normalized() {
        assert_eq!(
            normalize(Path::new("configs/paper/../abkowitz/./t.toml")),
            PathBuf::from("configs/abkowitz/t.toml")
        );
        assert_eq!(normalize(Path::new("../x/../y")), PathBuf::from("../y"));
    }

    #[test]
    fn table3_columns() {
        let rows = sea_state_table(0.0716);
        assert_eq!(rows.len(), 9);
        assert!((rows[2].forcing_max.unwrap() - 0.0716 * 1.25 / 2.0).abs() < 1e-15);
        assert_eq!(rows[8].forcing_max, None);
        let csv = String::from_utf8(sea_state_csv(&rows)).unwrap();
        assert!(csv.starts_with("band,wmo_code,"));
        assert_eq!(csv.lines().count(), 10);
        let text = sea_state_text(&rows, 0.0716);
        assert!(text.contains("above 14.00"));
    }
}
