// box_rows.wgsl: second (horizontal) pass of a w x w box sum over u32 planes:
// sums 2r+1 column sums (clamped x), sliding along a run of columns.
// Twin: src/cpu/box_rows.rs. docs/SPEC.md, "Stage 2: window statistics".

struct Params {
    n: u32,           // threads: segments * height * planes
    width: u32,
    height: u32,
    radius: u32,
    seg_cols: u32,
    segments: u32,
    planes: u32,
    plane_size: u32,
    dst_base: u32,
    _p9: u32, _p10: u32, _p11: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> columns: array<u32>;
@group(0) @binding(2) var<storage, read_write> dst: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let seg = t % params.segments;
    let y = (t / params.segments) % params.height;
    let plane = t / (params.segments * params.height);
    let row = plane * params.plane_size + y * params.width;
    let r = i32(params.radius);
    let x_start = seg * params.seg_cols;
    let x_end = min(params.width, x_start + params.seg_cols);
    var sum = 0u;
    for (var j = i32(x_start) - r; j <= i32(x_start) + r; j++) {
        sum += columns[row + clamp_coord(j, params.width)];
    }
    for (var x = x_start; x < x_end; x++) {
        dst[params.dst_base + row + x] = sum;
        sum = sum + columns[row + clamp_coord(i32(x) + r + 1, params.width)]
            - columns[row + clamp_coord(i32(x) - r, params.width)];
    }
}
