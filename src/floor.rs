//! The reference: what the floor looks like, kept as the features of the
//! last k bottom frames per family (and, for Ulrich's baseline, the
//! trapezoid histograms of the previous front frames), with the reductions
//! every method shares: exact quartiles and fences, the edge threshold.
//! Each method's recipe (`methods`) turns it into its plan's reference
//! data. All integer (u64/i128 on the host), by the rules of docs/SPEC.md
//! ("Stage 5"). Knows families, not methods.

use crate::error::{Error, Result};
use crate::family::Family;
use crate::params::Params;
use rayon::prelude::*;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};

/// The features of one bottom frame, as the reference keeps them.
#[derive(Clone, Debug)]
pub struct BottomFrame {
    /// The family they belong to.
    pub family: Family,
    /// Pixels in the frame.
    pub pixels: u64,
    /// The distribution of each feature of the family over the frame's
    /// pixels, in feature order (what the quartiles need: a refresh merges
    /// the held frames' distributions instead of ranking their pixels).
    pub features: Vec<ValueHist>,
    /// Whole-image bin counts per channel (colour families).
    pub whole_hist: Vec<Vec<u64>>,
    /// Sum of the Sobel magnitudes (edges).
    pub gradient_sum: u64,
    /// Pixels whose magnitude is at or above the frame's own mean (edges).
    pub edge_pixels: u64,
    /// Sum over the pixels of each Laws map (laws).
    pub map_sums: Vec<u64>,
}

/// How often each value occurs in a plane: (value, count), ascending by value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValueHist {
    /// The distinct values and their counts, ascending by value.
    pub counts: Vec<(u32, u32)>,
}

impl ValueHist {
    /// The distribution of a plane's values.
    pub fn of(values: &[u32]) -> ValueHist {
        let Some(top) = values.iter().copied().max() else {
            return ValueHist { counts: Vec::new() };
        };
        if (top as usize) < COUNTING_RANGE {
            let mut dense = vec![0u32; top as usize + 1];
            for &v in values {
                dense[v as usize] += 1;
            }
            let counts = (0..=top).zip(dense).filter(|&(_, c)| c > 0).collect();
            return ValueHist { counts };
        }
        let mut sorted = values.to_vec();
        sorted.sort_unstable();
        let mut counts: Vec<(u32, u32)> = Vec::new();
        for v in sorted {
            match counts.last_mut() {
                Some((last, c)) if *last == v => *c += 1,
                _ => counts.push((v, 1)),
            }
        }
        ValueHist { counts }
    }

    /// The distribution with `dense[v]` occurrences of each value v.
    pub fn from_dense(dense: &[u32]) -> ValueHist {
        let counts = (0u32..)
            .zip(dense.iter().copied())
            .filter(|&(_, c)| c > 0)
            .collect();
        ValueHist { counts }
    }

    /// Values counted.
    pub fn len(&self) -> u64 {
        self.counts.iter().map(|&(_, c)| c as u64).sum()
    }

    /// Whether no value was counted.
    pub fn is_empty(&self) -> bool {
        self.counts.is_empty()
    }
}

/// `quartiles_x4` of the values of several distributions together.
pub fn quartiles_x4_of_hists(hists: &[&ValueHist]) -> (i64, i64) {
    let mut all: Vec<(u32, u32)> = hists
        .iter()
        .flat_map(|h| h.counts.iter().copied())
        .collect();
    all.sort_unstable_by_key(|&(v, _)| v);
    let n: u64 = all.iter().map(|&(_, c)| c as u64).sum();
    assert!(n > 0, "quartiles of no values");
    let n = n as usize;
    let (p1, p3, ranks) = quartile_ranks(n);
    let [a, b, c, d] = ranked_pairs(all, ranks);
    (interpolate(a, b, p1), interpolate(c, d, p3))
}

/// First and third quartiles, times 4, by linear interpolation between
/// order statistics (numpy's default rule): Q(p) at position p * (n - 1).
pub fn quartiles_x4(values: &mut [u32]) -> (i64, i64) {
    assert!(!values.is_empty(), "quartiles of no values");
    let top = values.iter().copied().max().expect("not empty");
    if (top as usize) < COUNTING_RANGE.min(4 * values.len()) {
        return quartiles_by_counting(values, top);
    }
    quartiles_by_selection(values)
}

/// For n values: the positions p·(n−1) of Q1 and Q3 in quarters, and the
/// ranks of the order statistics either side of each.
fn quartile_ranks(n: usize) -> (usize, usize, [usize; 4]) {
    let (p1, p3) = (n - 1, 3 * (n - 1));
    let ranks = [
        p1 / 4,
        (p1 / 4 + 1).min(n - 1),
        p3 / 4,
        (p3 / 4 + 1).min(n - 1),
    ];
    (p1, p3, ranks)
}

/// Q at position pos/4 between the order statistics lo and hi, times 4.
fn interpolate(lo: i64, hi: i64, pos: usize) -> i64 {
    4 * lo + (pos % 4) as i64 * (hi - lo)
}

