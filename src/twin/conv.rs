//! Twin of `shaders/conv.wgsl`: one layer of the convolutional classifier,
//! one thread an output value (channel o, cell x, y): the i32 sum
//! `b[o] + Σ_c Σ_ky Σ_kx w[o][c][ky][kx]·in_c(stride·x + kx − pad, stride·y + ky − pad)`
//! over the channels of source a then source b (zero outside the input,
//! an upsampled source read at (X>>1, Y>>1)), then with relu
//! clamp((acc + 2^(shift−1)) >> shift, 0, 255), else the i32 itself.
//! `learn::cnn` bounds every sum below 2^26 in magnitude.

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        out_width,
        out_height,
        in_width,
        in_height,
        stride,
        kernel,
        relu,
        shift,
        out_channels,
        a_channels,
        a_up,
        b_channels,
        b_up,
        base,
        _p15,
    }
}

/// The sizes of a source of the layer: the input's, or half of it (rounded up) upsampled.
fn source_size(p: &Params, up: u32) -> (u32, u32) {
    if up == 1 {
        (p.in_width.div_ceil(2), p.in_height.div_ceil(2))
    } else {
        (p.in_width, p.in_height)
    }
}

/// Input channel c at (x, y) of the layer's input: 0 outside it.
#[inline(always)]
fn input(p: &Params, a: &[u32], b: &[u32], c: u32, x: i32, y: i32) -> i32 {
    if x < 0 || y < 0 || x >= p.in_width as i32 || y >= p.in_height as i32 {
        return 0;
    }
    let (src, ch, up) = if c < p.a_channels {
        (a, c, p.a_up)
    } else {
        (b, c - p.a_channels, p.b_up)
    };
    let (sw, sh) = source_size(p, up);
    let (sx, sy) = if up == 1 {
        (x as u32 >> 1, y as u32 >> 1)
    } else {
        (x as u32, y as u32)
    };
    src[((ch * sh + sy) * sw + sx) as usize] as i32
}

/// The output value of thread t.
#[inline(always)]
pub fn value(p: &Params, a: &[u32], b: &[u32], weights: &[u32], t: u32) -> u32 {
    let cells = p.out_width * p.out_height;
    let (o, r) = (t / cells, t % cells);
    let (x, y) = (r % p.out_width, r / p.out_width);
    let (k, cin) = (p.kernel, p.a_channels + p.b_channels);
    let taps = cin * k * k;
    let pad = ((k - 1) / 2) as i32;
    let mut acc = weights[(p.base + p.out_channels * taps + o) as usize] as i32;
    for c in 0..cin {
        for ky in 0..k {
            for kx in 0..k {
                let sx = (p.stride * x) as i32 + kx as i32 - pad;
                let sy = (p.stride * y) as i32 + ky as i32 - pad;
                let w = weights[(p.base + ((o * cin + c) * k + ky) * k + kx) as usize] as i32;
                acc += w * input(p, a, b, c, sx, sy);
            }
        }
    }
    if p.relu == 1 {
        if p.shift > 0 {
            acc = (acc + (1 << (p.shift - 1))) >> p.shift;
        }
        acc.clamp(0, 255) as u32
    } else {
        acc as u32
    }
}

/// Output channel o (its `out_width·out_height` values), as the threads of
/// that channel compute them; the fast CPU path runs channels in parallel.
pub fn channel(p: &Params, a: &[u32], b: &[u32], weights: &[u32], o: u32, out: &mut [u32]) {
    let cells = p.out_width * p.out_height;
    for (r, v) in out.iter_mut().enumerate() {
        *v = value(p, a, b, weights, o * cells + r as u32);
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, a: &[u32], b: &[u32], weights: &[u32], out: &mut [u32]) {
    let cells = (p.out_width * p.out_height) as usize;
    for (o, chunk) in out[..p.n as usize].chunks_mut(cells).enumerate() {
        channel(p, a, b, weights, o as u32, chunk);
    }
}
