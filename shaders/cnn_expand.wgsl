// cnn_expand.wgsl: the convolutional classifier's cell logits to per-pixel
// counts, one thread a pixel: the logit of the pixel's cell as
// 2^30 - logit (|logit| < 2^26), which the mask kernel thresholds at
// 2^30 - threshold: floor where logit >= threshold.
// Twin: src/cpu/cnn_expand.rs. docs/SPEC.md, "The convolutional classifier".

struct Params {
    n: u32,           // pixels
    width: u32,
    grid_width: u32,
    cell: u32,        // side of a cell, pixels
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> logits: array<u32>;
@group(0) @binding(2) var<storage, read_write> count: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let q = flat_index(gid, nwg);
    if (q >= params.n) {
        return;
    }
    let x = q % params.width;
    let y = q / params.width;
    let logit = bitcast<i32>(logits[(y / params.cell) * params.grid_width + x / params.cell]);
    count[q] = bitcast<u32>((1 << 30u) - logit);
}
