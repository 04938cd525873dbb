//! Twin of `shaders/laws_combine.wgsl`: the 9 rotation-invariant energy maps.

/// Energies (4v + h) summed into each map, in the thesis's order.
pub const PAIRS: [[u32; 2]; 9] = [
    [1, 4],
    [3, 12],
    [6, 9],
    [10, 10],
    [15, 15],
    [2, 8],
    [5, 5],
    [7, 13],
    [11, 14],
];

/// Names of the 9 maps, in order.
pub const MAP_NAMES: [&str; 9] = [
    "L5E5+E5L5",
    "L5R5+R5L5",
    "E5S5+S5E5",
    "S5S5x2",
    "R5R5x2",
    "L5S5+S5L5",
    "E5E5x2",
    "E5R5+R5E5",
    "S5R5+R5S5",
];

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        normalise,
        _p2,
        _p3,
    }
}

/// Energy e as a ratio to the L5L5 energy in 1/256, saturating at u32::MAX.
/// Both are halved (floored) until the divisor is below 2^24, so that the
/// remainder times 256 fits in u32.
pub fn ratio256(e0: u32, l5l5: u32) -> u32 {
    let mut e = e0;
    let mut l = l5l5.max(1);
    while l >= (1 << 24) {
        e >>= 1;
        l >>= 1;
    }
    let q = e / l;
    let rem = e % l;
    if q < (1 << 24) {
        (q << 8) + (rem << 8) / l
    } else {
        u32::MAX
    }
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, energy: &[u32], maps: &mut [u32]) {
    let n = p.n as usize;
    for q in 0..n {
        for (k, pair) in PAIRS.iter().enumerate() {
            let e = energy[pair[0] as usize * n + q] + energy[pair[1] as usize * n + q];
            maps[k * n + q] = if p.normalise == 1 {
                ratio256(e, energy[q])
            } else {
                e
            };
        }
    }
}
