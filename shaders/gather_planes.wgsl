// gather_planes.wgsl: copies a run of feature planes (u32 planes, or the
// packed u16 pairs of window histograms) into the per-pixel feature vector
// of the learned classifiers for one band of rows (the n pixels from pixel
// first), plane-major, starting at plane dst_plane.
// Twin: src/cpu/gather_planes.rs. docs/SPEC.md, "Learned classifiers".

struct Params {
    n: u32,          // pixels of the band
    width: u32,
    height: u32,
    pairs: u32,
    planes: u32,
    packed: u32,     // 1: histogram layout of packed u16 pairs
    dst_plane: u32,  // plane of the vector the first plane goes to
    first: u32,      // the band's first pixel
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> features: array<u32>;
@group(0) @binding(2) var<storage, read_write> vector: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let p = params.first + t;
    let pixels = params.width * params.height;
    let x = p % params.width;
    let y = p / params.width;
    for (var f = 0u; f < params.planes; f++) {
        var v = 0u;
        if (params.packed == 1u) {
            v = unpack_pair(features[(f * params.height + y) * params.pairs + x / 2u], x);
        } else {
            v = features[f * pixels + p];
        }
        vector[(params.dst_plane + f) * params.n + t] = v;
    }
}
