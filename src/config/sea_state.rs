//! Table 3's sea states, from `configs/sea_states.toml` (embedded in the binary).

use serde::{Deserialize, Serialize};

/// The shipped table, `configs/sea_states.toml`.
pub const SEA_STATES_TOML: &str = include_str!("../../configs/sea_states.toml");

/// One band of Table 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeaState {
    /// Name, lower case with hyphens ("very-rough").
    pub name: String,
    /// WMO sea-state code.
    pub wmo_code: u32,
    /// Lower bound of the wave height, metres.
    pub height_min_m: f64,
    /// Upper bound of the wave height, metres (none for the open top band).
    pub height_max_m: Option<f64>,
    /// Height used when a config gives none, metres.
    pub representative_height_m: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table {
    sea_state: Vec<SeaState>,
}

/// All bands, in order of increasing height.
pub fn sea_states() -> Vec<SeaState> {
    // The embedded table is checked by a unit test.
    toml::from_str::<Table>(SEA_STATES_TOML)
        .map(|t| t.sea_state)
        .unwrap_or_default()
}

/// Looks up a band by name (case-insensitive; spaces, hyphens and underscores are equivalent).
pub fn find(name: &str) -> Option<SeaState> {
    let norm = |s: &str| s.to_ascii_lowercase().replace([' ', '_'], "-");
    let n = norm(name);
    sea_states().into_iter().find(|s| norm(&s.name) == n)
}

/// The names, for error messages.
pub fn names() -> Vec<String> {
    sea_states().into_iter().map(|s| s.name).collect()
}

impl SeaState {
    /// Whether a wave height lies in this band (bounds inclusive).
    pub fn contains(&self, h: f64) -> bool {
        h >= self.height_min_m && self.height_max_m.is_none_or(|m| h <= m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_parses_and_is_ordered() {
        let t = toml::from_str::<Table>(SEA_STATES_TOML).unwrap().sea_state;
        assert_eq!(t.len(), 9);
        for w in t.windows(2) {
            assert_eq!(w[0].height_max_m, Some(w[1].height_min_m));
        }
        for s in &t {
            if let Some(h) = s.representative_height_m {
                assert!(s.contains(h), "{}", s.name);
            }
        }
        assert!(find("Very rough").is_some());
        assert!(find("very_high").is_some());
        assert!(find("stormy").is_none());
    }

    #[test]
    fn table3_forcing_column() {
        // Table 3's F column is alpha2 * H / 2 with alpha2 = 0.0716 (ERRATA 10), printed to two
        // significant figures at each band edge.
        let printed = [0.0036, 0.018, 0.045, 0.09, 0.14, 0.21, 0.32, 0.5];
        let t = sea_states();
        for (s, &p) in t.iter().zip(&printed) {
            let f = 0.0716 * s.height_max_m.unwrap() / 2.0;
            let rel = (f - p).abs() / p;
            assert!(rel < 0.03, "{}: {f} vs printed {p}", s.name);
        }
    }
}
