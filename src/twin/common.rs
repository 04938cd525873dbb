//! Twin of `shaders/common.wgsl`: the helpers every kernel shares.
//! Each function does exactly what its WGSL namesake does, for every input
//! the kernels can pass it.

/// floor(sqrt(x)) for any u32, as the shader computes it: an f32
/// estimate, corrected in integers until r² <= x < (r+1)² (exact for any
/// estimate; r <= 65535 keeps the squares within u32).
pub fn isqrt(x: u32) -> u32 {
    let mut r = ((x as f32).sqrt() as u32).min(65535);
    while r * r > x {
        r -= 1;
    }
    while r < 65535 && (r + 1) * (r + 1) <= x {
        r += 1;
    }
    r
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
        let squares = (0u64..=65535).flat_map(|r| {
            let s = r * r;
            [s.saturating_sub(1), s, s + 1, s + 2 * r].map(|v| v.min(u32::MAX as u64) as u32)
        });
        for x in (0u32..70_000).chain(squares).chain([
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
