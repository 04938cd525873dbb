//! The fused Laws pass: stage 4 of docs/SPEC.md (grey, local mean removed,
//! the 16 responses, their window energies, the 9 maps) and, on a front
//! plan, the fence tests and the mask, in one pass over row strips. No
//! response or energy plane is ever in memory: each strip keeps the rows of
//! g' it needs, a few rows of the horizontal responses, a ring of the
//! |F| rows in its energy window and one column sum per response, and slides
//! them down the strip as `box_columns` and `box_rows` slide their sums.
//!
//! It computes the reference's integers in another order:
//! - the local mean's box sum, the energy's box sums: the same sets of
//!   clamped samples (row y's window rows are {clamp(y+d)}, and row y+1's
//!   are those less clamp(y−r) plus clamp(y+r+1), as multisets), so the same
//!   sums;
//! - the 5x5 responses by rows then columns, `F = Σ_j V[j]·(Σ_i H[i]·g')`,
//!   the same integer sum regrouped; clamping is per coordinate, so the
//!   row pass at a clamped row is the clamped row's row pass;
//! - the local mean's division by the exact reciprocal (`fences::Divider`,
//!   exact for s ≤ 255·area, area ≤ 961).
//!
//! Bounds: |g'| ≤ 255, row responses |Σ_i H[i] g'| ≤ 16·255 = 4080,
//! |F| ≤ 65 280 < 2^16 (stored as u16), column sums ≤ 31·65 280, energies
//! ≤ 961·65 280, maps ≤ 2·that < 2^27: all in u32.

use super::fences::Divider;
use super::simd::avx2_build;
use super::strips::Strips;
use crate::twin::laws_combine::{ratio256, PAIRS};
use crate::twin::laws_filter::LAWS;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// What the pass computes: the Laws parameters of `Params`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LawsSpec {
    /// Remove the local mean first.
    pub remove_mean: bool,
    /// Side of the local mean's window.
    pub mean_window: u32,
    /// Side of the energy window.
    pub window: u32,
    /// Each map as a ratio to the L5L5 energy.
    pub normalise: bool,
}

/// The tests of a front plan: the 9 maps' fences, and where the results go.
pub struct Tested<'a> {
    /// [lo, hi] per map; a map outside is an outlier.
    pub fences: [[u32; 2]; 9],
    /// Floor where at most this many maps are outliers.
    pub max_outliers: u32,
    /// 255 floor, 0 obstacle, a byte a pixel.
    pub mask: &'a mut [u8],
    /// The outlier count per pixel, when asked.
    pub counts: Option<&'a mut [u32]>,
}

/// The fences of a Laws plan's reference data (9 pairs from word 0).
pub fn fences(refdata: &[u32]) -> [[u32; 2]; 9] {
    std::array::from_fn(|k| [refdata[2 * k], refdata[2 * k + 1]])
}

/// Per-strip working memory, kept between frames.
#[derive(Default)]
pub struct Scratch {
    level: Vec<i16>,
    sums: Vec<u32>,
    row_sums: Vec<u32>,
    rows: Vec<[i32; 16]>,
    row_tags: Vec<usize>,
    ring: Vec<[u16; 16]>,
    columns: Vec<[u32; 16]>,
    padded: Vec<[u32; 16]>,
}

impl Scratch {
    fn bytes(&self) -> usize {
        2 * self.level.capacity()
            + 4 * (self.sums.capacity() + self.row_sums.capacity())
            + 64 * (self.rows.capacity() + self.columns.capacity() + self.padded.capacity())
            + 32 * self.ring.capacity()
    }
}

/// Memory the pass keeps between frames (no allocation per frame once warm).
#[derive(Default)]
pub struct Workspace {
    grey: Vec<u8>,
    strips: Vec<Scratch>,
}

impl Workspace {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.grey.capacity() + self.strips.iter().map(Scratch::bytes).sum::<usize>()
    }
}

