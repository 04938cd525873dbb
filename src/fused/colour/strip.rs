//! The strip pass: rows y0..y1 of a frame, the column histograms and
//! sums of every channel slid down the rows and each row's windows
//! handed to the run's sink (tests and mask, features, or distributions),
//! at the lane count the bins need, on the portable or the AVX2 build.

use super::distributions::{distribution_row, Counting};
use super::features::{feature_row, FeatureOut};
use super::outliers::count_row;
use super::sliding::{Row, Windows};
use super::spec::Prepared;
use super::workspace::Scratch;

/// Where a strip's rows go: the strip's own rows of the outputs.
pub(super) enum Sink<'a, 'b> {
    /// A front run's mask bytes and, when asked, the counts of failed tests.
    Mask {
        mask: &'a mut [u8],
        counts: Option<&'a mut [u32]>,
        max_outliers: u32,
    },
    /// A features run's buffers and, on a front plan, its mask and counts.
    Features {
        out: &'b FeatureOut<'b>,
        tested: Option<(&'a mut [u8], &'a mut [u32], u32)>,
    },
    /// A bottom run's counts of the feature values.
    Distributions(&'a mut Counting),
}

/// The strip pass at the lane count the bins need (8, 16 or 32), in the
/// build of the function it is written in (the portable `lanes_dispatch`
/// or `avx2::dispatch`).
macro_rules! by_lanes {
    ($p:expr, $($arg:expr),+) => {
        match $p.spec.bins {
            0..=8 => $crate::fused::colour::strip::strip::<8>($p, $($arg),+),
            9..=16 => $crate::fused::colour::strip::strip::<16>($p, $($arg),+),
            _ => $crate::fused::colour::strip::strip::<32>($p, $($arg),+),
        }
    };
}
pub(super) use by_lanes;

/// Rows y0..y1 of the frame into `sink`, on the AVX2 build where
/// `p` chose it, else the portable one.
#[allow(clippy::too_many_arguments)]
pub(super) fn lanes_dispatch(
    p: &Prepared,
    planes: &[[u8; 4]],
    width: usize,
    height: usize,
    y0: usize,
    y1: usize,
    scratch: &mut Scratch,
    sink: &mut Sink,
) {
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe { super::avx2::dispatch(p, planes, width, height, y0, y1, scratch, sink) };
        return;
    }
    by_lanes!(p, planes, width, height, y0, y1, scratch, sink)
}

/// A bin as a lane index: bins <= L, a power of two, so the mask changes
/// nothing and spares the bounds check.
#[inline(always)]
fn lane<const L: usize>(bin: u8) -> usize {
    bin as usize & (L - 1)
}

/// Row y clamped to the frame (the border replicated).
fn clamp_row(y: isize, height: usize) -> usize {
    y.clamp(0, height as isize - 1) as usize
}

