//! The fused edges pass: stage 3 and its fence test in one pass, with no
//! gradient plane. Grey by stage 1's formula; a pixel is an edge when its
//! Sobel magnitude G = isqrt(gx² + gy²) reaches the threshold T, which is
//! gx² + gy² ≥ T² (isqrt is nondecreasing and isqrt(s) ≥ T ⟺ s ≥ T²), so
//! no root is taken; the edgeness is the window's count of edges, by
//! column counts slid down the rows of a strip and a run along the row,
//! the border replicated as everywhere (docs/SPEC.md, "The fused CPU path").

use super::strips::Strips;
use crate::twin::colour::rgb_word;
use rayon::prelude::*;

/// What an edges plan computes, as the fused pass needs it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EdgesSpec {
    /// Window side.
    pub window: u32,
}

/// Memory the pass keeps between frames.
#[derive(Default)]
pub struct Workspace {
    grey: Vec<u8>,
    edges: Vec<u8>,
}

impl Workspace {
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.grey.capacity() + self.edges.capacity()
    }

    /// Edge pixels of the last `run`.
    pub fn edge_count(&self) -> u64 {
        self.edges.iter().map(|&e| e as u64).sum()
    }

    /// The frame's grey levels, stage 1's formula.
    fn grey(&mut self, rgb: &[u32], width: usize) {
        self.grey.resize(rgb.len(), 0);
        self.grey
            .par_chunks_mut(width)
            .zip(rgb.par_chunks(width))
            .for_each(|(g, px)| {
                for (g, &p) in g.iter_mut().zip(px) {
                    *g = (rgb_word(p) >> 24) as u8;
                }
            });
    }
}

/// Σ G over the frame, G = isqrt(gx² + gy²) (stage 3's magnitude): what a
/// bottom frame's own edge threshold ⌈Σ G / N⌉ is made of.
pub fn gradient_sum(rgb: &[u32], width: usize, height: usize, ws: &mut Workspace) -> u64 {
    ws.grey(rgb, width);
    let grey = &ws.grey;
    (0..height)
        .into_par_iter()
        .map(|y| {
            let mut sum = 0u64;
            sobel_row(grey, width, height, y, |_, s| sum += isqrt_f64(s) as u64);
            sum
        })
        .sum()
}

/// ⌊√s⌋ by the f64 root: exact for s < 2^52 (a correctly rounded root of
/// a non-square lies more than an ulp from every integer); Sobel's s is at
/// most 2·1020².
fn isqrt_f64(s: u32) -> u32 {
    (s as f64).sqrt() as u32
}

/// A front run's test: the edgeness against [lo, hi], floor where at most
/// `max_outliers` (0 or 1) tests fail.
pub struct Tested<'a> {
    /// The edgeness fence.
    pub fence: [u32; 2],
    /// Floor where the count is at most this.
    pub max_outliers: u32,
    /// Mask bytes, one a pixel.
    pub mask: &'a mut [u8],
    /// The per-pixel count of failed tests, when asked.
    pub counts: Option<&'a mut [u32]>,
}

