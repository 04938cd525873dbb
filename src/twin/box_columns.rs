//! Twin of `shaders/box_columns.wgsl`: vertical pass of a box sum over u32
//! planes, with the source field extraction and the value, square and
//! threshold operations of the shader.

use super::common::clamp_coord;

/// Source operation: the value itself.
pub const OP_VALUE: u32 = 0;
/// Source operation: the value squared.
pub const OP_SQUARE: u32 = 1;
/// Source operation: 1 where the value is at least refdata[thr_index].
pub const OP_AT_LEAST: u32 = 2;

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        radius,
        seg_rows,
        segments,
        planes,
        plane_size,
        src_base,
        src_stride,
        src_shift,
        src_mask,
        op,
        thr_index,
        dst_base,
        _p15,
    }
}

fn source(p: &Params, src: &[u32], refdata: &[u32], plane: u32, x: u32, y: i32) -> u32 {
    let q = plane * p.plane_size + clamp_coord(y, p.height) * p.width + x;
    let v = (src[(p.src_base + q * p.src_stride) as usize] >> p.src_shift) & p.src_mask;
    match p.op {
        OP_SQUARE => v * v,
        OP_AT_LEAST => u32::from(v >= refdata[p.thr_index as usize]),
        _ => v,
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, src: &[u32], refdata: &[u32], dst: &mut [u32]) {
    for t in 0..p.n {
        let x = t % p.width;
        let seg = (t / p.width) % p.segments;
        let plane = t / (p.width * p.segments);
        let r = p.radius as i32;
        let y_start = seg * p.seg_rows;
        let y_end = p.height.min(y_start + p.seg_rows);
        let mut sum = 0u32;
        for j in (y_start as i32 - r)..=(y_start as i32 + r) {
            sum += source(p, src, refdata, plane, x, j);
        }
        for y in y_start..y_end {
            dst[(p.dst_base + plane * p.plane_size + y * p.width + x) as usize] = sum;
            sum = sum + source(p, src, refdata, plane, x, y as i32 + r + 1)
                - source(p, src, refdata, plane, x, y as i32 - r);
        }
    }
}
