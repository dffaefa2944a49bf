//! The embedded font for PNG/SVG text: DejaVu Sans (Bitstream Vera license; DejaVu changes
//! public domain), from the `dejavu` crate, so that figures render identically on machines
//! without any system fonts.

use std::sync::Once;

static REGISTER: Once = Once::new();

/// Registers DejaVu Sans as plotters' `"sans-serif"` family (normal and bold). Idempotent; call
/// before drawing the first chart.
pub fn ensure_font() {
    REGISTER.call_once(|| {
        use plotters::style::{FontStyle, register_font};
        // Registration can only fail for invalid font data, which the tests exercise.
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
        let _ = register_font("sans-serif", FontStyle::Italic, dejavu::sans::oblique());
    });
}
