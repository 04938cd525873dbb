//! The general form of a layer (`twin::conv`), for what the packed tiles
//! (`tile`) do not take: no AVX2, weights or activations past i16, other
//! kernels and strides. The same i32 sums as the twin, tap by tap over
//! whole rows instead of value by value, so the inner loop is a
//! multiply-add along a row that the compiler vectorises (plain sources at
//! stride 1). The order of an i32 sum does not change it (wrapping or
//! not), so the results are the twin's, word for word.

use crate::fused::simd::avx2_build;
use crate::twin::conv::Params;
use rayon::prelude::*;

/// Runs the layer, its output channels on every core, on the AVX2 build
/// (`simd`, where the CPU has it) or the portable one. An upsampled source
/// is first expanded to the input's size (value at (X, Y) = src[Y>>1][X>>1],
/// what the twin reads there), so every source is read as a plain one.
pub(super) fn run(p: &Params, a: &[u32], b: &[u32], weights: &[u32], out: &mut [u32], simd: bool) {
    let expand = |src: &[u32], channels: u32| -> Vec<u32> {
        let (iw, ih) = (p.in_width as usize, p.in_height as usize);
        let (sw, sh) = (iw.div_ceil(2), ih.div_ceil(2));
        let mut e = Vec::with_capacity(channels as usize * iw * ih);
        for c in 0..channels as usize {
            for y in 0..ih {
                let row = &src[(c * sh + (y >> 1)) * sw..][..sw];
                e.extend((0..iw).map(|x| row[x >> 1]));
            }
        }
        e
    };
    let ea = (p.a_up == 1).then(|| expand(a, p.a_channels));
    let eb = (p.b_up == 1 && p.b_channels > 0).then(|| expand(b, p.b_channels));
    let plain = Params {
        a_up: 0,
        b_up: 0,
        ..*p
    };
    let (a, b) = (ea.as_deref().unwrap_or(a), eb.as_deref().unwrap_or(b));
    // At stride 2, each row split into its even and odd columns, so that a
    // tap reads a contiguous run (column 2x + dx is x + (dx − par)/2 of
    // parity par = dx mod 2).
    let split = p.stride == 2;
    let halve = |src: &[u32], channels: u32| -> Vec<u32> {
        let (iw, ih) = (p.in_width as usize, p.in_height as usize);
        let half = iw.div_ceil(2);
        let mut e = vec![0u32; channels as usize * ih * 2 * half];
        for (r, row) in src[..channels as usize * ih * iw].chunks(iw).enumerate() {
            let out = &mut e[r * 2 * half..(r + 1) * 2 * half];
            for (x, &v) in row.iter().enumerate() {
                out[(x & 1) * half + (x >> 1)] = v;
            }
        }
        e
    };
    let (sa, sb) = if split {
        (halve(a, p.a_channels), halve(b, p.b_channels))
    } else {
        (Vec::new(), Vec::new())
    };
    let (a, b) = if split { (&sa[..], &sb[..]) } else { (a, b) };
    let cells = (p.out_width * p.out_height) as usize;
    let avx2 = simd && crate::fused::avx2_enabled();
    out[..p.n as usize]
        .par_chunks_mut(cells)
        .enumerate()
        .for_each(|(o, chunk)| {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked at run time above).
                unsafe { channel_avx2(&plain, a, b, weights, o as u32, chunk, split) };
                return;
            }
            let _ = avx2;
            channel(&plain, a, b, weights, o as u32, chunk, split)
        });
}

avx2_build! {
    /// `channel` compiled for AVX2 (8 i32 lanes a multiply), chosen at run time.
    unsafe fn channel_avx2(
        p: &Params,
        a: &[u32],
        b: &[u32],
        weights: &[u32],
        o: u32,
        out: &mut [u32],
        split: bool,
    ) {
        channel(p, a, b, weights, o, out, split)
    }
}

