//! The caption image the pattern panel shows for a controller without a Turing pattern.

use foxglove::messages::RawImage;

use super::scene::{rover_mono8, PATTERN_LINE};

/// A 5 × 7 pixel font for the captions of [`note_image`]: the letters of the controllers'
/// names and of "has no Turing pattern" (rows top to bottom, bit 4 the leftmost pixel); any
/// other character is left blank.
fn glyph(c: char) -> [u8; 7] {
    match c {
        'a' => [0, 0, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111],
        'b' => [
            0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110,
        ],
        'c' => [0, 0, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110],
        'd' => [
            0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111,
        ],
        'e' => [0, 0, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110],
        'g' => [0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110],
        'h' => [
            0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001,
        ],
        'i' => [0b00100, 0, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110],
        'm' => [0, 0, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001],
        'n' => [0, 0, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001],
        'o' => [0, 0, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110],
        'p' => [0, 0, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000],
        'r' => [0, 0, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000],
        's' => [0, 0, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110],
        't' => [
            0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110,
        ],
        'u' => [0, 0, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101],
        'T' => [
            0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100,
        ],
        '-' => [0, 0, 0, 0b01110, 0, 0, 0],
        _ => [0; 7],
    }
}

/// A caption as a mono8 image, black letters on white framed by one-pixel lines of
/// `PATTERN_LINE` grey: what the pattern panel shows for a controller without a pattern,
/// so that it says so instead of waiting for images. One line of text per entry of `lines`.
pub(crate) fn note_image(time_ns: u64, lines: &[&str]) -> RawImage {
    const MARGIN: usize = 3;
    const GAP: usize = 3;
    let chars = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    let width = 2 * MARGIN + (chars * 6).saturating_sub(1);
    let height = 2 * MARGIN + (lines.len() * (7 + GAP)).saturating_sub(GAP);
    let mut data = vec![255u8; width * height];
    for (n, line) in lines.iter().enumerate() {
        let top = MARGIN + n * (7 + GAP);
        for (k, c) in line.chars().enumerate() {
            let left = MARGIN + k * 6;
            for (dy, bits) in glyph(c).iter().enumerate() {
                for dx in 0..5 {
                    if bits & (0b10000 >> dx) != 0 {
                        data[(top + dy) * width + left + dx] = 0;
                    }
                }
            }
        }
    }
    for x in 0..width {
        data[x] = PATTERN_LINE;
        data[(height - 1) * width + x] = PATTERN_LINE;
    }
    for y in 0..height {
        data[y * width] = PATTERN_LINE;
        data[y * width + width - 1] = PATTERN_LINE;
    }
    rover_mono8(time_ns, width, height, data)
}

/// The caption [`note_image`] draws for a controller without a Turing pattern.
pub(crate) fn no_pattern_lines(controller: &str) -> [&str; 4] {
    [controller, "has no", "Turing", "pattern"]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_note_image_writes_its_caption_in_black_on_white_in_a_grey_frame() {
        let lines = no_pattern_lines("random-motor");
        let img = note_image(7, &lines);
        let (w, h) = (img.width as usize, img.height as usize);
        // 12 characters of 5 px and 1 px apart, 3 px margins; 4 lines of 7 px, 3 px apart.
        assert_eq!((w, h), (6 + 12 * 6 - 1, 6 + 4 * 10 - 3));
        assert_eq!(img.encoding, "mono8");
        assert_eq!(img.data.len(), w * h);
        let px = |x: usize, y: usize| img.data[y * w + x];
        assert!((0..w).all(|x| px(x, 0) == PATTERN_LINE && px(x, h - 1) == PATTERN_LINE));
        assert!((0..h).all(|y| px(0, y) == PATTERN_LINE && px(w - 1, y) == PATTERN_LINE));
        let black = img.data.iter().filter(|&&v| v == 0).count();
        assert!(black > 100, "{black} black pixels");
        assert!(img
            .data
            .iter()
            .all(|&v| v == 0 || v == 255 || v == PATTERN_LINE));
        // The T of "Turing": the top bar of the third line's first glyph.
        let top = 3 + 2 * 10;
        assert!((3..8).all(|x| px(x, top) == 0));
    }
}
