// laws_combine.wgsl: the 9 rotation-invariant Laws energy maps from the 16
// window energies (transposed pairs summed, symmetric kernels doubled), and
// optionally their ratio to the L5L5 energy in 1/256 (zero guard: L5L5 of 0
// counts as 1; both are halved until L5L5 < 2^24 so that the remainder
// times 256 fits in u32; ratios of 2^24 or more saturate).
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

// e / l in 1/256, exactly as src/cpu/laws_combine.rs::ratio256.
fn ratio256(e0: u32, l0: u32) -> u32 {
    var e = e0;
    var l = max(l0, 1u);
    while (l >= (1u << 24u)) {
        e = e >> 1u;
        l = l >> 1u;
    }
    let q = e / l;
    let rem = e % l;
    return select(0xffffffffu, (q << 8u) + (rem << 8u) / l, q < (1u << 24u));
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    for (var k = 0u; k < 9u; k++) {
        let pair = LAWS_PAIRS[k];
        let e = energy[pair.x * params.n + p] + energy[pair.y * params.n + p];
        var out = e;
        if (params.normalise == 1u) {
            out = ratio256(e, energy[p]);
        }
        maps[k * params.n + p] = out;
    }
}
