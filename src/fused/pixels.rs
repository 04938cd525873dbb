//! The per-pixel kernels of the plans without a whole fused form (Ulrich's
//! `ulrich`, the trapezoid of Ulrich's reference, the learned methods'
//! colour stage), run by their twins' own per-pixel functions over
//! chunks of pixels on rayon's pool: the same words as the twins, in
//! parallel.

use crate::twin::colour::channel_words;
use crate::twin::{colour, ulrich_blur, ulrich_classify};
use rayon::prelude::*;

/// Pixels a job.
const CHUNK: usize = 4096;

/// `twin::colour::run`: the two channel words of every pixel.
pub fn colour(p: &colour::Params, rgb: &[u32], channels: &mut [u32]) {
    let n = p.n as usize;
    channels[..2 * n]
        .par_chunks_mut(2 * CHUNK)
        .zip(rgb[..n].par_chunks(CHUNK))
        .for_each(|(dst, src)| {
            for (d, &px) in dst.chunks_exact_mut(2).zip(src) {
                d.copy_from_slice(&channel_words(px));
            }
        });
}

/// `twin::ulrich_blur::run`, by `fused::blur` (rows in parallel).
pub fn ulrich_blur(p: &ulrich_blur::Params, rgb: &[u32], blurred: &mut [u32]) {
    let n = p.n as usize;
    super::blur::binomial_into(
        &rgb[..n],
        p.width as usize,
        p.height as usize,
        &mut blurred[..n],
    );
}

/// `twin::ulrich_classify::run`: each pixel's failed tests.
pub fn ulrich_classify(
    p: &ulrich_classify::Params,
    channels: &[u32],
    refdata: &[u32],
    count: &mut [u32],
) {
    let n = p.n as usize;
    count[..n]
        .par_chunks_mut(CHUNK)
        .zip(channels[..2 * n].par_chunks(2 * CHUNK))
        .for_each(|(dst, src)| {
            let chunk = ulrich_classify::Params {
                n: dst.len() as u32,
                ..*p
            };
            ulrich_classify::run(&chunk, src, refdata, dst);
        });
}
