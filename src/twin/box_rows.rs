//! Twin of `shaders/box_rows.wgsl`: horizontal pass of a box sum.

use super::common::clamp_coord;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        radius,
        seg_cols,
        segments,
        planes,
        plane_size,
        dst_base,
        _p9,
        _p10,
        _p11,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, columns: &[u32], dst: &mut [u32]) {
    for t in 0..p.n {
        let seg = t % p.segments;
        let y = (t / p.segments) % p.height;
        let plane = t / (p.segments * p.height);
        let row = plane * p.plane_size + y * p.width;
        let r = p.radius as i32;
        let x_start = seg * p.seg_cols;
        let x_end = p.width.min(x_start + p.seg_cols);
        let col = |x: i32| columns[(row + clamp_coord(x, p.width)) as usize];
        let mut sum = 0u32;
        for j in (x_start as i32 - r)..=(x_start as i32 + r) {
            sum += col(j);
        }
        for x in x_start..x_end {
            dst[(p.dst_base + row + x) as usize] = sum;
            sum = sum + col(x as i32 + r + 1) - col(x as i32 - r);
        }
    }
}