/// Runs the pass over a frame (packed RGB): the 9 maps into `maps` (9
/// planes of W·H, when given) and the tests into `tested` (when given).
/// `portable` keeps the portable build where the CPU has AVX2.
#[allow(clippy::too_many_arguments)]
pub fn run(
    spec: &LawsSpec,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &mut Workspace,
    maps: Option<&[AtomicU32]>,
    tested: Option<Tested<'_>>,
    portable: bool,
) {
    let n = width * height;
    ws.grey.resize(n, 0);
    ws.grey
        .par_chunks_mut(width.max(1) * 16)
        .zip(rgb.par_chunks(width.max(1) * 16))
        .for_each(|(g, px)| {
            for (g, &p) in g.iter_mut().zip(px) {
                *g = (crate::twin::colour::rgb_word(p) >> 24) as u8;
            }
        });
    let radius = (spec.window as usize).div_ceil(2);
    let strips = Strips::new(height, 4 * radius.max(1));
    let grey = &ws.grey;
    let avx2 = !portable && super::avx2_enabled();
    let (fences, max, counts, mask) = match tested {
        Some(t) => (Some(t.fences), t.max_outliers, t.counts, Some(t.mask)),
        None => (None, 0, None, None),
    };
    let jobs = strips
        .scratches(&mut ws.strips)
        .zip(strips.parts(width, mask))
        .zip(strips.parts(width, counts));
    strips
        .jobs(jobs)
        .for_each(|(rows, ((scratch, mask), counts))| {
            let mut out = StripOut {
                maps,
                fences: fences.as_ref(),
                max,
                mask,
                counts,
            };
            let (y0, y1) = (rows.start, rows.end);
            let frame = Frame {
                grey,
                width,
                height,
            };
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked at run time above).
                unsafe { strip_avx2(spec, &frame, y0, y1, scratch, &mut out) };
                return;
            }
            let _ = avx2;
            strip(spec, &frame, y0, y1, scratch, &mut out);
        });
}

struct Frame<'a> {
    grey: &'a [u8],
    width: usize,
    height: usize,
}

struct StripOut<'a, 'b> {
    maps: Option<&'b [AtomicU32]>,
    fences: Option<&'b [[u32; 2]; 9]>,
    max: u32,
    mask: Option<&'a mut [u8]>,
    counts: Option<&'a mut [u32]>,
}

avx2_build! {
    /// `strip` in AVX2 code.
    unsafe fn strip_avx2(
        spec: &LawsSpec,
        frame: &Frame,
        y0: usize,
        y1: usize,
        s: &mut Scratch,
        out: &mut StripOut,
    ) {
        strip(spec, frame, y0, y1, s, out)
    }
}

fn clamp(v: isize, n: usize) -> usize {
    v.clamp(0, n as isize - 1) as usize
}

/// The 16 coefficient lanes of tap i of the row pass (plane 4v+h takes H = LAWS[h]).
const ROW_TAPS: [[i32; 16]; 5] = {
    let mut t = [[0; 16]; 5];
    let mut i = 0;
    while i < 5 {
        let mut p = 0;
        while p < 16 {
            t[i][p] = LAWS[p % 4][i];
            p += 1;
        }
        i += 1;
    }
    t
};

/// The 16 coefficient lanes of tap j of the column pass (plane 4v+h takes V = LAWS[v]).
const COLUMN_TAPS: [[i32; 16]; 5] = {
    let mut t = [[0; 16]; 5];
    let mut j = 0;
    while j < 5 {
        let mut p = 0;
        while p < 16 {
            t[j][p] = LAWS[p / 4][j];
            p += 1;
        }
        j += 1;
    }
    t
};