/// Values below this are ranked by counting rather than by selection.
const COUNTING_RANGE: usize = 1 << 20;

/// The order statistics at `ranks` of values all ≤ top, by a
/// histogram of the values.
fn order_statistics(values: &[u32], top: u32, ranks: [usize; 4]) -> [i64; 4] {
    let mut counts = vec![0u32; top as usize + 1];
    for &v in values {
        counts[v as usize] += 1;
    }
    ranked(&counts, ranks)
}

/// The values at `ranks` of the multiset whose histogram is `counts`.
fn ranked(counts: &[u32], ranks: [usize; 4]) -> [i64; 4] {
    ranked_pairs((0u32..).zip(counts.iter().copied()), ranks)
}

/// The values at `ranks` of the multiset given as (value, count) pairs,
/// ascending by value.
fn ranked_pairs(pairs: impl IntoIterator<Item = (u32, u32)>, ranks: [usize; 4]) -> [i64; 4] {
    let mut order = [0usize, 1, 2, 3];
    order.sort_by_key(|&i| ranks[i]);
    let mut out = [0i64; 4];
    let (mut k, mut seen) = (0, 0usize);
    for (v, c) in pairs {
        seen += c as usize;
        while k < 4 && ranks[order[k]] < seen {
            out[order[k]] = v as i64;
            k += 1;
        }
        if k == 4 {
            break;
        }
    }
    out
}

/// `quartiles_x4` by counting: the same order statistics, in time linear
/// in the values and their range.
fn quartiles_by_counting(values: &[u32], top: u32) -> (i64, i64) {
    let n = values.len();
    let (p1, p3, ranks) = quartile_ranks(n);
    let [a, b, c, d] = order_statistics(values, top, ranks);
    (interpolate(a, b, p1), interpolate(c, d, p3))
}

/// `quartiles_x4` by selection (any range).
fn quartiles_by_selection(values: &mut [u32]) -> (i64, i64) {
    let n = values.len();
    let at = |values: &mut [u32], num: usize| -> i64 {
        let pos = num * (n - 1);
        let (i, r) = (pos / 4, (pos % 4) as i64);
        let (_, &mut lo, upper) = values.select_nth_unstable(i);
        let lo = lo as i64;
        if r == 0 {
            4 * lo
        } else {
            let hi = *upper.iter().min().expect("r > 0 implies i + 1 < n") as i64;
            4 * lo + r * (hi - lo)
        }
    };
    let q1 = at(values, 1);
    let q3 = at(values, 3);
    (q1, q3)
}

/// The integer interval [lo, hi] outside which a feature is an outlier:
/// v < Q1 - f * IQR or v > Q3 + f * IQR, with f = quarters / 4.
pub fn fence(q1x4: i64, q3x4: i64, quarters: i64) -> [u32; 2] {
    let iqr = q3x4 - q1x4;
    let lo = (4 * q1x4 - quarters * iqr).div_euclid(16)
        + i64::from((4 * q1x4 - quarters * iqr).rem_euclid(16) != 0);
    let hi = (4 * q3x4 + quarters * iqr).div_euclid(16);
    [
        lo.clamp(0, u32::MAX as i64) as u32,
        hi.clamp(0, u32::MAX as i64) as u32,
    ]
}

/// ⌈a / b⌉ for b > 0.
pub fn ceil_div(a: i128, b: i128) -> i128 {
    a.div_euclid(b) + i128::from(a.rem_euclid(b) != 0)
}

/// v clamped into 0..=u32::MAX.
pub fn clamp_u32(v: i128) -> u32 {
    v.clamp(0, u32::MAX as i128) as u32
}

/// Hue and intensity counts of the trapezoid of one front frame (Ulrich & Nourbakhsh).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrapezoidHist {
    /// Hue bin counts of the pixels saturated and bright enough.
    pub hue: Vec<u64>,
    /// Intensity bin counts of all trapezoid pixels.
    pub intensity: Vec<u64>,
}

/// A new stamp, never given before in this process.
fn fresh_version() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// The bottom frames seen lately, per family.
#[derive(Clone, Debug)]
pub struct FloorModel {
    history: usize,
    frames: HashMap<Family, VecDeque<BottomFrame>>,
    front: VecDeque<TrapezoidHist>,
    version: u64,
}

impl FloorModel {
    /// An empty reference that keeps the last `history` frames per family.
    pub fn new(history: usize) -> FloorModel {
        FloorModel {
            history: history.max(1),
            frames: HashMap::new(),
            front: VecDeque::new(),
            version: fresh_version(),
        }
    }

    /// A stamp of the contents: it changes with every change, and no two
    /// references with different contents ever share one (a clone shares
    /// its original's until either changes). The engine keeps each method's
    /// reference data until the stamp changes.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Adds a frame, dropping the oldest of its family beyond the history.
    pub fn push(&mut self, frame: BottomFrame) {
        self.version = fresh_version();
        let q = self.frames.entry(frame.family).or_default();
        q.push_back(frame);
        while q.len() > self.history {
            q.pop_front();
        }
    }

