// colour_outliers.wgsl: the fused front test of one colour channel, for a
// run that reads only the count and the mask. Each thread owns one column
// and one run of rows, and keeps its pixel's whole window in registers:
// the bin counts, the sum and the sum of squares, slid down the rows
// (the entering row of 2r+1 samples added before the leaving one is taken
// away). For each pixel it counts, as outlier_count does over the feature
// planes, the bins and the three statistics (computed as window_stats
// computes them) outside their fences, so that no feature plane is
// written or read. Twin: src/cpu/colour_outliers.rs.
// docs/SPEC.md, "The fused GPU test".

struct Params {
    n: u32,           // threads: width * segments
    width: u32,
    height: u32,
    radius: u32,      // (window - 1) / 2
    bins: u32,
    seg_rows: u32,    // rows per thread
    segments: u32,    // ceil(height / seg_rows)
    channel: u32,     // 0..8, see channel_value
    range: u32,       // channel range: 180 for H, 256 otherwise
    area: u32,        // window * window
    fence_base: u32,  // refdata index of (lo, hi) of the channel's first bin
    accumulate: u32,  // 1: add to the existing count
    bin_mul: u32,     // ceil(2^21 / range): the bin is (v * bins * bin_mul) >> 21
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> channels: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read> nlogn: array<u32>;
@group(0) @binding(4) var<storage, read_write> count: array<u32>;

// The channel's value at (clamp(x), clamp(y)).
fn sample(x: i32, y: i32) -> u32 {
    let p = clamp_coord(y, params.height) * params.width + clamp_coord(x, params.width);
    return channel_value(channels[2u * p + params.channel / 4u], params.channel);
}

// floor(v * bins / range) without a division: exact for v < 256 and
// bins <= 32 (docs/SPEC.md, "The fused GPU test").
fn bin_of(v: u32) -> u32 {
    return (v * params.bins * params.bin_mul) >> 21u;
}

fn outside(v: u32, fence: u32) -> u32 {
    let f = params.fence_base + 2u * fence;
    return select(0u, 1u, v < refdata[f] || v > refdata[f + 1u]);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let x = i32(t % params.width);
    let seg = t / params.width;
    let r = i32(params.radius);
    let y_start = seg * params.seg_rows;
    let y_end = min(params.height, y_start + params.seg_rows);
    var hist: array<u32, 32>;
    var s1 = 0u;
    var s2 = 0u;
    for (var j = i32(y_start) - r; j <= i32(y_start) + r; j++) {
        for (var i = x - r; i <= x + r; i++) {
            let v = sample(i, j);
            hist[bin_of(v)] += 1u;
            s1 += v;
            s2 += v * v;
        }
    }
    let area = params.area;
    let total = nlogn[area];
    for (var y = y_start; y < y_end; y++) {
        let p = y * params.width + u32(x);
        var c = 0u;
        if (params.accumulate == 1u) {
            c = count[p];
        }
        var acc = 0u;
        for (var b = 0u; b < params.bins; b++) {
            let k = hist[b];
            c += outside(k, b);
            acc += nlogn[k];
        }
        let entropy = select(0u, total - acc, acc < total) / area;
        let mean16 = (16u * s1) / area;
        let m = s1 / area;
        let centred = (s2 + area * m * m) - 2u * m * s1;
        let std16 = isqrt((256u * centred) / area);
        c += outside(mean16, params.bins) + outside(std16, params.bins + 1u)
            + outside(entropy, params.bins + 2u);
        count[p] = c;
        if (y + 1u < y_end) {
            let enter = i32(y) + r + 1;
            let leave = i32(y) - r;
            for (var i = x - r; i <= x + r; i++) {
                let ve = sample(i, enter);
                hist[bin_of(ve)] += 1u;
                s1 += ve;
                s2 += ve * ve;
            }
            for (var i = x - r; i <= x + r; i++) {
                let vl = sample(i, leave);
                hist[bin_of(vl)] -= 1u;
                s1 -= vl;
                s2 -= vl * vl;
            }
        }
    }
}
