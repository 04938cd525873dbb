//! Twin of `shaders/laws_outliers.wgsl`: the fused front test of the Laws
//! maps from the energies' column sums (box rows, combine and outlier count
//! in one pass, no energy or map plane).

use super::common::clamp_coord;
use super::laws_combine::{ratio256, PAIRS};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        radius,
        seg_cols,
        segments,
        plane_size,
        normalise,
        fence_base,
        accumulate,
        _p10,
        _p11,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, columns: &[u32], refdata: &[u32], count: &mut [u32]) {
    for t in 0..p.n {
        let seg = t % p.segments;
        let y = t / p.segments;
        let row = y * p.width;
        let r = p.radius as i32;
        let x_start = seg * p.seg_cols;
        let x_end = p.width.min(x_start + p.seg_cols);
        let column = |i: usize, x: i32| {
            columns[i * p.plane_size as usize + (row + clamp_coord(x, p.width)) as usize]
        };
        let mut e = [0u32; 16];
        for j in (x_start as i32 - r)..=(x_start as i32 + r) {
            for (i, e) in e.iter_mut().enumerate() {
                *e += column(i, j);
            }
        }
        for x in x_start..x_end {
            let q = (row + x) as usize;
            let mut c = if p.accumulate == 1 { count[q] } else { 0 };
            for (k, [a, b]) in PAIRS.iter().enumerate() {
                let mut m = e[*a as usize] + e[*b as usize];
                if p.normalise == 1 {
                    m = ratio256(m, e[0]);
                }
                let f = (p.fence_base + 2 * k as u32) as usize;
                c += u32::from(m < refdata[f] || m > refdata[f + 1]);
            }
            count[q] = c;
            let (enter, leave) = (x as i32 + r + 1, x as i32 - r);
            for (i, e) in e.iter_mut().enumerate() {
                *e = *e + column(i, enter) - column(i, leave);
            }
        }
    }
}
