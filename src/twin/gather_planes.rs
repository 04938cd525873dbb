//! Twin of `shaders/gather_planes.wgsl`: copies a run of feature planes
//! (u32 planes or packed u16 pairs) into the per-pixel feature vector of
//! one band of rows (the `n` pixels from pixel `first`), plane-major, at
//! plane `dst_plane`.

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
        dst_plane,
        first,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, features: &[u32], vector: &mut [u32]) {
    let pixels = p.width * p.height;
    for t in 0..p.n {
        let q = p.first + t;
        let x = q % p.width;
        let y = q / p.width;
        for f in 0..p.planes {
            let v = if p.packed == 1 {
                unpack_pair(features[((f * p.height + y) * p.pairs + x / 2) as usize], x)
            } else {
                features[(f * pixels + q) as usize]
            };
            vector[((p.dst_plane + f) * p.n + t) as usize] = v;
        }
    }
}
