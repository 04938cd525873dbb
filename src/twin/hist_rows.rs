//! Twin of `shaders/hist_rows.wgsl`: horizontal pass of the windowed
//! histograms, packed u16 pairs out.

use super::common::{clamp_coord, unpack_pair};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        pairs,
        radius,
        bins,
        seg_cols,
        segments,
    }
}

fn column(p: &Params, columns: &[u32], row: u32, x: i32) -> u32 {
    let xc = clamp_coord(x, p.width);
    unpack_pair(columns[(row * p.pairs + xc / 2) as usize], xc)
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, columns: &[u32], hist: &mut [u32]) {
    for t in 0..p.n {
        let seg = t % p.segments;
        let y = (t / p.segments) % p.height;
        let bin = t / (p.segments * p.height);
        let row = bin * p.height + y;
        let r = p.radius as i32;
        let x_start = seg * p.seg_cols;
        let x_end = p.width.min(x_start + p.seg_cols);
        let mut sum = 0u32;
        for j in (x_start as i32 - r)..=(x_start as i32 + r) {
            sum += column(p, columns, row, j);
        }
        let mut low = 0u32;
        for x in x_start..x_end {
            let at = (row * p.pairs + x / 2) as usize;
            if x % 2 == 0 {
                low = sum;
                if x + 1 == p.width {
                    hist[at] = low;
                }
            } else {
                hist[at] = low | (sum << 16);
            }
            sum = sum + column(p, columns, row, x as i32 + r + 1)
                - column(p, columns, row, x as i32 - r);
        }
    }
}
