//! Twin of `shaders/cnn_input.wgsl`: the convolutional classifier's input
//! grid, one thread a cell of `cell` x `cell` pixels: the floored means of R, G, B over the
//! cell's pixels inside the frame, then each relative to the bottom
//! frames' value of its channel, clamp(128 + mean − bottom, 0, 255).
//! Planes of the grid, channel-major.

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        grid_width,
        ref_base,
        cell,
        _p6,
        _p7,
    }
}

/// The six values of cell (cx, cy): the means of R, G, B, then each relative.
pub fn cell(p: &Params, rgb: &[u32], refdata: &[u32], cx: u32, cy: u32) -> [u32; 6] {
    let (x0, y0) = (p.cell * cx, p.cell * cy);
    let (x1, y1) = ((x0 + p.cell).min(p.width), (y0 + p.cell).min(p.height));
    let mut sums = [0u32; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let px = rgb[(y * p.width + x) as usize];
            for (c, s) in sums.iter_mut().enumerate() {
                *s += (px >> (8 * c)) & 255;
            }
        }
    }
    let count = (x1 - x0) * (y1 - y0);
    let mut out = [0u32; 6];
    for (c, s) in sums.iter().enumerate() {
        let mean = s / count;
        let bottom = refdata[p.ref_base as usize + c] as i32;
        out[c] = mean;
        out[3 + c] = (128 + mean as i32 - bottom).clamp(0, 255) as u32;
    }
    out
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, rgb: &[u32], refdata: &[u32], grid: &mut [u32]) {
    for t in 0..p.n {
        let v = cell(p, rgb, refdata, t % p.grid_width, t / p.grid_width);
        for (c, &v) in v.iter().enumerate() {
            grid[c * p.n as usize + t as usize] = v;
        }
    }
}
