// hist_columns.wgsl: first (vertical) pass of the windowed histograms.
// For one channel, every bin and every column: how many of the 2r+1 pixels
// (x, clamp(y-r..y+r)) fall in the bin. Each thread owns two adjacent columns
// and one run of rows, and slides down them (add the row entering, subtract
// the row leaving). Output: packed u16 pairs, plane per bin.
// Twin: src/cpu/hist_columns.rs. docs/SPEC.md, "Stage 2".

struct Params {
    n: u32,          // threads: pairs * segments * bins
    width: u32,
    height: u32,
    pairs: u32,      // ceil(width / 2)
    radius: u32,     // (window - 1) / 2
    bins: u32,
    seg_rows: u32,   // rows per thread
    segments: u32,   // ceil(height / seg_rows)
    channel: u32,    // 0..8, see channel_value
    range: u32,      // channel range: 180 for H, 256 otherwise
    _p10: u32, _p11: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> channels: array<u32>;
@group(0) @binding(2) var<storage, read_write> columns: array<u32>;

fn bin_of(v: u32) -> u32 {
    return v * params.bins / params.range;
}

// 1 when pixel (x, clamp(y)) of the channel falls in `bin`, else 0.
fn hit(x: u32, y: i32, bin: u32) -> u32 {
    let p = clamp_coord(y, params.height) * params.width + x;
    let word = channels[2u * p + params.channel / 4u];
    return select(0u, 1u, bin_of(channel_value(word, params.channel)) == bin);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let pair = t % params.pairs;
    let seg = (t / params.pairs) % params.segments;
    let bin = t / (params.pairs * params.segments);
    let x0 = 2u * pair;
    let x1 = x0 + 1u;
    let has1 = x1 < params.width;
    let r = i32(params.radius);
    let y_start = seg * params.seg_rows;
    let y_end = min(params.height, y_start + params.seg_rows);
    var c0 = 0u;
    var c1 = 0u;
    for (var j = i32(y_start) - r; j <= i32(y_start) + r; j++) {
        c0 += hit(x0, j, bin);
        if (has1) {
            c1 += hit(x1, j, bin);
        }
    }
    for (var y = y_start; y < y_end; y++) {
        columns[(bin * params.height + y) * params.pairs + pair] = c0 | (c1 << 16u);
        let enter = i32(y) + r + 1;
        let leave = i32(y) - r;
        c0 = c0 + hit(x0, enter, bin) - hit(x0, leave, bin);
        if (has1) {
            c1 = c1 + hit(x1, enter, bin) - hit(x1, leave, bin);
        }
    }
}
