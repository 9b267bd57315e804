//! An RGB picture in memory with 8×8 bitmap text (`font8x8`): the contact sheet and its cells.

use super::CAPTION_LINES;
use crate::error::CliError;
use plotters::prelude::*;
use std::path::Path;

/// `text` broken into lines of at most `width` characters (at spaces where it can, and at
/// every `\n`), at most [`CAPTION_LINES`], the last ending in `..` when some was left off.
pub(super) fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(3);
    let mut lines: Vec<String> = Vec::new();
    for para in text.lines() {
        let mut line = String::new();
        for word in para.split_whitespace() {
            let mut word: Vec<char> = word.chars().collect();
            loop {
                let used = line.chars().count();
                let gap = usize::from(used > 0);
                if used + gap + word.len() <= width {
                    if gap == 1 {
                        line.push(' ');
                    }
                    line.extend(word.iter());
                    break;
                }
                if used > 0 {
                    lines.push(std::mem::take(&mut line));
                    continue;
                }
                // A word longer than a line: break it.
                let rest = word.split_off(width);
                lines.push(word.iter().collect());
                word = rest;
            }
        }
        lines.push(line);
    }
    while lines.last().is_some_and(String::is_empty) {
        lines.pop();
    }
    if lines.len() > CAPTION_LINES {
        lines.truncate(CAPTION_LINES);
        let last = &mut lines[CAPTION_LINES - 1];
        let keep: String = last.chars().take(width - 2).collect();
        *last = keep + "..";
    }
    lines
}

/// An RGB picture in memory: the sheet and its cells.
pub(crate) struct Image {
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Row-major RGB bytes.
    pub(crate) rgb: Vec<u8>,
}

impl Image {
    pub(super) fn new(width: u32, height: u32, colour: [u8; 3]) -> Self {
        Self {
            width,
            height,
            rgb: colour.repeat((width * height) as usize),
        }
    }

    /// The colour at (x, y).
    #[cfg(test)]
    pub(crate) fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * self.width + x) * 3) as usize;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Paints a rectangle, clipped to the picture.
    pub(super) fn fill_rect(&mut self, x: u32, y: u32, w: u32, h: u32, colour: [u8; 3]) {
        for yy in y..(y + h).min(self.height) {
            for xx in x..(x + w).min(self.width) {
                let i = ((yy * self.width + xx) * 3) as usize;
                self.rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    }

    /// A one-pixel frame just inside the rectangle.
    pub(super) fn outline(&mut self, x: u32, y: u32, w: u32, h: u32, colour: [u8; 3]) {
        self.fill_rect(x, y, w, 1, colour);
        self.fill_rect(x, y + h - 1, w, 1, colour);
        self.fill_rect(x, y, 1, h, colour);
        self.fill_rect(x + w - 1, y, 1, h, colour);
    }

    /// Copies `src` with its top-left corner at (x, y), clipped to the picture.
    pub(super) fn blit(&mut self, x: u32, y: u32, src: &Image) {
        let w = src.width.min(self.width.saturating_sub(x)) as usize;
        for row in 0..src.height.min(self.height.saturating_sub(y)) {
            let from = (row * src.width * 3) as usize;
            let to = (((y + row) * self.width + x) * 3) as usize;
            self.rgb[to..to + 3 * w].copy_from_slice(&src.rgb[from..from + 3 * w]);
        }
    }

    /// Draws `text` in 8×8 glyphs magnified `scale` times, its top-left corner at (x, y).
    pub(super) fn text(&mut self, x: u32, y: u32, text: &str, scale: u32, colour: [u8; 3]) {
        for (k, c) in fold(text).chars().enumerate() {
            let gx = x + k as u32 * 8 * scale;
            for (row, bits) in glyph(c).iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        self.fill_rect(
                            gx + col * scale,
                            y + row as u32 * scale,
                            scale,
                            scale,
                            colour,
                        );
                    }
                }
            }
        }
    }

    /// Writes the picture as a PNG.
    pub(super) fn save_png(&self, path: &Path) -> Result<(), CliError> {
        let err = |e: String| CliError::Run(format!("writing {}: {e}", path.display()));
        let root = BitMapBackend::new(path, (self.width, self.height)).into_drawing_area();
        let pixels = BitMapElement::with_ref((0, 0), (self.width, self.height), &self.rgb)
            .ok_or_else(|| err("bad pixel buffer".into()))?;
        root.draw(&pixels).map_err(|e| err(format!("{e:?}")))?;
        root.present().map_err(|e| err(format!("{e:?}")))
    }
}

/// Common typography the glyph tables lack, in ASCII.
fn fold(text: &str) -> String {
    text.replace('→', "->")
        .replace('←', "<-")
        .replace('…', "...")
        .replace(['–', '—'], "-")
        .replace('≥', ">=")
        .replace('≤', "<=")
}

/// The 8×8 glyph of `c` (row by row, least significant bit leftmost); `?` where there is none.
fn glyph(c: char) -> [u8; 8] {
    use font8x8::legacy::{BASIC_LEGACY, LATIN_LEGACY};
    let u = c as usize;
    match u {
        0x20..0x7F => BASIC_LEGACY[u],
        0xA0..0x100 => LATIN_LEGACY[u - 0xA0],
        _ => BASIC_LEGACY[usize::from(b'?')],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captions_wrap_at_spaces_and_stop_at_three_lines() {
        assert_eq!(
            wrap("crossing 0017: at fault", 12),
            ["crossing", "0017: at", "fault"]
        );
        assert_eq!(wrap("a\nb", 10), ["a", "b"]);
        assert_eq!(wrap("abcdefghij", 4), ["abcd", "efgh", "ij"]);
        let long = wrap("one two three four five six seven", 9);
        assert_eq!(long, ["one two", "three", "four fi.."]);
        assert!(wrap("", 10).is_empty());
    }

    #[test]
    fn glyphs_cover_ascii_and_fold_arrows() {
        assert_ne!(glyph('A'), [0; 8]);
        assert_eq!(glyph(' '), [0; 8]);
        assert_eq!(glyph('\u{2603}'), glyph('?'));
        assert_eq!(fold("a → b"), "a -> b");
    }
}
