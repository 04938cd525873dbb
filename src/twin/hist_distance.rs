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
        let mut window = [0u32; 32];
        for (b, c) in window.iter_mut().enumerate().take(p.bins as usize) {
            *c = unpack_pair(
                hist[((b as u32 * p.height + y) * p.pairs + x / 2) as usize],
                x,
            );
        }
        let bottom = &refdata[p.ref_base as usize..][..p.bins as usize];
        distance[q as usize] = l1(&window[..p.bins as usize], bottom, p.area);
    }
}

/// D = Σ_b |c_b·65536 − q_b·area| of window counts c against the bottom
/// histogram q (in 1/65536, Σq at most 65536 + bins/2 from rounding):
/// below 65536·961 + (65536 + 16)·961 < 2^27.
pub fn l1(window: &[u32], bottom: &[u32], area: u32) -> u32 {
    let mut d = 0u32;
    for (&c, &q) in window.iter().zip(bottom) {
        let (front, bottom) = (c * 65536, q * area);
        d += front.max(bottom) - front.min(bottom);
    }
    d
}
