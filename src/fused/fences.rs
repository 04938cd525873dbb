//! Transformed fences: a window statistic's fence [lo, hi] mapped, once per
//! reference, onto the quantity the fused pass already holds, so that a
//! front pixel is tested with a compare and no division, square root or
//! entropy (docs/SPEC.md, "The fused CPU path").
//!
//! Each statistic is a monotone function f of one integer quantity q over
//! a bounded domain 0..=max: the mean of S1, the deviation of the centred
//! sum C, the entropy (decreasing) of the sum of n·log2 n terms. The
//! preimage of [lo, hi] under a monotone f is an interval of q, found by
//! binary search over the scalar reference's own function, so the two
//! tests agree for every q in the domain (checked in the tests below at
//! the boundaries and exhaustively where the domain allows).

use crate::twin::common::isqrt;

/// An interval of the held quantity: a pixel fails the test when q < lo or
/// q > hi. The empty preimage is (1, 0), which every q fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QFence {
    /// Smallest passing q.
    pub lo: u32,
    /// Largest passing q.
    pub hi: u32,
}

impl QFence {
    /// The interval every q fails.
    pub const EMPTY: QFence = QFence { lo: 1, hi: 0 };

    /// Whether q fails (is outside).
    #[inline(always)]
    pub fn fails(self, q: u32) -> bool {
        (q < self.lo) | (q > self.hi)
    }
}

