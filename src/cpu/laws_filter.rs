//! Twin of `shaders/laws_filter.wgsl`: the 16 Laws 5x5 responses |F_vh|.

use super::common::clamp_coord;

/// The four 1-D Laws vectors: L5 level, E5 edge, S5 spot, R5 ripple.
pub const LAWS: [[i32; 5]; 4] = [
    [1, 4, 6, 4, 1],
    [-1, -2, 0, 2, 1],
    [-1, 0, 2, 0, -1],
    [1, -4, 6, -4, 1],
];

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        remove_mean,
        mean_area,
        _p5,
        _p6,
        _p7,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], local_sum: &[u32], responses: &mut [u32]) {
    let level = |x: i32, y: i32| -> i32 {
        let q = (clamp_coord(y, p.height) * p.width + clamp_coord(x, p.width)) as usize;
        let mut g = (channels[2 * q + 1] >> 24) as i32;
        if p.remove_mean == 1 {
            g -= (local_sum[q] / p.mean_area) as i32;
        }
        g
    };
    for q in 0..p.n {
        let x = (q % p.width) as i32;
        let y = (q / p.width) as i32;
        let mut rows = [[0i32; 5]; 4];
        for j in 0..5 {
            let mut a = [0i32; 4];
            for i in 0..5 {
                let g = level(x + i - 2, y + j - 2);
                for h in 0..4 {
                    a[h] += LAWS[h][i as usize] * g;
                }
            }
            for h in 0..4 {
                rows[h][j as usize] = a[h];
            }
        }
        for v in 0..4 {
            for h in 0..4 {
                let mut f = 0i32;
                for j in 0..5 {
                    f += LAWS[v][j] * rows[h][j];
                }
                responses[(4 * v + h) * p.n as usize + q as usize] = f.unsigned_abs();
            }
        }
    }
}
