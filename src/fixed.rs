//! Fixed-point tables and conversions shared by both backends, built once
//! on the host.

/// Fractional bits of the n*log2(n) table (and of the entropy feature).
pub const NLOGN_BITS: u32 = 16;

/// T[n] = round(n * log2(n) * 2^16) for n in 0..=max (T[0] = T[1] = 0).
/// Entropy of a window histogram with counts c over N pixels, in 2^-16 bit,
/// is (T[N] - sum T[c]) / N (docs/SPEC.md, "Stage 2: window statistics").
pub fn nlogn_table(max: u32) -> Vec<u32> {
    (0..=max)
        .map(|n| {
            if n < 2 {
                0
            } else {
                (n as f64 * (n as f64).log2() * 65536.0).round() as u32
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_by_hand() {
        let t = nlogn_table(961);
        assert_eq!(t[0], 0);
        assert_eq!(t[1], 0);
        assert_eq!(t[2], 2 * 65536);
        assert_eq!(t[4], 8 * 65536);
        assert_eq!(t[3], (3.0f64 * 3f64.log2() * 65536.0).round() as u32);
        // The largest entry fits in u32 with room for the sum of 32 bins.
        assert!((t[961] as u64) + 32 < u32::MAX as u64);
    }
}
