// window_stats.wgsl: per pixel and channel, the window's mean, standard
// deviation and entropy, from the window histogram and the box sums of the
// value and its square. Integer only: entropy through the n*log2(n) table.
// Twin: src/cpu/window_stats.rs. docs/SPEC.md, "Stage 2: window statistics".

struct Params {
    n: u32,           // pixels
    width: u32,
    pairs: u32,
    bins: u32,
    area: u32,        // w * w
    sum_base: u32,    // plane of window sums of v
    sq_base: u32,     // plane of window sums of v * v
    height: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> hist: array<u32>;
@group(0) @binding(2) var<storage, read> sums: array<u32>;
@group(0) @binding(3) var<storage, read> nlogn: array<u32>;
@group(0) @binding(4) var<storage, read_write> stats: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = p % params.width;
    let y = p / params.width;
    let area = params.area;
    // Entropy in 1/65536 bit: (T[N] - sum_b T[c_b]) / N.
    var acc = 0u;
    for (var b = 0u; b < params.bins; b++) {
        let c = unpack_pair(hist[(b * params.height + y) * params.pairs + x / 2u], x);
        acc += nlogn[c];
    }
    let total = nlogn[area];
    let entropy = select(0u, total - acc, acc < total) / area;
    // Mean in 1/16 channel unit; deviation about the floored mean m.
    let s1 = sums[params.sum_base + p];
    let s2 = sums[params.sq_base + p];
    let mean16 = (16u * s1) / area;
    let m = s1 / area;
    let centred = (s2 + area * m * m) - 2u * m * s1;
    let std16 = isqrt((256u * centred) / area);
    stats[p] = mean16;
    stats[params.n + p] = std16;
    stats[2u * params.n + p] = entropy;
}