/// Smallest q in 0..=max with pred(q) true, for a pred that is false then
/// true as q grows; max + 1 (as u64) when it is never true.
fn first_true(max: u32, pred: impl Fn(u32) -> bool) -> u64 {
    let (mut lo, mut hi) = (0u64, max as u64 + 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if pred(mid as u32) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// The preimage of [lo, hi] under a nondecreasing f on 0..=max.
pub fn preimage_increasing(max: u32, f: impl Fn(u32) -> u32, lo: u32, hi: u32) -> QFence {
    let a = first_true(max, |q| f(q) >= lo);
    let b = first_true(max, |q| f(q) > hi); // first q past the interval
    if a >= b {
        return QFence::EMPTY;
    }
    QFence {
        lo: a as u32,
        hi: (b - 1) as u32,
    }
}

/// The preimage of [lo, hi] under a nonincreasing f on 0..=max.
pub fn preimage_decreasing(max: u32, f: impl Fn(u32) -> u32, lo: u32, hi: u32) -> QFence {
    let a = first_true(max, |q| f(q) <= hi);
    let b = first_true(max, |q| f(q) < lo);
    if a >= b {
        return QFence::EMPTY;
    }
    QFence {
        lo: a as u32,
        hi: (b - 1) as u32,
    }
}

/// The reference's mean16 of a window sum S1 (docs/SPEC.md, stage 2).
pub fn mean16(area: u32, s1: u32) -> u32 {
    (16 * s1) / area
}

/// The reference's std16 of a centred sum of squares C.
pub fn std16(area: u32, centred: u32) -> u32 {
    isqrt((256 * centred) / area)
}

/// The reference's entropy of the sum of the bins' T[c] terms.
pub fn entropy(area: u32, total: u32, acc: u32) -> u32 {
    total.saturating_sub(acc) / area
}

/// Largest S1 of a window of `area` 8-bit samples.
pub fn s1_max(area: u32) -> u32 {
    255 * area
}

/// Largest centred sum C that 256·C keeps within u32 (every C a window can
/// reach is below it: C ≤ A·(127.5² + 1) ≤ 15 623 217 < 2^24).
pub const CENTRED_MAX: u32 = (1 << 24) - 1;

/// The three statistics' fences of one channel, transformed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StatFences {
    /// On S1, for mean16.
    pub mean: QFence,
    /// On C, for std16.
    pub std: QFence,
    /// On Σ T[c_b], for the entropy.
    pub entropy: QFence,
}

impl StatFences {
    /// Transforms (mean, std, entropy) fences for windows of `area` samples,
    /// with `total` = T[area] and `acc_max` the largest reachable Σ T[c_b].
    pub fn new(area: u32, total: u32, acc_max: u32, fences: [[u32; 2]; 3]) -> StatFences {
        let [m, s, e] = fences;
        StatFences {
            mean: preimage_increasing(s1_max(area), |q| mean16(area, q), m[0], m[1]),
            std: preimage_increasing(CENTRED_MAX, |q| std16(area, q), s[0], s[1]),
            entropy: preimage_decreasing(acc_max, |q| entropy(area, total, q), e[0], e[1]),
        }
    }
}

/// floor(s1 / area) by a multiply and a shift: exact for s1 ≤ 255·area and
/// 1 ≤ area ≤ 961 (the error of the rounded-up reciprocal, below s1/2^32,
/// stays under the 1/area gap to the next integer; the tests check every
/// s1 of every window side).
#[derive(Clone, Copy, Debug)]
pub struct Divider {
    recip: u64,
}

impl Divider {
    /// A divider by `area`.
    pub fn new(area: u32) -> Divider {
        Divider {
            recip: (1u64 << 32).div_ceil(area as u64),
        }
    }

    /// floor(s1 / area).
    #[inline(always)]
    pub fn div(self, s1: u32) -> u32 {
        ((s1 as u64 * self.recip) >> 32) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed::nlogn_table;
    use crate::params::WINDOW_RANGE;

    fn areas() -> impl Iterator<Item = u32> {
        (WINDOW_RANGE.0..=WINDOW_RANGE.1).step_by(2).map(|w| w * w)
    }

    #[test]
    fn the_divider_is_exact_for_every_window_sum() {
        for area in areas() {
            let d = Divider::new(area);
            for s1 in 0..=s1_max(area) {
                assert_eq!(d.div(s1), s1 / area, "s1 {s1} area {area}");
            }
        }
    }

    /// The fences whose edges matter: empty, all-open, single values, the
    /// ends of the range and values between.
    fn fences_to_try(top: u32) -> Vec<[u32; 2]> {
        let mut v = vec![[0, u32::MAX], [0, 0], [top, top], [top, u32::MAX], [5, 4]];
        for (a, b) in [(1, 2), (3, 3), (top / 3, top / 2), (top / 2, top / 2 + 1)] {
            v.push([a, b]);
        }
        v.push([top + 1, u32::MAX]);
        v.push([u32::MAX, u32::MAX]);
        v
    }

    /// The transformed test equals the reference's test for every q in 0..=max.
    fn exhaustive(max: u32, f: impl Fn(u32) -> u32, qf: QFence, [lo, hi]: [u32; 2], what: &str) {
        for q in 0..=max {
            let v = f(q);
            assert_eq!(
                qf.fails(q),
                v < lo || v > hi,
                "{what}: q {q} value {v} fence [{lo}, {hi}] -> {qf:?}"
            );
        }
    }

    #[test]
    fn mean_fences_decide_as_the_reference_for_every_sum() {
        for area in areas() {
            for fence in fences_to_try(4080) {
                let qf = preimage_increasing(s1_max(area), |q| mean16(area, q), fence[0], fence[1]);
                exhaustive(s1_max(area), |q| mean16(area, q), qf, fence, "mean");
            }
        }
    }

    #[test]
    fn std_fences_decide_as_the_reference_for_every_centred_sum() {
        // Exhaustive over every reachable C at the smallest and the default
        // window; at the boundaries and their neighbours for the others.
        for area in [9, 225] {
            // Every C a window of `area` samples can reach: A·(127.5² + 1).
            let reachable = area * 16_258;
            for fence in [[0, u32::MAX], [100, 400], [7, 7], [2040, 2040], [9, 3]] {
                let qf = preimage_increasing(CENTRED_MAX, |q| std16(area, q), fence[0], fence[1]);
                exhaustive(reachable, |q| std16(area, q), qf, fence, "std");
            }
        }
        for area in areas() {
            for fence in fences_to_try(2040) {
                let qf = preimage_increasing(CENTRED_MAX, |q| std16(area, q), fence[0], fence[1]);
                let check = |q: u32| {
                    let v = std16(area, q);
                    assert_eq!(qf.fails(q), v < fence[0] || v > fence[1], "std q {q}");
                };
                for edge in [0, qf.lo, qf.hi, CENTRED_MAX] {
                    for q in edge.saturating_sub(300)..=edge.saturating_add(300).min(CENTRED_MAX) {
                        check(q);
                    }
                }
            }
        }
    }

    #[test]
    fn entropy_fences_decide_as_the_reference_for_every_sum() {
        let t = nlogn_table(961);
        for area in areas() {
            let total = t[area as usize];
            let acc_max = total + 64;
            for fence in fences_to_try(5 * 65536) {
                let qf =
                    preimage_decreasing(acc_max, |q| entropy(area, total, q), fence[0], fence[1]);
                let f = |q| entropy(area, total, q);
                if area <= 25 {
                    exhaustive(acc_max, f, qf, fence, "entropy");
                } else {
                    for edge in [0, qf.lo, qf.hi, acc_max] {
                        for q in edge.saturating_sub(5000)..=edge.saturating_add(5000).min(acc_max)
                        {
                            assert_eq!(
                                qf.fails(q),
                                f(q) < fence[0] || f(q) > fence[1],
                                "entropy q {q}"
                            );
                        }
                    }
                }
            }
        }
    }
}
