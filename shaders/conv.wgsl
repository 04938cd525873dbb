// conv.wgsl: one layer of the convolutional classifier, one thread an
// output value (channel o, cell x, y): the i32 sum
// b[o] + sum_c sum_ky sum_kx w[o][c][ky][kx] * in_c(stride*x + kx - pad, stride*y + ky - pad)
// over the channels of source a then source b (zero outside the input, an
// upsampled source read at (X>>1, Y>>1)), then with relu
// clamp((acc + 2^(shift-1)) >> shift, 0, 255), else the i32 itself.
// learn::cnn bounds every sum below 2^26 in magnitude.
// Twin: src/cpu/conv.rs. docs/SPEC.md, "The convolutional classifier".

struct Params {
    n: u32,             // out_channels * out_width * out_height
    out_width: u32,
    out_height: u32,
    in_width: u32,
    in_height: u32,
    stride: u32,
    kernel: u32,        // 1 or 3
    relu: u32,
    shift: u32,
    out_channels: u32,
    a_channels: u32,
    a_up: u32,          // 1: source a is upsampled x2 (nearest)
    b_channels: u32,    // 0: one source
    b_up: u32,
    base: u32,          // the layer's first weight; its biases follow its weights
    _p15: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> a: array<u32>;
@group(0) @binding(2) var<storage, read> b: array<u32>;
@group(0) @binding(3) var<storage, read> weights: array<u32>;
@group(0) @binding(4) var<storage, read_write> out: array<u32>;

fn source_side(side: u32, up: u32) -> u32 {
    if (up == 1u) {
        return (side + 1u) / 2u;
    }
    return side;
}

// Input channel c at (x, y) of the layer's input: 0 outside it.
fn input(c: u32, x: i32, y: i32) -> i32 {
    if (x < 0 || y < 0 || x >= i32(params.in_width) || y >= i32(params.in_height)) {
        return 0;
    }
    var ch = c;
    var up = params.a_up;
    if (c >= params.a_channels) {
        ch = c - params.a_channels;
        up = params.b_up;
    }
    let sw = source_side(params.in_width, up);
    let sh = source_side(params.in_height, up);
    var sx = u32(x);
    var sy = u32(y);
    if (up == 1u) {
        sx = sx >> 1u;
        sy = sy >> 1u;
    }
    let i = (ch * sh + sy) * sw + sx;
    if (c < params.a_channels) {
        return i32(a[i]);
    }
    return i32(b[i]);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let cells = params.out_width * params.out_height;
    let o = t / cells;
    let r = t % cells;
    let x = r % params.out_width;
    let y = r / params.out_width;
    let k = params.kernel;
    let cin = params.a_channels + params.b_channels;
    let taps = cin * k * k;
    let pad = i32((k - 1u) / 2u);
    var acc = bitcast<i32>(weights[params.base + params.out_channels * taps + o]);
    for (var c = 0u; c < cin; c++) {
        for (var ky = 0u; ky < k; ky++) {
            for (var kx = 0u; kx < k; kx++) {
                let sx = i32(params.stride * x) + i32(kx) - pad;
                let sy = i32(params.stride * y) + i32(ky) - pad;
                let w = bitcast<i32>(weights[params.base + ((o * cin + c) * k + ky) * k + kx]);
                acc += w * input(c, sx, sy);
            }
        }
    }
    if (params.relu == 1u) {
        if (params.shift > 0u) {
            acc = (acc + (1 << (params.shift - 1u))) >> params.shift;
        }
        out[t] = u32(clamp(acc, 0, 255));
    } else {
        out[t] = bitcast<u32>(acc);
    }
}
