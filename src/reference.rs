//! The bottom reference: what the floor looks like to the bottom camera,
//! from the features of the last k bottom frames. It turns them into the
//! per-frame reference data of a front plan: quartile fences for the
//! outlier methods; bottom histograms, edge fraction, Laws means and integer
//! thresholds for the distance methods; the edge threshold. All integer
//! (u64/i128 on the host), by the rules of docs/SPEC.md ("Stage 5").

use crate::error::{Error, Result};
use crate::method::{Family, Method, Test};
use crate::params::{to_q16, Params};
use crate::plan::RefLayout;
use std::collections::{HashMap, VecDeque};

/// The features of one bottom frame, as the reference keeps them.
#[derive(Clone, Debug)]
pub struct BottomFrame {
    /// The family they belong to.
    pub family: Family,
    /// Pixels in the frame.
    pub pixels: u64,
    /// Every feature plane of the family, one value a pixel, in feature order.
    pub features: Vec<Vec<u32>>,
    /// Whole-image bin counts per channel (colour families).
    pub whole_hist: Vec<Vec<u64>>,
    /// Sum of the Sobel magnitudes (edges).
    pub gradient_sum: u64,
    /// Pixels whose magnitude is at or above the frame's own mean (edges).
    pub edge_pixels: u64,
    /// Sum over the pixels of each Laws map (laws).
    pub map_sums: Vec<u64>,
}

