// laws_outliers.wgsl: the fused front test of the Laws maps, for a run that
// reads only the count and the mask. From the 16 planes of the energies'
// column sums (box_columns), each thread slides the 16 window energies
// along a run of columns of one row, as box_rows does, and at each pixel
// forms the 9 maps (as laws_combine does) and counts those outside their
// fences (as outlier_count does), so that neither the energy planes nor
// the maps are written or read. Twin: src/cpu/laws_outliers.rs.
// docs/SPEC.md, "The fused GPU test".

struct Params {
    n: u32,           // threads: segments * height
    width: u32,
    height: u32,
    radius: u32,      // (window - 1) / 2 of the energy window
    seg_cols: u32,
    segments: u32,    // ceil(width / seg_cols)
    plane_size: u32,  // width * height
    normalise: u32,   // 1: each map as its ratio to L5L5 (ratio256)
    fence_base: u32,  // refdata index of (lo, hi) of map 0
    accumulate: u32,  // 1: add to the existing count
    _p10: u32, _p11: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> columns: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> count: array<u32>;

// The column sums of responses 4v .. 4v + 3 at (clamp(x), row).
fn column4(v: u32, row: u32, x: i32) -> vec4<u32> {
    let p = row + clamp_coord(x, params.width);
    let s = params.plane_size;
    return vec4<u32>(columns[(4u * v) * s + p], columns[(4u * v + 1u) * s + p],
        columns[(4u * v + 2u) * s + p], columns[(4u * v + 3u) * s + p]);
}

// Energy i (4v + h) of the window, held as four vectors (i a constant at
// every call, so the choice folds away).
fn energy(e0: vec4<u32>, e1: vec4<u32>, e2: vec4<u32>, e3: vec4<u32>, i: u32) -> u32 {
    let v = select(select(e0, e1, i >= 4u), select(e2, e3, i >= 12u), i >= 8u);
    return v[i % 4u];
}

// 1 when map k (the sum of its pair of energies, or its ratio to L5L5) is
// outside its fences.
fn outside(k: u32, pair: vec2<u32>, e0: vec4<u32>, e1: vec4<u32>, e2: vec4<u32>, e3: vec4<u32>) -> u32 {
    var m = energy(e0, e1, e2, e3, pair.x) + energy(e0, e1, e2, e3, pair.y);
    if (params.normalise == 1u) {
        m = ratio256(m, e0.x);
    }
    let f = params.fence_base + 2u * k;
    return select(0u, 1u, m < refdata[f] || m > refdata[f + 1u]);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let seg = t % params.segments;
    let y = t / params.segments;
    let row = y * params.width;
    let r = i32(params.radius);
    let x_start = seg * params.seg_cols;
    let x_end = min(params.width, x_start + params.seg_cols);
    var e0 = vec4<u32>(0u);
    var e1 = vec4<u32>(0u);
    var e2 = vec4<u32>(0u);
    var e3 = vec4<u32>(0u);
    for (var j = i32(x_start) - r; j <= i32(x_start) + r; j++) {
        e0 += column4(0u, row, j);
        e1 += column4(1u, row, j);
        e2 += column4(2u, row, j);
        e3 += column4(3u, row, j);
    }
    for (var x = x_start; x < x_end; x++) {
        let p = row + x;
        var c = 0u;
        if (params.accumulate == 1u) {
            c = count[p];
        }
        // Constant indices into LAWS_PAIRS (a loop indexing it is slow on lavapipe).
        c += outside(0u, LAWS_PAIRS[0], e0, e1, e2, e3) + outside(1u, LAWS_PAIRS[1], e0, e1, e2, e3)
            + outside(2u, LAWS_PAIRS[2], e0, e1, e2, e3) + outside(3u, LAWS_PAIRS[3], e0, e1, e2, e3)
            + outside(4u, LAWS_PAIRS[4], e0, e1, e2, e3) + outside(5u, LAWS_PAIRS[5], e0, e1, e2, e3)
            + outside(6u, LAWS_PAIRS[6], e0, e1, e2, e3) + outside(7u, LAWS_PAIRS[7], e0, e1, e2, e3)
            + outside(8u, LAWS_PAIRS[8], e0, e1, e2, e3);
        count[p] = c;
        let enter = i32(x) + r + 1;
        let leave = i32(x) - r;
        e0 = e0 + column4(0u, row, enter) - column4(0u, row, leave);
        e1 = e1 + column4(1u, row, enter) - column4(1u, row, leave);
        e2 = e2 + column4(2u, row, enter) - column4(2u, row, leave);
        e3 = e3 + column4(3u, row, enter) - column4(3u, row, leave);
    }
}
