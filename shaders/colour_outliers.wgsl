// colour_outliers.wgsl: the fused front test of one colour channel, for a
// run that reads only the count and the mask. A workgroup owns a tile of
// WG columns and one run of rows; each thread owns one column of it and
// keeps its pixel's whole window in registers: the bin counts, the sum and
// the sum of squares, slid down the rows (the entering row of 2r+1 samples
// added before the leaving one is taken away). Every sample the tile's
// windows hold, with its bin, is read from the channel plane once into
// workgroup memory and shared by the tile's threads: about 3 reads of the
// plane a pixel rather than 2(2r+1), and one barrier. For each pixel it
// counts, as outlier_count does over the feature planes, the bins and the
// three statistics (computed as window_stats computes them) outside their
// fences, or (distance = 1) whether the window's L1 distance to the
// bottom histogram (computed as hist_distance computes it) is outside the
// channel's fence, so that no feature plane is written or read. Twin:
// src/cpu/colour_outliers.rs. docs/SPEC.md, "The fused GPU test".

struct Params {
    n: u32,           // threads: WG * tiles * segments
    width: u32,
    height: u32,
    radius: u32,      // (window - 1) / 2
    bins: u32,
    seg_rows: u32,    // rows per thread
    segments: u32,    // ceil(height / seg_rows)
    channel: u32,     // 0..8, see channel_value
    area: u32,        // window * window
    fence_base: u32,  // refdata index of (lo, hi) of the channel's first bin (distance: its one fence)
    accumulate: u32,  // 1: add to the existing count
    bin_mul: u32,     // ceil(2^21 / range), range 180 (H) or 256: the bin is (v * bins * bin_mul) >> 21
    tiles: u32,       // ceil(width / WG): the tiles of a row
    distance: u32,    // 0: the bins and statistics tested; 1: the L1 distance to q
    q_base: u32,      // refdata index of the channel's bottom histogram q (distance)
    _p15: u32,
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

// The samples a workgroup reads, with their bins, as 16-bit entries
// (value in bits 0..8, bin in bits 8..16), two a word: rows
// clamp(y0 − r) .. clamp(y1 − 1 + r) of columns clamp(x0 − r) ..
// clamp(x0 + WG − 1 + r), row-major with stride WG + 2r. At most
// (FUSED_ROWS + 30)·(WG + 30) entries: TILE_WORDS words (11.4 KiB).
var<workgroup> tile: array<u32, TILE_WORDS>;

fn entry(x: i32, y: i32) -> u32 {
    let v = sample(x, y);
    return v | (bin_of(v) << 8u);
}

// Entry k of the tile: its value | bin << 8.
fn tile_entry(k: u32) -> u32 {
    return (tile[k >> 1u] >> (16u * (k & 1u))) & 65535u;
}

@compute @workgroup_size(WG)
fn main(
    @builtin(local_invocation_index) lx: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
) {
    // Uniform over the workgroup: which tile and run of rows it owns.
    let g = wid.x + wid.y * nwg.x;
    if (g >= params.tiles * params.segments) {
        return;
    }
    let x0 = i32((g % params.tiles) * WG);
    let seg = g / params.tiles;
    let x = x0 + i32(lx);
    let r = i32(params.radius);
    let d = 2u * params.radius + 1u;
    let y_start = seg * params.seg_rows;
    let y_end = min(params.height, y_start + params.seg_rows);
    // Every sample of the workgroup's windows into the tile, a thread
    // writing whole words (so no two threads write one word), then one
    // barrier: from here on a thread reads only workgroup memory.
    let stride = WG + 2u * params.radius;
    let entries = (y_end - y_start + 2u * params.radius) * stride;
    for (var k = lx; 2u * k < entries; k += WG) {
        var word = 0u;
        for (var h = 0u; h < 2u; h++) {
            let e = 2u * k + h;
            if (e < entries) {
                let ex = x0 - r + i32(e % stride);
                let ey = i32(y_start) - r + i32(e / stride);
                word |= entry(ex, ey) << (16u * h);
            }
        }
        tile[k] = word;
    }
    workgroupBarrier();
    var hist: array<u32, 32>;
    var s1 = 0u;
    var s2 = 0u;
    for (var j = 0u; j < d; j++) {
        for (var i = 0u; i < d; i++) {
            let e = tile_entry(j * stride + lx + i);
            let v = e & 255u;
            hist[e >> 8u] += 1u;
            s1 += v;
            s2 += v * v;
        }
    }
    if (x >= i32(params.width)) {
        return;
    }
    let area = params.area;
    let total = nlogn[area];
    for (var y = y_start; y < y_end; y++) {
        let p = y * params.width + u32(x);
        var c = 0u;
        if (params.accumulate == 1u) {
            c = count[p];
        }
        if (params.distance == 1u) {
            // hist_distance's D = Σ |c_b·65536 − q_b·A| against the channel's fence.
            var dist = 0u;
            for (var b = 0u; b < params.bins; b++) {
                let front = hist[b] * 65536u;
                let bottom = refdata[params.q_base + b] * area;
                dist += max(front, bottom) - min(front, bottom);
            }
            c += outside(dist, 0u);
        } else {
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
        }
        count[p] = c;
        if (y + 1u < y_end) {
            // Local rows: y − y_start + 2r + 1 enters, y − y_start leaves.
            let enter = (y - y_start + d) * stride + lx;
            let leave = (y - y_start) * stride + lx;
            for (var i = 0u; i < d; i++) {
                let e = tile_entry(enter + i);
                let ve = e & 255u;
                hist[e >> 8u] += 1u;
                s1 += ve;
                s2 += ve * ve;
            }
            for (var i = 0u; i < d; i++) {
                let e = tile_entry(leave + i);
                let vl = e & 255u;
                hist[e >> 8u] -= 1u;
                s1 -= vl;
                s2 -= vl * vl;
            }
        }
    }
}
