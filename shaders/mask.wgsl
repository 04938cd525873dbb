// mask.wgsl: the floor mask, 255 where a pixel's outlier count is at most
// max_outliers and 0 elsewhere, four pixels (bytes) to a word.
// Twin: src/cpu/mask.rs. docs/SPEC.md, "Stage 6".

struct Params {
    n: u32,             // words: ceil(pixels / 4)
    pixels: u32,
    max_outliers: u32,
    _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read_write> mask: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let w = flat_index(gid, nwg);
    if (w >= params.n) {
        return;
    }
    var word = 0u;
    for (var k = 0u; k < 4u; k++) {
        let p = 4u * w + k;
        if (p < params.pixels && count[p] <= params.max_outliers) {
            word = word | (255u << (8u * k));
        }
    }
    mask[w] = word;
}