/// Rows y0..y1 of the frame at L lanes a bin count (inlined into each
/// build's dispatch).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn strip<const L: usize>(
    p: &Prepared,
    planes: &[[u8; 4]],
    width: usize,
    height: usize,
    y0: usize,
    y1: usize,
    scratch: &mut Scratch,
    sink: &mut Sink,
) {
    let nch = p.spec.channels.len();
    let r = (p.spec.window as usize - 1) / 2;
    let span = width + 2 * r + 1; // padded columns: index x + r
    scratch.columns.clear();
    scratch.columns.resize(nch * span * L, 0);
    for v in [&mut scratch.sums, &mut scratch.squares] {
        v.clear();
        v.resize(nch * span, 0);
    }
    scratch.row_count.resize(width, 0);
    scratch.windows.resize(width * L, 0);
    scratch.window_sums.resize(width, 0);
    scratch.window_squares.resize(width, 0);
    let (columns, _) = scratch.columns.as_chunks_mut::<L>();
    let (windows, _) = scratch.windows.as_chunks_mut::<L>();
    let (wsums, wsquares) = (&mut scratch.window_sums, &mut scratch.window_squares);
    let mut onehot = [[0u16; L]; L];
    for (b, lanes) in onehot.iter_mut().enumerate() {
        lanes[b] = 1;
    }
    // The 2r+1 rows of y0's window.
    for j in y0 as isize - r as isize..=y0 as isize + r as isize {
        let row = &planes[clamp_row(j, height) * width..][..width];
        for c in 0..nch {
            let lut = &p.luts[c];
            let cols = &mut columns[c * span + r..][..width];
            let sums = &mut scratch.sums[c * span + r..][..width];
            let squares = &mut scratch.squares[c * span + r..][..width];
            for x in 0..width {
                let v = row[x][c];
                cols[x][lane::<L>(lut[v as usize])] += 1;
                sums[x] += v as u32;
                squares[x] += v as u32 * v as u32;
            }
        }
    }
    for y in y0..y1 {
        if y > y0 {
            let enter = &planes[clamp_row(y as isize + r as isize, height) * width..][..width];
            let leave = &planes[clamp_row(y as isize - r as isize - 1, height) * width..][..width];
            for c in 0..nch {
                let lut = &p.luts[c];
                let cols = &mut columns[c * span + r..][..width];
                let sums = &mut scratch.sums[c * span + r..][..width];
                let squares = &mut scratch.squares[c * span + r..][..width];
                for x in 0..width {
                    let (e, l) = (enter[x][c] as u32, leave[x][c] as u32);
                    let (plus, minus) = (lane::<L>(lut[e as usize]), lane::<L>(lut[l as usize]));
                    let col = &mut cols[x];
                    if L <= 16 {
                        // One vector add and subtract of one-hot lanes, not
                        // two read-modify-writes of one column's lanes in a chain.
                        let (plus, minus) = (&onehot[plus], &onehot[minus]);
                        for i in 0..L {
                            col[i] = col[i].wrapping_add(plus[i]).wrapping_sub(minus[i]);
                        }
                    } else {
                        // 32 lanes: LLVM leaves the one-hot form in scalar
                        // code, 32 adds where two do.
                        col[plus] = col[plus].wrapping_add(1);
                        col[minus] = col[minus].wrapping_sub(1);
                    }
                    sums[x] = sums[x] + e - l;
                    squares[x] = squares[x] + e * e - l * l;
                }
            }
        }
        scratch.row_count.fill(0);
        for c in 0..nch {
            let cols = &mut columns[c * span..][..span];
            let sums = &mut scratch.sums[c * span..][..span];
            let squares = &mut scratch.squares[c * span..][..span];
            // Replicate the border columns into the padding.
            for i in 0..r {
                cols[i] = cols[r];
                sums[i] = sums[r];
                squares[i] = squares[r];
            }
            for i in width + r..span {
                cols[i] = cols[width + r - 1];
                sums[i] = sums[width + r - 1];
                squares[i] = squares[width + r - 1];
            }
            let row = Row {
                cols,
                sums,
                squares,
                width,
                r,
            };
            row.windows(windows, wsums, wsquares);
            let row = Windows {
                counts: windows,
                sums: wsums,
                squares: wsquares,
            };
            match sink {
                Sink::Mask { .. } => count_row(p, c, &row, &mut scratch.row_count),
                Sink::Features { out, .. } => {
                    feature_row(p, c, &row, y, height, out, &mut scratch.row_count)
                }
                Sink::Distributions(d) => {
                    let samples = &planes[y * width..][..width];
                    distribution_row(p, c, &row, samples, &mut scratch.row_count, d)
                }
            }
        }
        let counts = &scratch.row_count;
        let (mask, dst, max) = match sink {
            Sink::Mask {
                mask,
                counts: dst,
                max_outliers,
            } => (
                &mut mask[(y - y0) * width..][..width],
                dst.as_deref_mut()
                    .map(|d| &mut d[(y - y0) * width..][..width]),
                *max_outliers,
            ),
            Sink::Features {
                tested: Some((mask, dst, max)),
                ..
            } => (
                &mut mask[(y - y0) * width..][..width],
                Some(&mut dst[(y - y0) * width..][..width]),
                *max,
            ),
            Sink::Features { tested: None, .. } | Sink::Distributions(_) => continue,
        };
        for (m, &k) in mask.iter_mut().zip(counts) {
            *m = if k <= max { 255 } else { 0 };
        }
        if let Some(dst) = dst {
            dst.copy_from_slice(counts);
        }
    }
}