/// Runs the pass over a frame with edge threshold `threshold`: the
/// edgeness plane when given, and the test when given.
#[allow(clippy::too_many_arguments)]
pub fn run(
    spec: &EdgesSpec,
    rgb: &[u32],
    width: usize,
    height: usize,
    threshold: u32,
    ws: &mut Workspace,
    edgeness: Option<&mut [u32]>,
    tested: Option<Tested>,
) {
    let n = width * height;
    ws.grey(rgb, width);
    ws.edges.resize(n, 0);
    let t2 = threshold as u64 * threshold as u64;
    let grey = &ws.grey;
    ws.edges
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(y, e)| edge_row(grey, width, height, y, t2, e));
    let r = (spec.window as usize - 1) / 2;
    let strips = Strips::new(height, 4 * spec.window as usize);
    let edges = &ws.edges;
    let (fence, max, mask, counts) = match tested {
        Some(t) => (Some(t.fence), t.max_outliers, Some(t.mask), t.counts),
        None => (None, 0, None, None),
    };
    let jobs = strips
        .parts(width, edgeness)
        .zip(strips.parts(width, mask))
        .zip(strips.parts(width, counts));
    strips
        .jobs(jobs)
        .for_each(|(rows, ((mut e, mut m), mut c))| {
            let (y0, y1) = (rows.start, rows.end);
            let mut columns = vec![0u16; width];
            let clamp = |y: isize| y.clamp(0, height as isize - 1) as usize;
            for j in y0 as isize - r as isize..=y0 as isize + r as isize {
                for (col, &v) in columns.iter_mut().zip(&edges[clamp(j) * width..][..width]) {
                    *col += v as u16;
                }
            }
            let mut row = vec![0u32; width];
            for y in y0..y1 {
                if y > y0 {
                    let enter = &edges[clamp(y as isize + r as isize) * width..][..width];
                    let leave = &edges[clamp(y as isize - r as isize - 1) * width..][..width];
                    for ((col, &a), &b) in columns.iter_mut().zip(enter).zip(leave) {
                        *col = *col + a as u16 - b as u16;
                    }
                }
                window_row(&columns, r, &mut row);
                let at = (y - y0) * width;
                if let Some(e) = e.as_deref_mut() {
                    e[at..at + width].copy_from_slice(&row);
                }
                if let (Some([lo, hi]), Some(m)) = (fence, m.as_deref_mut()) {
                    let m = &mut m[at..at + width];
                    let mut c = c.as_deref_mut().map(|c| &mut c[at..at + width]);
                    for (x, &v) in row.iter().enumerate() {
                        let fails = u32::from(v < lo || v > hi);
                        m[x] = if fails <= max { 255 } else { 0 };
                        if let Some(c) = c.as_deref_mut() {
                            c[x] = fails;
                        }
                    }
                }
            }
        });
}

/// Row y's edge bits: 1 where gx² + gy² ≥ T².
fn edge_row(grey: &[u8], width: usize, height: usize, y: usize, t2: u64, out: &mut [u8]) {
    sobel_row(grey, width, height, y, |x, s| {
        out[x] = u8::from(s as u64 >= t2)
    });
}

/// Calls `f(x, gx² + gy²)` along row y (stage 3's Sobel, the border
/// replicated).
fn sobel_row(grey: &[u8], width: usize, height: usize, y: usize, mut f: impl FnMut(usize, u32)) {
    let row = |dy: isize| {
        let yy = (y as isize + dy).clamp(0, height as isize - 1) as usize;
        &grey[yy * width..][..width]
    };
    let (up, mid, down) = (row(-1), row(0), row(1));
    let last = width - 1;
    for x in 0..width {
        let (l, r) = (x.saturating_sub(1), (x + 1).min(last));
        let p = |line: &[u8], i: usize| line[i] as i32;
        let gx = (p(up, r) + 2 * p(mid, r) + p(down, r)) - (p(up, l) + 2 * p(mid, l) + p(down, l));
        let gy = (p(down, l) + 2 * p(down, x) + p(down, r)) - (p(up, l) + 2 * p(up, x) + p(up, r));
        f(x, (gx * gx + gy * gy) as u32);
    }
}

