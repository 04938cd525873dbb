// common.wgsl: helpers shared by every kernel. src/kernels.rs prepends this
// file (after the generated constants) to each kernel's source before naga or wgpu sees it, so every kernel
// is validated together with exactly these definitions. Twin: src/cpu/common.rs.

// WG (threads per workgroup, every kernel), the box-sum operations OP_*,
// the Laws vectors LAWS and pairs LAWS_PAIRS and the blur taps BLUR_TAPS
// come before this file, generated from their Rust definitions by
// src/kernels.rs (`shared_constants`). Dispatches are two-dimensional (x up
// to 32768 workgroups) so that one dispatch can cover any supported size.

// The flat invocation index of a thread in a 2-D dispatch of 1-D workgroups.
fn flat_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

// Clamps a signed coordinate into 0..n-1 (the replicate border rule).
fn clamp_coord(v: i32, n: u32) -> u32 {
    return u32(clamp(v, 0, i32(n) - 1));
}

// floor(sqrt(x)) for any u32: an estimate from f32, then corrected in
// integers until r² <= x < (r+1)², so the result is exact whatever the
// accuracy of the device's sqrt (a correctly rounded one is off by at
// most 1; a NaN or a wild value only costs more steps). r <= 65535
// keeps r², (r+1)² within u32.
fn isqrt(x: u32) -> u32 {
    var r = min(u32(sqrt(f32(x))), 65535u);
    while (r * r > x) {
        r -= 1u;
    }
    while (r < 65535u && (r + 1u) * (r + 1u) <= x) {
        r += 1u;
    }
    return r;
}

// Reads one 8-bit channel (0..8) of pixel p from the packed channel plane.
// Word 0: H | S<<8 | V<<16 | I<<24; word 1: R | G<<8 | B<<16 | Y<<24.
fn channel_value(word: u32, channel: u32) -> u32 {
    return (word >> (8u * (channel % 4u))) & 255u;
}

// Unpacks one 16-bit count from a plane of packed pairs (even x low, odd x high).
fn unpack_pair(word: u32, x: u32) -> u32 {
    return (word >> (16u * (x % 2u))) & 65535u;
}

// e / l in 1/256, the Laws maps' ratio to the L5L5 energy (zero guard: l of
// 0 counts as 1; both are halved until l < 2^24 so that the remainder times
// 256 fits in u32; ratios of 2^24 or more saturate). Twin:
// src/cpu/laws_combine.rs::ratio256.
fn ratio256(e0: u32, l0: u32) -> u32 {
    var e = e0;
    var l = max(l0, 1u);
    while (l >= (1u << 24u)) {
        e = e >> 1u;
        l = l >> 1u;
    }
    let q = e / l;
    let rem = e % l;
    return select(0xffffffffu, (q << 8u) + (rem << 8u) / l, q < (1u << 24u));
}