/// The output columns x whose sample s·x + d (d = kx − pad) lies in 0..side.
fn columns(stride: i32, d: i32, side: i32, outs: i32) -> std::ops::Range<usize> {
    // s·x + d ≥ 0  ⟺  x ≥ ⌈−d/s⌉;  s·x + d < side  ⟺  x ≤ ⌊(side − 1 − d)/s⌋.
    let lo = (-d).max(0).div_euclid(stride) + i32::from((-d).max(0) % stride != 0);
    let hi = (side - 1 - d).div_euclid(stride) + 1;
    let (lo, hi) = (lo.clamp(0, outs), hi.clamp(0, outs));
    lo as usize..hi.max(lo) as usize
}

/// Output channel o, as `twin::conv::channel` computes it; with `split`
/// (stride 2) the sources' rows are split into even and odd columns.
#[inline(always)]
fn channel(
    p: &Params,
    a: &[u32],
    b: &[u32],
    weights: &[u32],
    o: u32,
    out: &mut [u32],
    split: bool,
) {
    let (ow, oh) = (p.out_width as usize, p.out_height as usize);
    let (k, cin) = (p.kernel, p.a_channels + p.b_channels);
    let taps = cin * k * k;
    let pad = ((k - 1) / 2) as i32;
    let stride = p.stride as i32;
    let bias = weights[(p.base + p.out_channels * taps + o) as usize] as i32;
    let mut acc = vec![bias; ow * oh];
    // `run_build` made every source plain (upsampled ones expanded), and
    // split the rows by parity at stride 2.
    debug_assert!(p.a_up == 0 && p.b_up == 0 && (p.stride == 2) == split);
    let (sw, sh) = (p.in_width as usize, p.in_height as usize);
    let (row_words, half) = if split {
        (2 * sw.div_ceil(2), sw.div_ceil(2))
    } else {
        (sw, sw)
    };
    for c in 0..cin {
        let (src, ch) = if c < p.a_channels {
            (a, c)
        } else {
            (b, c - p.a_channels)
        };
        let size = sh * row_words;
        let plane = &src[ch as usize * size..(ch as usize + 1) * size];
        for ky in 0..k {
            let dy = ky as i32 - pad;
            let rows = columns(stride, dy, sh as i32, oh as i32);
            for kx in 0..k {
                let w = weights[(p.base + ((o * cin + c) * k + ky) * k + kx) as usize] as i32;
                if w == 0 {
                    continue;
                }
                let dx = kx as i32 - pad;
                let xs = columns(stride, dx, sw as i32, ow as i32);
                // Column s·x + dx of a row: at stride 1, x + dx; at stride 2,
                // x + (dx − par)/2 of the row's parity par = dx mod 2.
                let (par, shift) = if split {
                    let par = dx.rem_euclid(2);
                    (par as usize, (dx - par) / 2)
                } else {
                    (0, dx)
                };
                let start = (xs.start as i32 + shift) as usize;
                for y in rows.clone() {
                    let ry = (stride * y as i32 + dy) as usize;
                    let row = &plane[ry * row_words + par * half..][..half];
                    let accs = &mut acc[y * ow..(y + 1) * ow];
                    for (s, &v) in accs[xs.clone()]
                        .iter_mut()
                        .zip(&row[start..start + xs.len()])
                    {
                        *s += w * v as i32;
                    }
                }
            }
        }
    }
    for (v, &s) in out.iter_mut().zip(&acc) {
        *v = if p.relu == 1 {
            let s = if p.shift > 0 {
                (s + (1 << (p.shift - 1))) >> p.shift
            } else {
                s
            };
            s.clamp(0, 255) as u32
        } else {
            s as u32
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_the_samples_inside() {
        for stride in 1..=2 {
            for d in -1..=1 {
                for side in 1..9 {
                    let outs = if stride == 2 { (side + 1) / 2 } else { side };
                    let want: Vec<usize> = (0..outs)
                        .filter(|&x| (0..side).contains(&(stride * x + d)))
                        .map(|x| x as usize)
                        .collect();
                    let got: Vec<usize> = columns(stride, d, side, outs).collect();
                    assert_eq!(got, want, "stride {stride} d {d} side {side}");
                }
            }
        }
    }
}
