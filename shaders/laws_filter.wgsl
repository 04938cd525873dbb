// laws_filter.wgsl: the 16 Laws 5x5 responses |F_vh| of the grey image, with
// the 15x15 (or other) local mean optionally removed first. Kernel vh is the
// outer product of the vertical vector v and the horizontal vector h, vectors
// in the order L5, E5, S5, R5; plane index 4v + h. Replicate border. Each
// thread slides down a run of rows of one column, keeping the horizontal
// responses of the 5 rows around its pixel, so that it computes 5 grey
// levels a pixel rather than 25.
// Twin: src/cpu/laws_filter.rs. docs/SPEC.md, "Stage 4".

struct Params {
    n: u32,            // threads: width * segments
    width: u32,
    height: u32,
    remove_mean: u32,  // 0 or 1
    mean_area: u32,    // area of the mean window
    seg_rows: u32,     // rows per thread
    segments: u32,     // ceil(height / seg_rows)
    _p7: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> channels: array<u32>;
@group(0) @binding(2) var<storage, read> local_sum: array<u32>;
@group(0) @binding(3) var<storage, read_write> responses: array<u32>;

// LAWS (generated): L5 level, E5 edge, S5 spot, R5 ripple.

fn level(x: i32, y: i32) -> i32 {
    let p = clamp_coord(y, params.height) * params.width + clamp_coord(x, params.width);
    var g = i32(channels[2u * p + 1u] >> 24u);
    if (params.remove_mean == 1u) {
        g = g - i32(local_sum[p] / params.mean_area);
    }
    return g;
}

// Σ_i k[i]·a_i, of levels and of vectors of row responses (constant
// indices: a loop indexing the constant arrays is slow on lavapipe).
fn taps(k: array<i32, 5>, a0: i32, a1: i32, a2: i32, a3: i32, a4: i32) -> i32 {
    return k[0] * a0 + k[1] * a1 + k[2] * a2 + k[3] * a3 + k[4] * a4;
}

fn taps4(k: array<i32, 5>, a0: vec4<i32>, a1: vec4<i32>, a2: vec4<i32>, a3: vec4<i32>, a4: vec4<i32>) -> vec4<i32> {
    return k[0] * a0 + k[1] * a1 + k[2] * a2 + k[3] * a3 + k[4] * a4;
}

// The horizontal responses of row y at column x, one per vector h.
fn row_responses(x: i32, y: i32) -> vec4<i32> {
    let g0 = level(x - 2, y);
    let g1 = level(x - 1, y);
    let g2 = level(x, y);
    let g3 = level(x + 1, y);
    let g4 = level(x + 2, y);
    return vec4<i32>(
        taps(LAWS[0], g0, g1, g2, g3, g4),
        taps(LAWS[1], g0, g1, g2, g3, g4),
        taps(LAWS[2], g0, g1, g2, g3, g4),
        taps(LAWS[3], g0, g1, g2, g3, g4),
    );
}

// |F_vh| for the four h of vector v at pixel p.
fn store(v: u32, f: vec4<i32>, p: u32) {
    let plane = params.width * params.height;
    let a = vec4<u32>(abs(f));
    responses[(4u * v) * plane + p] = a.x;
    responses[(4u * v + 1u) * plane + p] = a.y;
    responses[(4u * v + 2u) * plane + p] = a.z;
    responses[(4u * v + 3u) * plane + p] = a.w;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let x = i32(t % params.width);
    let y_start = (t / params.width) * params.seg_rows;
    let y_end = min(params.height, y_start + params.seg_rows);
    // Rows y − 2 .. y + 1 of the first pixel; row y + 2 enters each step.
    var r0 = row_responses(x, i32(y_start) - 2);
    var r1 = row_responses(x, i32(y_start) - 1);
    var r2 = row_responses(x, i32(y_start));
    var r3 = row_responses(x, i32(y_start) + 1);
    for (var y = y_start; y < y_end; y++) {
        let r4 = row_responses(x, i32(y) + 2);
        let p = y * params.width + u32(x);
        store(0u, taps4(LAWS[0], r0, r1, r2, r3, r4), p);
        store(1u, taps4(LAWS[1], r0, r1, r2, r3, r4), p);
        store(2u, taps4(LAWS[2], r0, r1, r2, r3, r4), p);
        store(3u, taps4(LAWS[3], r0, r1, r2, r3, r4), p);
        r0 = r1;
        r1 = r2;
        r2 = r3;
        r3 = r4;
    }
}
