//! Twin of `shaders/hist_distance.wgsl`: exact L1 distance of each window
//! histogram to the bottom histogram, D = sum_b |c_b * 65536 - q_b * area|.

use super::common::unpack_pair;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        pairs,
        bins,
        area,
        ref_base,
        _p7,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, hist: &[u32], refdata: &[u32], distance: &mut [u32]) {
    for q in 0..p.n {
        let x = q % p.width;
        let y = q / p.width;
        let mut d = 0u32;
        for b in 0..p.bins {
            let front =
                unpack_pair(hist[((b * p.height + y) * p.pairs + x / 2) as usize], x) * 65536;
            let bottom = refdata[(p.ref_base + b) as usize] * p.area;
            d += front.max(bottom) - front.min(bottom);
        }
        distance[q as usize] = d;
    }
}