/// The window counts of one row from its column counts, the columns
/// clamped at both ends (replicate).
fn window_row(columns: &[u16], r: usize, out: &mut [u32]) {
    let width = columns.len();
    let col = |i: isize| columns[i.clamp(0, width as isize - 1) as usize] as u32;
    let mut acc: u32 = (-(r as isize)..=r as isize).map(col).sum();
    for (x, o) in out.iter_mut().enumerate() {
        *o = acc;
        let x = x as isize;
        acc = acc + col(x + r as isize + 1) - col(x - r as isize);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f64_root_is_the_integer_root_over_every_sobel_magnitude() {
        use crate::twin::common::isqrt;
        for s in 0..=2 * 1020 * 1020 + 1 {
            assert_eq!(isqrt_f64(s), isqrt(s), "{s}");
        }
    }

    /// Maps, counts and mask against stage 3 computed directly (per pixel,
    /// no sliding): random frames, sizes from 1x1, windows 3 to 31, the
    /// threshold at 0, a typical value and past every magnitude.
    #[test]
    fn the_pass_equals_the_direct_sums() {
        use crate::twin::common::isqrt;
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for &(w, h, window) in &[(1, 1, 3), (7, 5, 3), (23, 41, 15), (40, 9, 31), (33, 30, 5)] {
            let rgb: Vec<u32> = (0..w * h).map(|_| (next() & 0xff_ffff) as u32).collect();
            let grey = |x: i32, y: i32| {
                let (x, y) = (x.clamp(0, w as i32 - 1), y.clamp(0, h as i32 - 1));
                (rgb_word(rgb[y as usize * w + x as usize]) >> 24) as i32
            };
            let g = |x: i32, y: i32| {
                let gx = (grey(x + 1, y - 1) + 2 * grey(x + 1, y) + grey(x + 1, y + 1))
                    - (grey(x - 1, y - 1) + 2 * grey(x - 1, y) + grey(x - 1, y + 1));
                let gy = (grey(x - 1, y + 1) + 2 * grey(x, y + 1) + grey(x + 1, y + 1))
                    - (grey(x - 1, y - 1) + 2 * grey(x, y - 1) + grey(x + 1, y - 1));
                isqrt((gx * gx + gy * gy) as u32)
            };
            for threshold in [0, 1, 200, 1443] {
                let r = (window - 1) / 2;
                let mut want = vec![0u32; w * h];
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        let mut k = 0;
                        for dy in -r..=r {
                            for dx in -r..=r {
                                let (xx, yy) = (
                                    (x + dx).clamp(0, w as i32 - 1),
                                    (y + dy).clamp(0, h as i32 - 1),
                                );
                                k += u32::from(g(xx, yy) >= threshold);
                            }
                        }
                        want[y as usize * w + x as usize] = k;
                    }
                }
                let spec = EdgesSpec {
                    window: window as u32,
                };
                let (mut got, mut mask, mut counts) =
                    (vec![0u32; w * h], vec![0u8; w * h], vec![9u32; w * h]);
                let fence = [want[0].min(3), want[0].max(3)];
                let tested = Tested {
                    fence,
                    max_outliers: 0,
                    mask: &mut mask,
                    counts: Some(&mut counts),
                };
                run(
                    &spec,
                    &rgb,
                    w,
                    h,
                    threshold,
                    &mut Workspace::default(),
                    Some(&mut got),
                    Some(tested),
                );
                let case = format!("{w}x{h} w{window} T {threshold}");
                assert_eq!(got, want, "{case}: edgeness");
                let mut edges = 0;
                let mut sum = 0u64;
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        edges += u64::from(g(x, y) >= threshold);
                        sum += g(x, y) as u64;
                    }
                }
                let mut ws = Workspace::default();
                assert_eq!(
                    gradient_sum(&rgb, w, h, &mut ws),
                    sum,
                    "{case}: gradient sum"
                );
                run(&spec, &rgb, w, h, threshold, &mut ws, None, None);
                assert_eq!(ws.edge_count(), edges, "{case}: edge pixels");
                for (i, &v) in want.iter().enumerate() {
                    let fails = u32::from(v < fence[0] || v > fence[1]);
                    assert_eq!(counts[i], fails, "{case}: count at {i}");
                    assert_eq!(
                        mask[i],
                        if fails == 0 { 255 } else { 0 },
                        "{case}: mask at {i}"
                    );
                }
            }
        }
    }
}
