//! Twin of `shaders/outlier_count.wgsl`: per pixel, the number of features
//! outside their [lo, hi] interval.

use super::common::unpack_pair;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        pairs,
        planes,
        packed,
        fence_base,
        accumulate,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, features: &[u32], refdata: &[u32], count: &mut [u32]) {
    for q in 0..p.n {
        let x = q % p.width;
        let y = q / p.width;
        let mut c = if p.accumulate == 1 {
            count[q as usize]
        } else {
            0
        };
        for f in 0..p.planes {
            let v = if p.packed == 1 {
                unpack_pair(features[((f * p.height + y) * p.pairs + x / 2) as usize], x)
            } else {
                features[(f * p.n + q) as usize]
            };
            let lo = refdata[(p.fence_base + 2 * f) as usize];
            let hi = refdata[(p.fence_base + 2 * f + 1) as usize];
            if v < lo || v > hi {
                c += 1;
            }
        }
        count[q as usize] = c;
    }
}
