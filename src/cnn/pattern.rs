//! Pattern codes (7.6): a settled first layer as an integer.

use std::fmt;

use serde::{Deserialize, Serialize};

/// The steady-state pattern of the first layer: bit `c` is 1 when `y1` of cell `c` is positive,
/// with `c = N·(i−1) + (j−1)` for cell (i, j), row-major from the top-left (7.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Pattern {
    /// code = Σ bit_c · 2^c.
    pub code: u64,
    /// Grid rows M.
    pub rows: u8,
    /// Grid columns N.
    pub cols: u8,
}

impl Pattern {
    /// The pattern of first-layer outputs (or states) `y1`, row-major, length `rows·cols ≤ 64`.
    pub fn from_outputs(y1: &[f64], rows: usize, cols: usize) -> Self {
        debug_assert_eq!(y1.len(), rows * cols);
        let code = y1
            .iter()
            .enumerate()
            .filter(|(_, v)| **v > 0.0)
            .fold(0u64, |acc, (c, _)| acc | (1u64 << c));
        Self {
            code,
            rows: rows as u8,
            cols: cols as u8,
        }
    }

    /// Whether cell (i, j), 1-based as in the chapter, is on (y1 > 0).
    pub fn cell(&self, i: usize, j: usize) -> bool {
        let c = self.cols as usize * (i - 1) + (j - 1);
        self.code >> c & 1 == 1
    }

    /// The complementary pattern (every cell flipped).
    pub fn complement(&self) -> Self {
        let n = self.rows as u32 * self.cols as u32;
        let mask = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        Self {
            code: !self.code & mask,
            ..*self
        }
    }
}

impl fmt::Display for Pattern {
    /// The grid as rows of `#` (on) and `.` (off).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 1..=self.rows as usize {
            if i > 1 {
                writeln!(f)?;
            }
            for j in 1..=self.cols as usize {
                f.write_str(if self.cell(i, j) { "#" } else { "." })?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_order_is_row_major_from_the_top_left() {
        // Top two rows on: cells 0..8 → 255, one of the chapter's four patterns.
        let mut y = [-1.0; 16];
        y[..8].fill(1.0);
        let p = Pattern::from_outputs(&y, 4, 4);
        assert_eq!(p.code, 255);
        assert!(p.cell(1, 1) && p.cell(2, 4) && !p.cell(3, 1));
        assert_eq!(p.complement().code, 65280);
        // Left two columns on: 0b0011 per row → 13107.
        let y: Vec<f64> = (0..16)
            .map(|c| if c % 4 < 2 { 1.0 } else { -1.0 })
            .collect();
        assert_eq!(Pattern::from_outputs(&y, 4, 4).code, 13107);
        assert_eq!(Pattern::from_outputs(&y, 4, 4).complement().code, 52428);
        // C(1,4) is bit 3 and C(4,1) is bit 12.
        let mut y = [-1.0; 16];
        y[3] = 1.0;
        assert!(Pattern::from_outputs(&y, 4, 4).cell(1, 4));
        assert_eq!(
            Pattern::from_outputs(&y, 4, 4).to_string(),
            "...#\n....\n....\n...."
        );
    }

    #[test]
    fn sixty_four_cells_fit() {
        let y = [1.0; 64];
        let p = Pattern::from_outputs(&y, 8, 8);
        assert_eq!(p.code, u64::MAX);
        assert_eq!(p.complement().code, 0);
    }
}
