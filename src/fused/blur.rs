//! Ulrich & Nourbakhsh's 5x5 binomial blur of an RGB frame
//! (`twin::ulrich_blur`) in two passes over row strips: per output row, the
//! vertical sums of the five rows above and below (taps 1 4 6 4 1, rows
//! clamped to the frame) into one row of column sums, then the horizontal
//! sums of those (columns clamped) and the rounding. Every tap product and
//! sum is an integer, and clamping acts on the row and the column apart,
//! so the double sum in this order is the twin's sum of 25 products:
//! the blurred frame is the reference's, bit for bit (docs/SPEC.md,
//! "The fused CPU path").

use crate::twin::ulrich_blur::TAPS;
use rayon::prelude::*;

/// Blurs `rgb` (W x H, packed R | G<<8 | B<<16) into `out`.
pub fn binomial(rgb: &[u32], width: usize, height: usize, out: &mut Vec<u32>) {
    out.clear();
    out.resize(rgb.len(), 0);
    binomial_into(rgb, width, height, out);
}

/// The same into a slice of W·H words.
pub fn binomial_into(rgb: &[u32], width: usize, height: usize, out: &mut [u32]) {
    if rgb.is_empty() {
        return;
    }
    let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    out.par_chunks_mut(width).enumerate().for_each_init(
        // Column sums of R, G and B, two columns of padding either side.
        || vec![0u32; 3 * (width + 4)],
        |columns, (y, dst)| {
            let rows: [&[u32]; 5] = std::array::from_fn(|j| {
                let r = clamp(y as isize + j as isize - 2, height);
                &rgb[r * width..][..width]
            });
            let (r, rest) = columns.split_at_mut(width + 4);
            let (g, b) = rest.split_at_mut(width + 4);
            // One channel at a time: loops the compiler vectorises.
            for (k, col) in [&mut *r, &mut *g, &mut *b].into_iter().enumerate() {
                let shift = 8 * k as u32;
                for x in 0..width {
                    let mut acc = 0u32;
                    for (row, &t) in rows.iter().zip(&TAPS) {
                        acc += t * ((row[x] >> shift) & 255);
                    }
                    col[x + 2] = acc;
                }
                (col[0], col[1]) = (col[2], col[2]);
                (col[width + 2], col[width + 3]) = (col[width + 1], col[width + 1]);
            }
            let sum = |col: &[u32], x: usize| {
                let mut acc = 0u32;
                for (i, &t) in TAPS.iter().enumerate() {
                    acc += t * col[x + i];
                }
                (acc + 128) >> 8
            };
            for (x, d) in dst.iter_mut().enumerate() {
                *d = sum(r, x) | (sum(g, x) << 8) | (sum(b, x) << 16);
            }
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twin::ulrich_blur::{self, Params};

    /// Equal to the twin on random frames of odd, thin and tiny sizes
    /// (where every pixel is near a border and clamped on both axes).
    #[test]
    fn the_two_passes_equal_the_twin() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for (w, h) in [(1, 1), (1, 7), (7, 1), (2, 3), (5, 5), (37, 23), (64, 9)] {
            let rgb: Vec<u32> = (0..w * h)
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    (seed as u32) & 0x00ff_ffff
                })
                .collect();
            let p = Params {
                n: (w * h) as u32,
                width: w as u32,
                height: h as u32,
                ..Default::default()
            };
            let mut want = vec![0u32; w * h];
            ulrich_blur::run(&p, &rgb, &mut want);
            let mut got = Vec::new();
            binomial(&rgb, w, h, &mut got);
            assert_eq!(got, want, "{w}x{h}");
            // And the extremes: all white.
            let white = vec![0x00ff_ffffu32; w * h];
            ulrich_blur::run(&p, &white, &mut want);
            binomial(&white, w, h, &mut got);
            assert_eq!(got, want, "{w}x{h} white");
        }
    }
}
