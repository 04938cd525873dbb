//! Twin of `shaders/hist_columns.wgsl`: vertical pass of the windowed
//! histograms (column counts of 2r+1 rows, two columns to a thread).

use super::common::{channel_value, clamp_coord};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        pairs,
        radius,
        bins,
        seg_rows,
        segments,
        channel,
        range,
        _p10,
        _p11,
    }
}

/// The histogram bin of a channel value: floor(v * bins / range).
pub fn bin_of(v: u32, bins: u32, range: u32) -> u32 {
    v * bins / range
}

fn hit(p: &Params, channels: &[u32], x: u32, y: i32, bin: u32) -> u32 {
    let q = clamp_coord(y, p.height) * p.width + x;
    let word = channels[(2 * q + p.channel / 4) as usize];
    u32::from(bin_of(channel_value(word, p.channel), p.bins, p.range) == bin)
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], columns: &mut [u32]) {
    for t in 0..p.n {
        let pair = t % p.pairs;
        let seg = (t / p.pairs) % p.segments;
        let bin = t / (p.pairs * p.segments);
        let x0 = 2 * pair;
        let x1 = x0 + 1;
        let has1 = x1 < p.width;
        let r = p.radius as i32;
        let y_start = seg * p.seg_rows;
        let y_end = p.height.min(y_start + p.seg_rows);
        let (mut c0, mut c1) = (0u32, 0u32);
        for j in (y_start as i32 - r)..=(y_start as i32 + r) {
            c0 += hit(p, channels, x0, j, bin);
            if has1 {
                c1 += hit(p, channels, x1, j, bin);
            }
        }
        for y in y_start..y_end {
            columns[((bin * p.height + y) * p.pairs + pair) as usize] = c0 | (c1 << 16);
            let enter = y as i32 + r + 1;
            let leave = y as i32 - r;
            c0 = c0 + hit(p, channels, x0, enter, bin) - hit(p, channels, x0, leave, bin);
            if has1 {
                c1 = c1 + hit(p, channels, x1, enter, bin) - hit(p, channels, x1, leave, bin);
            }
        }
    }
}
