//! Twin of `shaders/ulrich_classify.wgsl`: Ulrich & Nourbakhsh's per-pixel
//! test against the trapezoid's reference histograms.

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        bins,
        ref_base,
        _p3,
    }
}

/// Words the kernel reads at `ref_base`: the smoothed hue counts [bins],
/// the intensity counts [bins], then the hue threshold, the intensity
/// threshold, the minimum saturation and the minimum intensity.
pub fn ref_words(bins: u32) -> u32 {
    2 * bins + 4
}

/// HSI saturation in 0..255 from a channel word 1 (R | G<<8 | B<<16 | Y<<24).
pub fn hsi_saturation(word1: u32) -> u32 {
    let r = word1 & 255;
    let g = (word1 >> 8) & 255;
    let b = (word1 >> 16) & 255;
    let sum = r + g + b;
    if sum == 0 {
        return 0;
    }
    (255 * (sum - 3 * r.min(g.min(b)))) / sum
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], refdata: &[u32], count: &mut [u32]) {
    let r = |i: u32| refdata[(p.ref_base + i) as usize];
    let bins = p.bins;
    for q in 0..p.n as usize {
        let (w0, w1) = (channels[2 * q], channels[2 * q + 1]);
        let hue = w0 & 255;
        let intensity = w0 >> 24;
        let (hue_thr, int_thr, s_min, i_min) = (
            r(2 * bins),
            r(2 * bins + 1),
            r(2 * bins + 2),
            r(2 * bins + 3),
        );
        let mut fails = 0;
        if r(bins + intensity * bins / 256) < int_thr {
            fails += 1;
        }
        if hsi_saturation(w1) >= s_min && intensity >= i_min && r(hue * bins / 180) < hue_thr {
            fails += 1;
        }
        count[q] = fails;
    }
}
