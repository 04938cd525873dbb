// hist_rows.wgsl: second (horizontal) pass of the windowed histograms.
// Sums 2r+1 column counts (clamped x) per pixel and bin, sliding along a run
// of an even number of columns per thread, and writes packed u16 pairs.
// Twin: src/cpu/hist_rows.rs. docs/SPEC.md, "Stage 2".

struct Params {
    n: u32,          // threads: segments * height * bins
    width: u32,
    height: u32,
    pairs: u32,
    radius: u32,
    bins: u32,
    seg_cols: u32,   // even
    segments: u32,   // ceil(width / seg_cols)
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> columns: array<u32>;
@group(0) @binding(2) var<storage, read_write> hist: array<u32>;

fn column(row: u32, x: i32) -> u32 {
    let xc = clamp_coord(x, params.width);
    return unpack_pair(columns[row * params.pairs + xc / 2u], xc);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let seg = t % params.segments;
    let y = (t / params.segments) % params.height;
    let bin = t / (params.segments * params.height);
    let row = bin * params.height + y;
    let r = i32(params.radius);
    let x_start = seg * params.seg_cols;
    let x_end = min(params.width, x_start + params.seg_cols);
    var sum = 0u;
    for (var j = i32(x_start) - r; j <= i32(x_start) + r; j++) {
        sum += column(row, j);
    }
    var low = 0u;
    for (var x = x_start; x < x_end; x++) {
        if (x % 2u == 0u) {
            low = sum;
            if (x + 1u == params.width) {
                hist[row * params.pairs + x / 2u] = low;
            }
        } else {
            hist[row * params.pairs + x / 2u] = low | (sum << 16u);
        }
        sum = sum + column(row, i32(x) + r + 1) - column(row, i32(x) - r);
    }
}
