//! Twin of `shaders/common.wgsl`: the helpers every kernel shares.
//! Each function does exactly what its WGSL namesake does, for every input
//! the kernels can pass it.

/// floor(sqrt(x)) for any u32, digit by digit, as the shader computes it.
pub fn isqrt(x: u32) -> u32 {
    let mut op = x;
    let mut res = 0u32;
    let mut one = 1u32 << 30;
    while one > op {
        one >>= 2;
    }
    while one != 0 {
        if op >= res + one {
            op -= res + one;
            res = (res >> 1) + one;
        } else {
            res >>= 1;
        }
        one >>= 2;
    }
    res
}

/// Clamps a signed coordinate into 0..n-1 (the replicate border rule).
pub fn clamp_coord(v: i32, n: u32) -> u32 {
    v.clamp(0, n as i32 - 1) as u32
}

/// One 8-bit channel (0..8) of a packed channel word pair's word.
pub fn channel_value(word: u32, channel: u32) -> u32 {
    (word >> (8 * (channel % 4))) & 255
}

/// One 16-bit count from a word of packed pairs (even x low, odd x high).
pub fn unpack_pair(word: u32, x: u32) -> u32 {
    (word >> (16 * (x % 2))) & 65535
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isqrt_is_floor_sqrt() {
        for x in (0u32..70_000).chain([
            u32::MAX,
            u32::MAX - 1,
            4_000_000_000,
            1 << 30,
            (1 << 30) - 1,
        ]) {
            let r = isqrt(x) as u64;
            assert!(
                r * r <= x as u64 && (r + 1) * (r + 1) > x as u64,
                "isqrt({x}) = {r}"
            );
        }
    }
}
