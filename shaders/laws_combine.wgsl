// laws_combine.wgsl: the 9 rotation-invariant Laws energy maps from the 16
// window energies (transposed pairs summed, symmetric kernels doubled), and
// optionally their ratio to the L5L5 energy in 1/256 (`ratio256`, in
// common.wgsl).
// Twin: src/cpu/laws_combine.rs. docs/SPEC.md, "Stage 4".

struct Params {
    n: u32,
    normalise: u32,  // 0 or 1
    _p2: u32, _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> energy: array<u32>;
@group(0) @binding(2) var<storage, read_write> maps: array<u32>;

// LAWS_PAIRS (generated): the energies (4v + h) summed into each map, in the thesis's order:
// L5E5/E5L5, L5R5/R5L5, E5S5/S5E5, S5S5, R5R5, L5S5/S5L5, E5E5, E5R5/R5E5, S5R5/R5S5.

// Map k of pixel p, the sum of its pair of energies (or its ratio to L5L5).
fn combine(k: u32, pair: vec2<u32>, p: u32) {
    let e = energy[pair.x * params.n + p] + energy[pair.y * params.n + p];
    var out = e;
    if (params.normalise == 1u) {
        out = ratio256(e, energy[p]);
    }
    maps[k * params.n + p] = out;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    // Written out with constant indices: a loop indexing the constant
    // array ran at about half this speed on lavapipe.
    combine(0u, LAWS_PAIRS[0], p);
    combine(1u, LAWS_PAIRS[1], p);
    combine(2u, LAWS_PAIRS[2], p);
    combine(3u, LAWS_PAIRS[3], p);
    combine(4u, LAWS_PAIRS[4], p);
    combine(5u, LAWS_PAIRS[5], p);
    combine(6u, LAWS_PAIRS[6], p);
    combine(7u, LAWS_PAIRS[7], p);
    combine(8u, LAWS_PAIRS[8], p);
}
