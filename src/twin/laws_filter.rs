//! Twin of `shaders/laws_filter.wgsl`: the 16 Laws 5x5 responses |F_vh|.

use super::common::clamp_coord;

/// The four 1-D Laws vectors: L5 level, E5 edge, S5 spot, R5 ripple.
pub const LAWS: [[i32; 5]; 4] = [
    [1, 4, 6, 4, 1],
    [-1, -2, 0, 2, 1],
    [-1, 0, 2, 0, -1],
    [1, -4, 6, -4, 1],
];

/// Rows each thread slides down (the plan's `seg_rows`).
pub const ROWS: u32 = 8;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        remove_mean,
        mean_area,
        seg_rows,
        segments,
        _p7,
    }
}

fn taps(k: &[i32; 5], a: [i32; 5]) -> i32 {
    k.iter().zip(a).map(|(k, a)| k * a).sum()
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], local_sum: &[u32], responses: &mut [u32]) {
    let plane = (p.width * p.height) as usize;
    let level = |x: i32, y: i32| -> i32 {
        let q = (clamp_coord(y, p.height) * p.width + clamp_coord(x, p.width)) as usize;
        let mut g = (channels[2 * q + 1] >> 24) as i32;
        if p.remove_mean == 1 {
            g -= (local_sum[q] / p.mean_area) as i32;
        }
        g
    };
    // The horizontal responses of row y at column x, one per vector h.
    let row = |x: i32, y: i32| -> [i32; 4] {
        let g = std::array::from_fn(|i| level(x + i as i32 - 2, y));
        LAWS.map(|k| taps(&k, g))
    };
    for t in 0..p.n {
        let x = (t % p.width) as i32;
        let y_start = (t / p.width) * p.seg_rows;
        let y_end = p.height.min(y_start + p.seg_rows);
        // Rows y − 2 ..= y + 2 of the pixel at y; row y + 2 enters each step.
        let mut rows = [[0i32; 4]; 5];
        for (j, r) in rows.iter_mut().take(4).enumerate() {
            *r = row(x, y_start as i32 + j as i32 - 2);
        }
        for y in y_start..y_end {
            rows[4] = row(x, y as i32 + 2);
            let q = (y * p.width) as usize + x as usize;
            for (v, k) in LAWS.iter().enumerate() {
                for h in 0..4 {
                    let f = taps(k, rows.map(|r| r[h]));
                    responses[(4 * v + h) * plane + q] = f.unsigned_abs();
                }
            }
            rows.rotate_left(1);
        }
    }
}
