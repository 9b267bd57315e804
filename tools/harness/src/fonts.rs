//! The pictures' typeface: DejaVu Sans, embedded through the `dejavu` crate, so `latency.png`,
//! the run GIFs and the benches' plots carry their text on a machine with no fonts installed.

use plotters::style::{FontStyle, register_font};
use std::sync::Once;

/// The family name the pictures ask plotters for.
pub const SANS: &str = "sans-serif";

/// Registers the embedded faces with plotters (once per process; later calls do nothing).
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Both are valid TrueType files shipped in the crate; a failure would leave text out.
        let regular = register_font(SANS, FontStyle::Normal, dejavu::sans::regular()).is_ok();
        let bold = register_font(SANS, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        debug_assert!(regular && bold, "the embedded DejaVu Sans did not parse");
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    #[test]
    fn text_is_drawn_with_the_embedded_font() {
        register();
        // A 120 x 30 white picture with one word on it: some pixels must turn dark.
        let mut buf = vec![255u8; 120 * 30 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (120, 30)).into_drawing_area();
            root.draw(&Text::new(
                "fonav",
                (4, 4),
                (SANS, 18).into_font().color(&BLACK),
            ))
            .expect("text drawn");
            root.present().expect("presented");
        }
        let dark = buf.chunks(3).filter(|p| p[0] < 128).count();
        // "fonav" at 18 px covers a few hundred pixels; none would be dark without a font.
        assert!(dark > 50, "{dark} dark pixels");
    }
}
