//! Twin of `shaders/sobel.wgsl`: integer Sobel gradient magnitude.

use super::common::{clamp_coord, isqrt};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        _p3,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], gradient: &mut [u32]) {
    let grey = |x: i32, y: i32| -> i32 {
        let q = clamp_coord(y, p.height) * p.width + clamp_coord(x, p.width);
        (channels[(2 * q + 1) as usize] >> 24) as i32
    };
    for q in 0..p.n {
        let x = (q % p.width) as i32;
        let y = (q / p.width) as i32;
        let gx = (grey(x + 1, y - 1) + 2 * grey(x + 1, y) + grey(x + 1, y + 1))
            - (grey(x - 1, y - 1) + 2 * grey(x - 1, y) + grey(x - 1, y + 1));
        let gy = (grey(x - 1, y + 1) + 2 * grey(x, y + 1) + grey(x + 1, y + 1))
            - (grey(x - 1, y - 1) + 2 * grey(x, y - 1) + grey(x + 1, y - 1));
        gradient[q as usize] = isqrt((gx * gx + gy * gy) as u32);
    }
}
