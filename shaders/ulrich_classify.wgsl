// ulrich_classify.wgsl: Ulrich & Nourbakhsh's test of each pixel against
// the reference histograms of the trapezoid: one failure when the count of
// the pixel's intensity bin is under its threshold, one when the count of
// its hue bin is (hue only where the HSI saturation and the intensity are
// high enough). The mask kernel then calls a pixel with any failure an
// obstacle (the paper's "or"). Twin: src/cpu/ulrich_classify.rs.
// refdata at ref_base: hue counts [bins], intensity counts [bins],
// hue threshold, intensity threshold, minimum saturation, minimum intensity.

struct Params {
    n: u32,
    bins: u32,
    ref_base: u32,
    _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> channels: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> count: array<u32>;

// HSI saturation in 0..255: 255 * (1 - 3 min / (R + G + B)), floored; 0 for black.
fn hsi_saturation(word1: u32) -> u32 {
    let r = word1 & 255u;
    let g = (word1 >> 8u) & 255u;
    let b = (word1 >> 16u) & 255u;
    let sum = r + g + b;
    if (sum == 0u) {
        return 0u;
    }
    return (255u * (sum - 3u * min(r, min(g, b)))) / sum;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let w0 = channels[2u * p];
    let w1 = channels[2u * p + 1u];
    let hue = w0 & 255u;
    let intensity = w0 >> 24u;
    let base = params.ref_base;
    let bins = params.bins;
    let hue_thr = refdata[base + 2u * bins];
    let int_thr = refdata[base + 2u * bins + 1u];
    let s_min = refdata[base + 2u * bins + 2u];
    let i_min = refdata[base + 2u * bins + 3u];
    var fails = 0u;
    if (refdata[base + bins + intensity * bins / 256u] < int_thr) {
        fails += 1u;
    }
    if (hsi_saturation(w1) >= s_min && intensity >= i_min && refdata[base + hue * bins / 180u] < hue_thr) {
        fails += 1u;
    }
    count[p] = fails;
}