/// First and third quartiles, times 4, by linear interpolation between
/// order statistics (numpy's default rule): Q(p) at position p * (n - 1).
pub fn quartiles_x4(values: &mut [u32]) -> (i64, i64) {
    assert!(!values.is_empty(), "quartiles of no values");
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

fn ceil_div(a: i128, b: i128) -> i128 {
    a.div_euclid(b) + i128::from(a.rem_euclid(b) != 0)
}

fn clamp_u32(v: i128) -> u32 {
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

/// Whether pixel (x, y) of a w x h frame lies in the reference trapezoid:
/// rows from the bottom up to `height * h` (at least one), its width
/// shrinking linearly from `bottom_width * w` at the bottom row to
/// `top_width * w` at its top, centred.
pub fn in_trapezoid(x: u32, y: u32, w: u32, h: u32, u: &crate::params::UlrichParams) -> bool {
    let rows = ((u.height * h as f64).round() as u32).clamp(1, h);
    let top = h - rows;
    if y < top {
        return false;
    }
    let t = if rows > 1 {
        (h - 1 - y) as f64 / (rows - 1) as f64
    } else {
        0.0
    };
    let half = w as f64 / 2.0 * (u.bottom_width * (1.0 - t) + u.top_width * t);
    (x as f64 + 0.5 - w as f64 / 2.0).abs() <= half
}

/// The trapezoid histograms of a frame from its (blurred) channel plane.
pub fn trapezoid_hist(
    channels: &[u32],
    w: u32,
    h: u32,
    u: &crate::params::UlrichParams,
) -> TrapezoidHist {
    let bins = u.bins;
    let (s_min, i_min) = ulrich_minima(u);
    let mut hist = TrapezoidHist {
        hue: vec![0; bins as usize],
        intensity: vec![0; bins as usize],
    };
    for y in 0..h {
        for x in 0..w {
            if !in_trapezoid(x, y, w, h, u) {
                continue;
            }
            let p = (y * w + x) as usize;
            let (w0, w1) = (channels[2 * p], channels[2 * p + 1]);
            let (hue, intensity) = (w0 & 255, w0 >> 24);
            hist.intensity[(intensity * bins / 256) as usize] += 1;
            if crate::cpu::ulrich_classify::hsi_saturation(w1) >= s_min && intensity >= i_min {
                hist.hue[(hue * bins / 180) as usize] += 1;
            }
        }
    }
    hist
}

/// The saturation and intensity minima in 0..255: round(255 * fraction).
pub fn ulrich_minima(u: &crate::params::UlrichParams) -> (u32, u32) {
    (
        (255.0 * u.min_saturation).round() as u32,
        (255.0 * u.min_intensity).round() as u32,
    )
}

/// Low-pass filter over bins, (1 2 1): circular for hue, replicate for intensity.
pub fn smooth_bins(c: &[u64], circular: bool) -> Vec<u64> {
    let n = c.len();
    (0..n)
        .map(|b| {
            let (l, r) = if circular {
                ((b + n - 1) % n, (b + 1) % n)
            } else {
                (b.saturating_sub(1), (b + 1).min(n - 1))
            };
            c[l] + 2 * c[b] + c[r]
        })
        .collect()
}

/// Never an outlier.
const OPEN: [u32; 2] = [0, u32::MAX];

/// The bottom frames seen lately, per family.
#[derive(Clone, Debug)]
pub struct Reference {
    history: usize,
    frames: HashMap<Family, VecDeque<BottomFrame>>,
    front: VecDeque<TrapezoidHist>,
}

impl Reference {
    /// An empty reference that keeps the last `history` frames per family.
    pub fn new(history: usize) -> Reference {
        Reference {
            history: history.max(1),
            frames: HashMap::new(),
            front: VecDeque::new(),
        }
    }

    /// Adds a frame, dropping the oldest of its family beyond the history.
    pub fn push(&mut self, frame: BottomFrame) {
        let q = self.frames.entry(frame.family).or_default();
        q.push_back(frame);
        while q.len() > self.history {
            q.pop_front();
        }
    }

    /// Adds the trapezoid histograms of a front frame, keeping the last `keep`.
    pub fn push_front(&mut self, hist: TrapezoidHist, keep: usize) {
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

    /// The front edge threshold: ceil(mean Sobel magnitude) over the held frames.
    pub fn edge_threshold(&self) -> u32 {
        let Some(q) = self.of(Family::Edges) else {
            return 0;
        };
        let sum: u64 = q.iter().map(|f| f.gradient_sum).sum();
        let pixels: u64 = q.iter().map(|f| f.pixels).sum();
        sum.div_ceil(pixels) as u32
    }

    /// Quartile fences of every feature of a family, over all pixels of the held frames.
    pub fn fences(&self, family: Family, params: &Params) -> Vec<[u32; 2]> {
        let Some(q) = self.of(family) else {
            return Vec::new();
        };
        let planes = q[0].features.len();
        (0..planes)
            .map(|f| {
                let mut values: Vec<u32> = q
                    .iter()
                    .flat_map(|fr| fr.features[f].iter().copied())
                    .collect();
                let (a, c) = quartiles_x4(&mut values);
                fence(a, c, params.iqr_quarters())
            })
            .collect()
    }

    /// The reference data of a front plan for `method`, laid out as `layout`.
    pub fn refdata(
        &self,
        method: Method,
        params: &Params,
        layout: &RefLayout,
        window_area: u32,
    ) -> Result<Vec<u32>> {
        let family = method.family;
        let mut data = vec![0u32; layout.len as usize];
        if family == Family::Ulrich {
            self.ulrich_refdata(method, params, layout, window_area, &mut data)?;
            return Ok(data);
        }
        let q = self
            .of(family)
            .ok_or_else(|| Error::NoBottom(method.to_string()))?;
        let mut fences: Vec<[u32; 2]> = Vec::new();
        let pixels: u128 = q.iter().map(|f| f.pixels as u128).sum();
        match (family, method.test) {
            (Family::Laws, Test::Outlier) => {
                fences = self.fences(family, params);
                for (k, f) in fences.iter_mut().enumerate() {
                    if !params.laws_selected(k) {
                        *f = OPEN;
                    }
                }
            }
            (_, Test::Outlier) => fences = self.fences(family, params),
            (Family::Hsv | Family::Rgb, Test::Distance) => {
                let t = if family == Family::Hsv {
                    params.distance.hsv
                } else {
                    params.distance.rgb
                };
                for (c, &tc) in t.iter().enumerate() {
                    fences.push([0, (to_q16(tc) * window_area as u64) as u32]);
                    for b in 0..params.bins as usize {
                        let y: u128 = q.iter().map(|f| f.whole_hist[c][b] as u128).sum();
                        data[(layout.q_base as usize) + c * params.bins as usize + b] =
                            ((y * 65536 + pixels / 2) / pixels) as u32;
                    }
                }
            }
            (Family::Edges, Test::Distance) => {
                let e: i128 = q.iter().map(|f| f.edge_pixels as i128).sum();
                let (n, t, area) = (
                    pixels as i128,
                    to_q16(params.distance.edges) as i128,
                    window_area as i128,
                );
                let lo = ceil_div(area * (e * 65536 - t * n), 65536 * n);
                let hi = (area * (e * 65536 + t * n)).div_euclid(65536 * n);
                fences.push([clamp_u32(lo), clamp_u32(hi)]);
            }
            (Family::Ulrich, _) => unreachable!("handled above"),
            (Family::Laws, Test::Distance) => {
                let (n, t) = (pixels as i128, to_q16(params.distance.laws) as i128);
                for k in 0..9 {
                    if !params.laws_selected(k) {
                        fences.push(OPEN);
                        continue;
                    }
                    let s: i128 = q.iter().map(|f| f.map_sums[k] as i128).sum();
                    let lo = ceil_div(s * (65536 - t), 65536 * n);
                    let hi = (s * (65536 + t)).div_euclid(65536 * n);
                    fences.push([clamp_u32(lo), clamp_u32(hi)]);
                }
            }
        }
        assert_eq!(fences.len() as u32, layout.fences, "fences for {method}");
        for (f, [lo, hi]) in fences.iter().enumerate() {
            data[2 * f] = *lo;
            data[2 * f + 1] = *hi;
        }
        data[layout.thr_index as usize] = self.edge_threshold();
        Ok(data)
    }
}

impl Reference {
    /// Ulrich's reference data: the smoothed trapezoid histograms summed
    /// over the held front frames, with integer thresholds.
    fn ulrich_refdata(
        &self,
        method: Method,
        params: &Params,
        layout: &RefLayout,
        window_area: u32,
        data: &mut [u32],
    ) -> Result<()> {
        if self.front.is_empty() {
            return Err(Error::NoTrapezoid(method.to_string()));
        }
        let u = &params.ulrich;
        let bins = u.bins as usize;
        let sum = |pick: fn(&TrapezoidHist) -> &Vec<u64>| -> Vec<u64> {
            (0..bins)
                .map(|b| self.front.iter().map(|h| pick(h)[b]).sum())
                .collect()
        };
        let hue = smooth_bins(&sum(|h| &h.hue), true);
        let intensity = smooth_bins(&sum(|h| &h.intensity), false);
        let base = layout.q_base as usize;
        match method.test {
            Test::Outlier => {
                let thr = |f: f64, c: &[u64]| {
                    ((f * c.iter().sum::<u64>() as f64).ceil() as u64).min(u32::MAX as u64) as u32
                };
                for b in 0..bins {
                    data[base + b] = hue[b].min(u32::MAX as u64) as u32;
                    data[base + bins + b] = intensity[b].min(u32::MAX as u64) as u32;
                }
                let (s_min, i_min) = ulrich_minima(u);
                data[base + 2 * bins] = thr(u.hue_threshold, &hue);
                data[base + 2 * bins + 1] = thr(u.intensity_threshold, &intensity);
                data[base + 2 * bins + 2] = s_min;
                data[base + 2 * bins + 3] = i_min;
            }
            Test::Distance => {
                for (k, counts) in [&hue, &intensity].into_iter().enumerate() {
                    let total: u128 = counts.iter().map(|&c| c as u128).sum::<u128>().max(1);
                    for b in 0..bins {
                        data[base + k * bins + b] =
                            ((counts[b] as u128 * 65536 + total / 2) / total) as u32;
                    }
                    data[2 * k] = 0;
                    data[2 * k + 1] = (to_q16(u.window_threshold[k]) * window_area as u64) as u32;
                }
            }
        }
        Ok(())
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