/// Rows y0..y1 of the frame.
#[inline(always)]
fn strip(spec: &LawsSpec, f: &Frame, y0: usize, y1: usize, s: &mut Scratch, out: &mut StripOut) {
    let (w, h) = (f.width, f.height);
    let re = (spec.window as isize - 1) / 2;
    // The |F| rows the strip's energies read, and the g' rows those read.
    let fa = clamp(y0 as isize - re, h);
    let fb = clamp(y1 as isize - 1 + re, h);
    let ga = clamp(fa as isize - 2, h);
    let gb = clamp(fb as isize + 2, h);
    levels(spec, f, ga, gb, s);

    // Row responses: a small cache of rows, tagged by the row they hold.
    const ROW_SLOTS: usize = 8;
    s.rows.clear();
    s.rows.resize(ROW_SLOTS * w, [0; 16]);
    s.row_tags.clear();
    s.row_tags.resize(ROW_SLOTS, usize::MAX);
    // The |F| ring: slot src % K holds row src.
    let k = 2 * re as usize + 2;
    s.ring.clear();
    s.ring.resize(k * w, [0; 16]);
    let mut computed = fa; // rows fa..computed are in the ring
    let mut ensure = |src: usize, s: &mut Scratch| {
        while computed <= src {
            responses(f, computed, ga, s, k);
            computed += 1;
        }
    };
    // Column sums for row y0: every row of its window, with multiplicity.
    s.columns.clear();
    s.columns.resize(w, [0; 16]);
    for d in -re..=re {
        let src = clamp(y0 as isize + d, h);
        ensure(src, s);
        let slot = (src % k) * w;
        let (ring, columns) = (&s.ring, &mut s.columns);
        for (c, r) in columns.iter_mut().zip(&ring[slot..slot + w]) {
            for p in 0..16 {
                c[p] += r[p] as u32;
            }
        }
    }
    let re = re as usize;
    s.padded.clear();
    s.padded.resize(w + 2 * re, [0; 16]);
    for y in y0..y1 {
        if y > y0 {
            let leaving = clamp(y as isize - 1 - re as isize, h);
            let entering = clamp((y + re) as isize, h);
            if entering != leaving {
                ensure(entering, s);
                let (a, b) = ((entering % k) * w, (leaving % k) * w);
                let (ring, columns) = (&s.ring, &mut s.columns);
                for ((c, e), l) in columns.iter_mut().zip(&ring[a..a + w]).zip(&ring[b..b + w]) {
                    for p in 0..16 {
                        c[p] = c[p] + e[p] as u32 - l[p] as u32;
                    }
                }
            }
        }
        energies_row(spec, f, y, y0, s, out);
    }
}

/// g' rows ga..=gb into `s.level`: Y, less the floored local mean when asked.
#[inline(always)]
fn levels(spec: &LawsSpec, f: &Frame, ga: usize, gb: usize, s: &mut Scratch) {
    let (w, h) = (f.width, f.height);
    let rows = gb + 1 - ga;
    s.level.clear();
    s.level.resize(rows * w, 0);
    let grey_row = |y: usize| &f.grey[y * w..(y + 1) * w];
    if !spec.remove_mean {
        for y in ga..=gb {
            for (l, &g) in s.level[(y - ga) * w..(y - ga + 1) * w]
                .iter_mut()
                .zip(grey_row(y))
            {
                *l = g as i16;
            }
        }
        return;
    }
    let rm = (spec.mean_window as isize - 1) / 2;
    let divider = Divider::new(spec.mean_window * spec.mean_window);
    s.sums.clear();
    s.sums.resize(w, 0);
    for d in -rm..=rm {
        for (c, &g) in s.sums.iter_mut().zip(grey_row(clamp(ga as isize + d, h))) {
            *c += g as u32;
        }
    }
    let rmu = rm as usize;
    s.row_sums.clear();
    s.row_sums.resize(w + 2 * rmu, 0);
    for y in ga..=gb {
        if y > ga {
            let leaving = grey_row(clamp(y as isize - 1 - rm, h));
            let entering = grey_row(clamp(y as isize + rm, h));
            for ((c, &e), &l) in s.sums.iter_mut().zip(entering).zip(leaving) {
                *c = *c + e as u32 - l as u32;
            }
        }
        // The columns padded with rm copies of each end: the window of x
        // is then the plain run x..x+2rm.
        let (first, last) = (s.sums[0], s.sums[w - 1]);
        s.row_sums[..rmu].fill(first);
        s.row_sums[rmu..rmu + w].copy_from_slice(&s.sums);
        s.row_sums[rmu + w..].fill(last);
        let mut acc: u32 = s.row_sums[..2 * rmu].iter().sum();
        let level = &mut s.level[(y - ga) * w..(y - ga + 1) * w];
        for (x, (l, &g)) in level.iter_mut().zip(grey_row(y)).enumerate() {
            acc += s.row_sums[x + 2 * rmu];
            *l = (g as i32 - divider.div(acc) as i32) as i16;
            acc -= s.row_sums[x];
        }
    }
}

/// The row responses of g' row `y` (all 16 planes' lanes), cached.
#[inline(always)]
fn row_responses(f: &Frame, y: usize, ga: usize, s: &mut Scratch) -> usize {
    const ROW_SLOTS: usize = 8;
    let w = f.width;
    let slot = y % ROW_SLOTS;
    if s.row_tags[slot] != y {
        s.row_tags[slot] = y;
        let level = &s.level[(y - ga) * w..(y - ga + 1) * w];
        let out = &mut s.rows[slot * w..(slot + 1) * w];
        for (x, o) in out.iter_mut().enumerate() {
            let mut acc = [0i32; 16];
            for (i, taps) in ROW_TAPS.iter().enumerate() {
                let g = level[clamp(x as isize + i as isize - 2, w)] as i32;
                for p in 0..16 {
                    acc[p] += taps[p] * g;
                }
            }
            *o = acc;
        }
    }
    slot
}

