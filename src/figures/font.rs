//! The embedded font for PNG and SVG text: DejaVu Sans (Bitstream Vera license; DejaVu changes
//! public domain), from the `dejavu` crate, so that figures render identically on machines
//! without any system fonts. [`super::chart`] sets every string itself with ab_glyph from these
//! bytes (plotters draws no text, so it needs none of its font features); an SVG names the same
//! family in its `<text>` elements.

/// The bytes of DejaVu Sans (regular).
pub fn sans() -> &'static [u8] {
    dejavu::sans::regular()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_embedded_font_parses() {
        use ab_glyph::Font;
        let f = ab_glyph::FontRef::try_from_slice(super::sans()).unwrap();
        assert!(f.glyph_id('Ω').0 != 0, "Ω has a glyph");
    }
}
