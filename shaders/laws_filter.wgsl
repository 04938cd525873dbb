// laws_filter.wgsl: the 16 Laws 5x5 responses |F_vh| of the grey image, with
// the 15x15 (or other) local mean optionally removed first. Kernel vh is the
// outer product of the vertical vector v and the horizontal vector h, vectors
// in the order L5, E5, S5, R5; plane index 4v + h. Replicate border.
// Twin: src/cpu/laws_filter.rs. docs/SPEC.md, "Stage 4".

struct Params {
    n: u32,
    width: u32,
    height: u32,
    remove_mean: u32,  // 0 or 1
    mean_area: u32,    // area of the mean window
    _p5: u32, _p6: u32, _p7: u32,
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

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = i32(p % params.width);
    let y = i32(p / params.width);
    // Horizontal responses of the 5 rows around y, for each vector.
    var rows: array<array<i32, 5>, 4>;
    for (var j = 0; j < 5; j++) {
        var a = array<i32, 5>(0, 0, 0, 0, 0);
        for (var i = 0; i < 5; i++) {
            let g = level(x + i - 2, y + j - 2);
            for (var h = 0; h < 4; h++) {
                a[h] += LAWS[h][i] * g;
            }
        }
        for (var h = 0; h < 4; h++) {
            rows[h][j] = a[h];
        }
    }
    for (var v = 0; v < 4; v++) {
        for (var h = 0; h < 4; h++) {
            var f = 0;
            for (var j = 0; j < 5; j++) {
                f += LAWS[v][j] * rows[h][j];
            }
            responses[u32(4 * v + h) * params.n + p] = u32(abs(f));
        }
    }
}
