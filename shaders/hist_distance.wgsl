// hist_distance.wgsl: L1 distance between each pixel's normalised window
// histogram and the bottom reference histogram of one channel, exactly, by
// cross-multiplication: D = sum_b |c_b * 65536 - q_b * area|, where q_b is the
// bottom histogram in 1/65536 (see docs/SPEC.md, "Stage 6").
// D / (65536 * area) is the distance on the 0..2 scale.
// Twin: src/cpu/hist_distance.rs.

struct Params {
    n: u32,
    width: u32,
    height: u32,
    pairs: u32,
    bins: u32,
    area: u32,
    ref_base: u32,  // first of `bins` words of q in refdata
    _p7: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> hist: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> distance: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = p % params.width;
    let y = p / params.width;
    var d = 0u;
    for (var b = 0u; b < params.bins; b++) {
        let front = unpack_pair(hist[(b * params.height + y) * params.pairs + x / 2u], x) * 65536u;
        let bottom = refdata[params.ref_base + b] * params.area;
        d += max(front, bottom) - min(front, bottom);
    }
    distance[p] = d;
}
