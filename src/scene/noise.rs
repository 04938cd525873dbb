//! Deterministic hash noise for textures and sensor noise.

/// SplitMix64 hash of three lattice coordinates.
pub fn hash3(seed: u64, x: i64, y: i64, z: i64) -> u64 {
    let mut h = seed
        ^ (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^ (h >> 31)
}

/// Uniform in [-1, 1) from a lattice point.
pub fn signed(seed: u64, x: i64, y: i64, z: i64) -> f64 {
    (hash3(seed, x, y, z) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// floor(x) as an integer, without a libm call (x well inside i64).
pub fn floor_i(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i - 1
    } else {
        i
    }
}

/// Smooth value noise in [-1, 1] at (u, v), cells of `cell` units.
pub fn value(seed: u64, u: f64, v: f64, cell: f64) -> f64 {
    let (fu, fv) = (u / cell, v / cell);
    let (iu, iv) = (floor_i(fu), floor_i(fv));
    let (tu, tv) = (fu - iu as f64, fv - iv as f64);
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let n = |a: i64, b: i64| signed(seed, a, b, 0);
    let a = n(iu, iv) + (n(iu + 1, iv) - n(iu, iv)) * s(tu);
    let b = n(iu, iv + 1) + (n(iu + 1, iv + 1) - n(iu, iv + 1)) * s(tu);
    a + (b - a) * s(tv)
}
