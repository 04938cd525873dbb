//! Twin of `shaders/ulrich_blur.wgsl`: 5x5 binomial blur of RGB8.

use super::common::clamp_coord;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        _p3,
    }
}

/// The binomial taps; their outer product sums to 256.
pub const TAPS: [u32; 5] = [1, 4, 6, 4, 1];

/// Runs every thread of the kernel.
pub fn run(p: &Params, rgb: &[u32], blurred: &mut [u32]) {
    for q in 0..p.n {
        let x = (q % p.width) as i32;
        let y = (q / p.width) as i32;
        let mut acc = [0u32; 3];
        for j in 0..5 {
            let row = clamp_coord(y + j - 2, p.height) * p.width;
            for i in 0..5 {
                let px = rgb[(row + clamp_coord(x + i - 2, p.width)) as usize];
                let k = TAPS[j as usize] * TAPS[i as usize];
                acc[0] += k * (px & 255);
                acc[1] += k * ((px >> 8) & 255);
                acc[2] += k * ((px >> 16) & 255);
            }
        }
        let c = acc.map(|a| (a + 128) >> 8);
        blurred[q as usize] = c[0] | (c[1] << 8) | (c[2] << 16);
    }
}
