//! Twin of `shaders/cnn_expand.wgsl`: the convolutional classifier's cell
//! logits to per-pixel counts, one thread a pixel: the logit of the
//! pixel's cell as `2^30 − logit` (|logit| < 2^26, so 2^29 < count <
//! 3·2^29), which the mask kernel thresholds at `2^30 − threshold`: floor
//! where logit ≥ threshold, as for the tree scores.

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        grid_width,
        cell,
    }
}

/// The count of a logit.
pub const OFFSET: i32 = 1 << 30;

/// Runs every thread of the kernel.
pub fn run(p: &Params, logits: &[u32], count: &mut [u32]) {
    for q in 0..p.n {
        let (x, y) = (q % p.width, q / p.width);
        let logit = logits[((y / p.cell) * p.grid_width + x / p.cell) as usize] as i32;
        count[q as usize] = (OFFSET - logit) as u32;
    }
}
