//! The frame's channel planes: each pixel's channel values in bytes, four
//! bytes a pixel (channel k of the spec in byte k), made once a frame
//! before the strips. HSV and ulrich-window's hue and intensity by the f32
//! forms of their divisions (exact, the tests check every colour), in
//! loops the compiler vectorises; other channel sets by the reference's
//! channel words.

use super::spec::ColourSpec;
use crate::twin::colour::{hsv_word, rgb_word};
use crate::twin::common::channel_value;
use rayon::prelude::*;

/// H, S and V of one pixel as `twin::colour::hsv` gives them, with the two
/// divisions done in f32: every dividend is below 2^18 and every divisor
/// below 2^10, so the correctly rounded f32 quotient never reaches the next
/// integer and its floor is the integer quotient (the test below checks
/// all 2^24 colours). No branch on the data but the hue's sector choice.
#[inline(always)]
pub fn hsv_f32(r: u32, g: u32, b: u32) -> [u32; 3] {
    let v = r.max(g.max(b));
    let d = v - r.min(g.min(b));
    let s = ((255 * d + v / 2) as f32 / v.max(1) as f32) as u32;
    let (base, num) = if v == r {
        (0i32, g as i32 - b as i32)
    } else if v == g {
        (60, b as i32 - r as i32)
    } else {
        (120, r as i32 - g as i32)
    };
    let di = d as i32;
    let top = ((base + 180) * 2 * di + 60 * num + di) as u32;
    let q = (top as f32 / (2 * d).max(1) as f32) as u32;
    let h = if q >= 180 { q - 180 } else { q };
    [if d > 0 { h } else { 0 }, s, v]
}

/// H, S, V of each pixel in bytes 0, 1, 2 (a loop without branches on
/// the data but selects, which the compiler vectorises).
#[inline(always)]
fn hsv_bytes(dst: &mut [[u8; 4]], src: &[u32]) {
    for (d, &px) in dst.iter_mut().zip(src) {
        let [h, s, v] = hsv_f32(px & 255, (px >> 8) & 255, (px >> 16) & 255);
        *d = [h as u8, s as u8, v as u8, 0];
    }
}

/// H and the intensity (R+G+B)/3 of each pixel in bytes 0 and 1, as
/// `hsv_word` gives them (`ulrich-window`'s channels); a loop the compiler
/// vectorises, as `hsv_bytes`.
#[inline(always)]
fn hue_intensity_bytes(dst: &mut [[u8; 4]], src: &[u32]) {
    for (d, &px) in dst.iter_mut().zip(src) {
        let (r, g, b) = (px & 255, (px >> 8) & 255, (px >> 16) & 255);
        let [h, _, _] = hsv_f32(r, g, b);
        *d = [h as u8, ((r + g + b) / 3) as u8, 0, 0];
    }
}

/// `hsv_bytes` (`hsv`) or `hue_intensity_bytes`.
#[inline(always)]
pub(super) fn channel_bytes(hsv: bool, dst: &mut [[u8; 4]], src: &[u32]) {
    if hsv {
        hsv_bytes(dst, src)
    } else {
        hue_intensity_bytes(dst, src)
    }
}

/// The frame's channel values, four bytes a pixel (channel k of the spec
/// in byte k), into `out`; `avx2` runs the AVX2 build of the HSV and
/// hue-intensity conversions (only where the CPU has it).
pub(super) fn channel_planes(
    spec: &ColourSpec,
    rgb: &[u32],
    width: usize,
    avx2: bool,
    out: &mut Vec<[u8; 4]>,
) {
    out.resize(rgb.len(), [0; 4]);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    let hsv = spec.channels.iter().any(|&(c, _)| c < 4);
    let rgbw = spec.channels.iter().any(|&(c, _)| c >= 4);
    let hsv_only = spec.channels == [(0, 180), (1, 256), (2, 256)];
    let hue_intensity = spec.channels == [(0, 180), (3, 256)];
    out.par_chunks_mut(width * 16)
        .zip(rgb.par_chunks(width * 16))
        .for_each(|(dst, src)| {
            if hsv_only || hue_intensity {
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU has AVX2 (checked at run time when the spec was prepared).
                    unsafe { super::avx2::channel_bytes(hsv_only, dst, src) };
                    return;
                }
                channel_bytes(hsv_only, dst, src);
                return;
            }
            for (d, &px) in dst.iter_mut().zip(src) {
                let words = [
                    if hsv { hsv_word(px) } else { 0 },
                    if rgbw { rgb_word(px) } else { 0 },
                ];
                for (k, &(c, _)) in spec.channels.iter().enumerate() {
                    d[k] = channel_value(words[(c / 4) as usize], c) as u8;
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_channel_bytes_equal_the_reference_for_every_colour() {
        use crate::fused::colour::avx2;
        if !crate::fused::simd::avx2_detected() {
            eprintln!("no AVX2 on this CPU: the portable build is the one that runs");
            return;
        }
        for r in 0..256u32 {
            let src: Vec<u32> = (0..65536u32).map(|gb| r | (gb << 8)).collect();
            let mut dst = vec![[0u8; 4]; src.len()];
            let mut hi = dst.clone();
            // SAFETY: AVX2 was detected above.
            unsafe { avx2::channel_bytes(true, &mut dst, &src) };
            unsafe { avx2::channel_bytes(false, &mut hi, &src) };
            for ((&px, d), e) in src.iter().zip(&dst).zip(&hi) {
                let [h, s, v] = crate::twin::colour::hsv(px & 255, (px >> 8) & 255, px >> 16);
                assert_eq!(*d, [h as u8, s as u8, v as u8, 0], "rgb {px:06x}");
                let i = hsv_word(px) >> 24;
                assert_eq!(*e, [h as u8, i as u8, 0, 0], "rgb {px:06x}: H and I");
            }
        }
    }

    #[test]
    fn hsv_in_f32_equals_the_reference_for_every_colour() {
        for r in 0..256u32 {
            for g in 0..256u32 {
                for b in 0..256u32 {
                    assert_eq!(
                        super::hsv_f32(r, g, b),
                        crate::twin::colour::hsv(r, g, b),
                        "rgb {r} {g} {b}"
                    );
                }
            }
        }
    }
}
