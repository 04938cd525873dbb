//! Bottom-relative features: how far a front pixel's feature lies from the
//! bottom frames' middle, in units of their spread,
//!
//!   rel(f) = floor(16 · (f − (Q1 + Q3)/2) / (Q3 − Q1 + 1)),
//!
//! computed exactly from the quartiles times four (a = 4·Q1, c = 4·Q3, as
//! `reference::quartiles_x4_of_hists` gives them) as
//! floor(16 · (8f − a − c) / (2(c − a) + 8)). rel is non-decreasing in f,
//! so a tree's test `rel(f) < t` is the test `f < raw_threshold(t)` on the
//! raw feature: the engine transforms the thresholds once per reference
//! change and the kernel compares raw values only.

/// The relative value of raw feature `f` against quartiles×4 (a, c).
pub fn relative(f: u32, a: i64, c: i64) -> i64 {
    let d = 2 * (c - a) + 8;
    (16 * (8 * f as i64 - a - c)).div_euclid(d)
}

/// The smallest raw value f with rel(f) ≥ t, saturated to [0, u32::MAX]:
/// for every f < u32::MAX, `rel(f) < t` exactly when `f < raw_threshold(t)`.
pub fn raw_threshold(t: i64, a: i64, c: i64) -> u32 {
    let d = (2 * (c - a) + 8) as i128;
    // rel(f) ≥ t ⇔ 16(8f − a − c) ≥ t·d ⇔ 128 f ≥ t·d + 16(a + c).
    let num = t as i128 * d + 16 * (a as i128 + c as i128);
    let f = num.div_euclid(128) + i128::from(num.rem_euclid(128) != 0);
    f.clamp(0, u32::MAX as i128) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // Q1 = 10, Q3 = 20: middle 15, spread 10 + 1 = 11.
        let (a, c) = (40, 80);
        assert_eq!(relative(15, a, c), 0);
        assert_eq!(relative(26, a, c), 16); // (26 - 15) / 11 = 1
        assert_eq!(relative(14, a, c), -2); // floor(-16/11)
        assert_eq!(raw_threshold(16, a, c), 26);
        assert_eq!(raw_threshold(1, a, c), 16); // 16·1/11 ≥ 1/16 first at f = 16
    }

    #[test]
    fn the_transformed_test_is_the_relative_test() {
        let mut seed = 11u64;
        let mut next = move |m: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % m
        };
        for _ in 0..300 {
            let a = next(4000) as i64;
            let c = a + next(3000) as i64;
            for _ in 0..20 {
                let t = next(4000) as i64 - 2000;
                let thr = raw_threshold(t, a, c);
                for f in 0..1200u32 {
                    assert_eq!(relative(f, a, c) < t, f < thr, "a {a} c {c} t {t} f {f}");
                }
            }
        }
        // Saturation at both ends.
        assert_eq!(raw_threshold(-1 << 40, 0, 0), 0);
        assert_eq!(raw_threshold(1 << 40, 0, 0), u32::MAX);
        let f = u32::MAX - 1;
        let t = relative(f, 0, 0);
        assert!(f < raw_threshold(t + 1, 0, 0));
        assert!(f >= raw_threshold(t, 0, 0));
    }
}