    /// Adds the trapezoid histograms of a front frame, keeping the last `keep`.
    pub fn push_front(&mut self, hist: TrapezoidHist, keep: usize) {
        self.version = fresh_version();
        self.front.push_back(hist);
        while self.front.len() > keep.max(1) {
            self.front.pop_front();
        }
    }

    /// Front frames whose trapezoids are held (Ulrich's reference).
    pub fn front_len(&self) -> usize {
        self.front.len()
    }

    /// Forgets every frame (a new sequence starts).
    pub fn clear(&mut self) {
        self.version = fresh_version();
        self.frames.clear();
        self.front.clear();
    }

    /// Frames held for a family.
    pub fn len(&self, family: Family) -> usize {
        self.frames.get(&family).map_or(0, VecDeque::len)
    }

    /// Whether no frame is held for any family.
    pub fn is_empty(&self) -> bool {
        self.frames.values().all(VecDeque::is_empty)
    }

    fn of(&self, family: Family) -> Option<&VecDeque<BottomFrame>> {
        self.frames.get(&family).filter(|q| !q.is_empty())
    }

    /// The held frames of a family, oldest first; an error naming `method`
    /// when there are none.
    pub fn frames(&self, family: Family, method: &str) -> Result<&VecDeque<BottomFrame>> {
        self.of(family)
            .ok_or_else(|| Error::NoBottom(method.to_string()))
    }

    /// The trapezoid histograms of the held front frames, oldest first.
    pub fn trapezoids(&self) -> &VecDeque<TrapezoidHist> {
        &self.front
    }

    /// The front edge threshold: ceil(mean Sobel magnitude) over the held frames.
    pub fn edge_threshold(&self) -> u32 {
        let Some(q) = self.of(Family::Edges) else {
            return 0;
        };
        let sum: u64 = q.iter().map(|f| f.gradient_sum).sum();
        let pixels: u64 = q.iter().map(|f| f.pixels).sum();
        sum.div_ceil(pixels) as u32
    }

    /// Quartile fences of every feature of a family, over all pixels of the
    /// held frames; an error naming `method` when there are none.
    pub fn fences(&self, family: Family, params: &Params, method: &str) -> Result<Vec<[u32; 2]>> {
        let q = self.frames(family, method)?;
        let planes = q[0].features.len();
        Ok((0..planes)
            .into_par_iter()
            .map(|f| {
                let hists: Vec<&ValueHist> = q.iter().map(|fr| &fr.features[f]).collect();
                let (a, c) = quartiles_x4_of_hists(&hists);
                fence(a, c, params.iqr_quarters())
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_by_hand() {
        // 1..=8: positions 1.75 and 5.25 -> Q1 = 2.75, Q3 = 6.25.
        let mut v: Vec<u32> = vec![8, 3, 1, 5, 2, 7, 4, 6];
        assert_eq!(quartiles_x4(&mut v), (11, 25));
        // Five values: positions 1 and 3 exactly.
        let mut v = vec![10, 0, 40, 20, 30];
        assert_eq!(quartiles_x4(&mut v), (40, 120));
        let mut v = vec![7];
        assert_eq!(quartiles_x4(&mut v), (28, 28));
    }

    #[test]
    fn counting_and_selection_agree() {
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as u32
        };
        for n in [1usize, 2, 3, 4, 5, 7, 8, 100, 1001] {
            for top in [0u32, 1, 5, 961, 70_000] {
                let mut v: Vec<u32> = (0..n).map(|_| next() % (top + 1)).collect();
                let max = *v.iter().max().unwrap();
                let counted = quartiles_by_counting(&v, max);
                let (a, b) = v.split_at(n / 3);
                let (a, b) = (ValueHist::of(a), ValueHist::of(b));
                assert_eq!(quartiles_x4_of_hists(&[&a, &b]), counted, "n {n} top {top}");
                assert_eq!(counted, quartiles_by_selection(&mut v), "n {n} top {top}");
            }
        }
    }

    #[test]
    fn fences_by_hand() {
        // Q1 = 10, Q3 = 20, IQR = 10, factor 1.5: outliers below -5 or above 35.
        assert_eq!(fence(40, 80, 6), [0, 35]);
        // Q1 = 100, Q3 = 120: below 70 or above 150 -> lo 70, hi 150.
        assert_eq!(fence(400, 480, 6), [70, 150]);
        // Q1 = 2.75, Q3 = 6.25, IQR 3.5: below -2.5, above 11.5 -> hi 11.
        assert_eq!(fence(11, 25, 6), [0, 11]);
        // Q1 = 10.25, Q3 = 10.5: lo = 10.25 - 0.375 = 9.875 -> 10 (v < 9.875 iff v < 10).
        assert_eq!(fence(41, 42, 6), [10, 10]);
        // Factor 0: the fences are the quartiles themselves.
        assert_eq!(fence(41, 42, 0), [11, 10]);
    }
}
