// ulrich_blur.wgsl: the 5x5 Gaussian (binomial 1 4 6 4 1, outer product,
// sum 256) of Ulrich & Nourbakhsh's first step, per RGB channel, rounded:
// (sum + 128) >> 8, replicate border. Twin: src/cpu/ulrich_blur.rs.

struct Params {
    n: u32,
    width: u32,
    height: u32,
    _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rgb: array<u32>;
@group(0) @binding(2) var<storage, read_write> blurred: array<u32>;

// BLUR_TAPS (generated): the binomial taps 1 4 6 4 1.

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = i32(p % params.width);
    let y = i32(p / params.width);
    var acc = vec3<u32>(0u, 0u, 0u);
    for (var j = 0; j < 5; j++) {
        let row = clamp_coord(y + j - 2, params.height) * params.width;
        for (var i = 0; i < 5; i++) {
            let px = rgb[row + clamp_coord(x + i - 2, params.width)];
            let k = BLUR_TAPS[j] * BLUR_TAPS[i];
            acc += k * vec3<u32>(px & 255u, (px >> 8u) & 255u, (px >> 16u) & 255u);
        }
    }
    let c = (acc + vec3<u32>(128u)) >> vec3<u32>(8u);
    blurred[p] = c.x | (c.y << 8u) | (c.z << 16u);
}
