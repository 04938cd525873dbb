//! Twin of `shaders/mask.wgsl`: 255 floor / 0 obstacle, four bytes a word.

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        pixels,
        max_outliers,
        _p3,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, count: &[u32], mask: &mut [u32]) {
    for w in 0..p.n {
        let mut word = 0u32;
        for k in 0..4 {
            let q = 4 * w + k;
            if q < p.pixels && count[q as usize] <= p.max_outliers {
                word |= 255 << (8 * k);
            }
        }
        mask[w as usize] = word;
    }
}
