// box_columns.wgsl: first (vertical) pass of a w x w box sum over u32 planes.
// The source value of a pixel is a field of a word ((word >> shift) & mask at
// base + (plane * plane_size + p) * stride), then optionally squared or
// compared with a threshold read from the reference data. Each thread slides
// down a run of rows of one column of one plane.
// Twin: src/cpu/box_columns.rs. docs/SPEC.md, "Stage 2: window statistics".

struct Params {
    n: u32,           // threads: width * segments * planes
    width: u32,
    height: u32,
    radius: u32,
    seg_rows: u32,
    segments: u32,
    planes: u32,
    plane_size: u32,  // width * height
    src_base: u32,
    src_stride: u32,
    src_shift: u32,
    src_mask: u32,
    op: u32,          // OP_VALUE v, OP_SQUARE v * v, OP_AT_LEAST v >= refdata[thr_index]
    thr_index: u32,
    dst_base: u32,
    _p15: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> src: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> dst: array<u32>;

fn source(plane: u32, x: u32, y: i32) -> u32 {
    let p = plane * params.plane_size + clamp_coord(y, params.height) * params.width + x;
    let v = (src[params.src_base + p * params.src_stride] >> params.src_shift) & params.src_mask;
    if (params.op == OP_SQUARE) {
        return v * v;
    }
    if (params.op == OP_AT_LEAST) {
        return select(0u, 1u, v >= refdata[params.thr_index]);
    }
    return v;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let x = t % params.width;
    let seg = (t / params.width) % params.segments;
    let plane = t / (params.width * params.segments);
    let r = i32(params.radius);
    let y_start = seg * params.seg_rows;
    let y_end = min(params.height, y_start + params.seg_rows);
    var sum = 0u;
    for (var j = i32(y_start) - r; j <= i32(y_start) + r; j++) {
        sum += source(plane, x, j);
    }
    for (var y = y_start; y < y_end; y++) {
        dst[params.dst_base + plane * params.plane_size + y * params.width + x] = sum;
        sum = sum + source(plane, x, i32(y) + r + 1) - source(plane, x, i32(y) - r);
    }
}
