//! Twin of `shaders/window_stats.wgsl`: the window's mean (1/16 unit),
//! standard deviation (1/16 unit, about the floored mean) and entropy
//! (1/65536 bit) per pixel of one channel.

use super::common::{isqrt, unpack_pair};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        pairs,
        bins,
        area,
        sum_base,
        sq_base,
        height,
    }
}

/// Mean, deviation and entropy from the window sums and the bin counts.
pub fn stats(
    area: u32,
    s1: u32,
    s2: u32,
    counts: impl Iterator<Item = u32>,
    nlogn: &[u32],
) -> [u32; 3] {
    let mut acc = 0u32;
    for c in counts {
        acc += nlogn[c as usize];
    }
    let total = nlogn[area as usize];
    let entropy = total.saturating_sub(acc) / area;
    let mean16 = (16 * s1) / area;
    let m = s1 / area;
    let centred = (s2 + area * m * m) - 2 * m * s1;
    let std16 = isqrt((256 * centred) / area);
    [mean16, std16, entropy]
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, hist: &[u32], sums: &[u32], nlogn: &[u32], out: &mut [u32]) {
    for q in 0..p.n {
        let x = q % p.width;
        let y = q / p.width;
        let counts = (0..p.bins)
            .map(|b| unpack_pair(hist[((b * p.height + y) * p.pairs + x / 2) as usize], x));
        let s1 = sums[(p.sum_base + q) as usize];
        let s2 = sums[(p.sq_base + q) as usize];
        let [mean16, std16, entropy] = stats(p.area, s1, s2, counts, nlogn);
        let n = p.n as usize;
        out[q as usize] = mean16;
        out[n + q as usize] = std16;
        out[2 * n + q as usize] = entropy;
    }
}
