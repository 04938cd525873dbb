//! Ulrich & Nourbakhsh's 5x5 binomial blur of an RGB frame
//! (`cpu::ulrich_blur`) in two passes over row strips: per output row, the
//! vertical sums of the five rows above and below (taps 1 4 6 4 1, rows
//! clamped to the frame) into one row of column sums, then the horizontal
//! sums of those (columns clamped) and the rounding. Every tap product and
//! sum is an integer, and clamping acts on the row and the column apart,
//! so the double sum in this order is the twin's sum of 25 products:
//! the blurred frame is the reference's, bit for bit (docs/SPEC.md,
//! "The fused CPU path").

use crate::cpu::ulrich_blur::TAPS;
use rayon::prelude::*;

/// Blurs `rgb` (W x H, packed R | G<<8 | B<<16) into `out`.
pub fn binomial(rgb: &[u32], width: usize, height: usize, out: &mut Vec<u32>) {
    out.clear();
    out.resize(rgb.len(), 0);
    if rgb.is_empty() {
        return;
    }
    let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    out.par_chunks_mut(width).enumerate().for_each_init(
        // Column sums, two columns of padding either side.
        || vec![[0u32; 3]; width + 4],
        |columns, (y, dst)| {
            let rows: [&[u32]; 5] = std::array::from_fn(|j| {
                let r = clamp(y as isize + j as isize - 2, height);
                &rgb[r * width..][..width]
            });
            for (x, col) in columns[2..width + 2].iter_mut().enumerate() {
                let mut acc = [0u32; 3];
                for (row, &t) in rows.iter().zip(&TAPS) {
                    let px = row[x];
                    acc[0] += t * (px & 255);
                    acc[1] += t * ((px >> 8) & 255);
                    acc[2] += t * ((px >> 16) & 255);
                }
                *col = acc;
            }
            for i in 0..2 {
                columns[i] = columns[2];
                columns[width + 2 + i] = columns[width + 1];
            }
            for (x, d) in dst.iter_mut().enumerate() {
                let mut acc = [0u32; 3];
                for (i, &t) in TAPS.iter().enumerate() {
                    let col = columns[x + i];
                    for k in 0..3 {
                        acc[k] += t * col[k];
                    }
                }
                let [r, g, b] = acc.map(|a| (a + 128) >> 8);
                *d = r | (g << 8) | (b << 16);
            }
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::ulrich_blur::{self, Params};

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