/// |F| of row `src` (16 planes, lane 4v+h) into its ring slot.
#[inline(always)]
fn responses(f: &Frame, src: usize, ga: usize, s: &mut Scratch, k: usize) {
    let (w, h) = (f.width, f.height);
    // A plain loop: in array::from_fn the row filter was left a call,
    // outside the AVX2 build.
    let mut slots = [0usize; 5];
    for (j, slot) in slots.iter_mut().enumerate() {
        *slot = row_responses(f, clamp(src as isize + j as isize - 2, h), ga, s);
    }
    let ring = &mut s.ring[(src % k) * w..(src % k + 1) * w];
    for (x, r) in ring.iter_mut().enumerate() {
        let mut acc = [0i32; 16];
        for (j, taps) in COLUMN_TAPS.iter().enumerate() {
            let row = &s.rows[slots[j] * w + x];
            for p in 0..16 {
                acc[p] += taps[p] * row[p];
            }
        }
        for p in 0..16 {
            r[p] = acc[p].unsigned_abs() as u16;
        }
    }
}

/// Row y's energies from the column sums, then its maps and tests.
#[inline(always)]
fn energies_row(
    spec: &LawsSpec,
    f: &Frame,
    y: usize,
    y0: usize,
    s: &mut Scratch,
    out: &mut StripOut,
) {
    let w = f.width;
    let re = (spec.window as usize - 1) / 2;
    let (first, last) = (s.columns[0], s.columns[w - 1]);
    s.padded[..re].fill(first);
    s.padded[re..re + w].copy_from_slice(&s.columns);
    s.padded[re + w..].fill(last);
    let mut acc = [0u32; 16];
    for c in &s.padded[..2 * re] {
        for p in 0..16 {
            acc[p] += c[p];
        }
    }
    let n = w * f.height;
    let row = (y - y0) * w;
    for x in 0..w {
        let enter = s.padded[x + 2 * re];
        for p in 0..16 {
            acc[p] += enter[p];
        }
        // A plain loop, as in `responses`.
        let mut maps = [0u32; 9];
        for (m, v) in maps.iter_mut().enumerate() {
            let e = acc[PAIRS[m][0] as usize] + acc[PAIRS[m][1] as usize];
            *v = if spec.normalise {
                ratio256(e, acc[0])
            } else {
                e
            };
        }
        let leave = s.padded[x];
        for p in 0..16 {
            acc[p] -= leave[p];
        }
        let q = y * w + x;
        if let Some(planes) = out.maps {
            for (m, &v) in maps.iter().enumerate() {
                planes[m * n + q].store(v, Ordering::Relaxed);
            }
        }
        if let Some(fences) = out.fences {
            let mut c = 0u32;
            for (v, [lo, hi]) in maps.iter().zip(fences) {
                c += u32::from(v < lo || v > hi);
            }
            if let Some(counts) = out.counts.as_deref_mut() {
                counts[row + x] = c;
            }
            if let Some(mask) = out.mask.as_deref_mut() {
                mask[row + x] = if c <= out.max { 255 } else { 0 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twin::laws_combine;

    /// The reference's stage 4 on a grey image, straight from the twins'
    /// formulas (per pixel, no sliding): the 9 maps.
    #[allow(clippy::needless_range_loop)]
    fn reference_maps(spec: &LawsSpec, grey: &[u8], w: usize, h: usize) -> Vec<u32> {
        let at = |x: isize, y: isize| grey[clamp(y, h) * w + clamp(x, w)] as i32;
        let rm = (spec.mean_window as isize - 1) / 2;
        let area = (spec.mean_window * spec.mean_window) as i32;
        let level = |x: isize, y: isize| -> i32 {
            let (x, y) = (clamp(x, w) as isize, clamp(y, h) as isize);
            let mut g = at(x, y);
            if spec.remove_mean {
                let mut s = 0;
                for dy in -rm..=rm {
                    for dx in -rm..=rm {
                        s += at(x + dx, y + dy);
                    }
                }
                g -= s / area;
            }
            g
        };
        let mut levels = vec![0i32; w * h];
        for y in 0..h {
            for x in 0..w {
                levels[y * w + x] = level(x as isize, y as isize);
            }
        }
        let lv = |x: isize, y: isize| levels[clamp(y, h) * w + clamp(x, w)];
        let resp = |x: isize, y: isize, p: usize| -> u32 {
            let (v, hh) = (p / 4, p % 4);
            let mut f = 0;
            for j in 0..5 {
                for i in 0..5 {
                    f += LAWS[v][j] * LAWS[hh][i] * lv(x + i as isize - 2, y + j as isize - 2);
                }
            }
            f.unsigned_abs()
        };
        let mut energy = vec![0u32; 16 * w * h];
        let re = (spec.window as isize - 1) / 2;
        let mut fplanes = vec![0u32; 16 * w * h];
        for p in 0..16 {
            for y in 0..h {
                for x in 0..w {
                    fplanes[p * w * h + y * w + x] = resp(x as isize, y as isize, p);
                }
            }
        }
        for p in 0..16 {
            for y in 0..h as isize {
                for x in 0..w as isize {
                    let mut e = 0;
                    for dy in -re..=re {
                        for dx in -re..=re {
                            e += fplanes[p * w * h + clamp(y + dy, h) * w + clamp(x + dx, w)];
                        }
                    }
                    energy[p * w * h + y as usize * w + x as usize] = e;
                }
            }
        }
        let mut maps = vec![0u32; 9 * w * h];
        let pc = laws_combine::Params {
            n: (w * h) as u32,
            normalise: u32::from(spec.normalise),
            ..Default::default()
        };
        laws_combine::run(&pc, &energy, &mut maps);
        maps
    }

    fn noise(seed: u64, n: usize) -> Vec<u32> {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s & 0xff_ffff) as u32
            })
            .collect()
    }

    #[test]
    fn maps_and_tests_equal_the_direct_sums() {
        let cases = [
            (1, 1, 3, 3, true, false),
            (7, 5, 15, 15, true, false),
            (23, 41, 31, 3, true, true),
            (40, 9, 3, 31, false, false),
            (33, 30, 5, 7, false, true),
        ];
        for (k, &(w, h, window, mean_window, remove_mean, normalise)) in cases.iter().enumerate() {
            let spec = LawsSpec {
                remove_mean,
                mean_window,
                window,
                normalise,
            };
            let rgb = noise(k as u64 + 3, w * h);
            let grey: Vec<u8> = rgb
                .iter()
                .map(|&p| (crate::twin::colour::rgb_word(p) >> 24) as u8)
                .collect();
            let want = reference_maps(&spec, &grey, w, h);
            let n = w * h;
            // Fences around the median of each map, one empty, one open.
            let mut fences = [[0u32, u32::MAX]; 9];
            for (m, f) in fences.iter_mut().enumerate() {
                let mut v: Vec<u32> = want[m * n..(m + 1) * n].to_vec();
                v.sort();
                *f = match m {
                    3 => [5, 4],
                    4 => [0, u32::MAX],
                    _ => [v[n / 4], v[3 * n / 4]],
                };
            }
            for portable in [true, false] {
                let case = format!("{w}x{h} {spec:?} portable {portable}");
                let maps: Vec<AtomicU32> = (0..9 * n).map(|_| AtomicU32::new(0)).collect();
                let (mut mask, mut counts) = (vec![0u8; n], vec![0u32; n]);
                let tested = Tested {
                    fences,
                    max_outliers: 2,
                    mask: &mut mask,
                    counts: Some(&mut counts),
                };
                let mut ws = Workspace::default();
                run(
                    &spec,
                    &rgb,
                    w,
                    h,
                    &mut ws,
                    Some(&maps),
                    Some(tested),
                    portable,
                );
                let got: Vec<u32> = maps.into_iter().map(AtomicU32::into_inner).collect();
                assert_eq!(got, want, "{case}: maps");
                for q in 0..n {
                    let c = (0..9)
                        .filter(|&m| {
                            let v = want[m * n + q];
                            v < fences[m][0] || v > fences[m][1]
                        })
                        .count() as u32;
                    assert_eq!(counts[q], c, "{case}: count at {q}");
                    assert_eq!(mask[q], if c <= 2 { 255 } else { 0 }, "{case}: mask at {q}");
                }
            }
        }
    }
}
