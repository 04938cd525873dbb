// outlier_count.wgsl: counts, per pixel, the features that fall outside their
// integer interval [lo, hi] (outlier iff v < lo or v > hi), over a run of
// feature planes, adding to the count already there when asked.
// Planes are u32 (plane f at f * plane_size) or packed u16 pairs (histograms).
// Twin: src/cpu/outlier_count.rs. docs/SPEC.md, "Stage 6".

struct Params {
    n: u32,           // pixels
    width: u32,
    height: u32,
    pairs: u32,
    planes: u32,
    packed: u32,      // 1: histogram layout of packed u16 pairs
    fence_base: u32,  // refdata index of (lo, hi) of the first plane
    accumulate: u32,  // 1: add to the existing count
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> features: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> count: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = p % params.width;
    let y = p / params.width;
    var c = 0u;
    if (params.accumulate == 1u) {
        c = count[p];
    }
    for (var f = 0u; f < params.planes; f++) {
        var v = 0u;
        if (params.packed == 1u) {
            v = unpack_pair(features[(f * params.height + y) * params.pairs + x / 2u], x);
        } else {
            v = features[f * params.n + p];
        }
        let lo = refdata[params.fence_base + 2u * f];
        let hi = refdata[params.fence_base + 2u * f + 1u];
        if (v < lo || v > hi) {
            c += 1u;
        }
    }
    count[p] = c;
}
