//! Twin of `shaders/colour_outliers.wgsl`: per pixel, the bins and the
//! three statistics of one colour channel's window that fall outside their
//! fences (or, in distance mode, whether its L1 distance to the bottom
//! histogram is outside the channel's fence), from the channel plane alone
//! (each thread's column and run of rows slid as the shader slides them;
//! the shader first reads a tile of all its rows' samples into workgroup
//! memory, which changes where a thread reads a sample, not which samples
//! enter and leave its window: the tile's bound is tested below).

use super::common::{channel_value, clamp_coord};
use super::{hist_distance, window_stats};

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        height,
        radius,
        bins,
        seg_rows,
        segments,
        channel,
        area,
        fence_base,
        accumulate,
        bin_mul,
        tiles,
        distance,
        q_base,
        _p15,
    }
}

/// Rows each workgroup of the shader slides down (its first window costs
/// (2r+1)² samples of workgroup memory, each further row 2·(2r+1)).
pub const FUSED_ROWS: u32 = 32;

/// Words of the shader's workgroup tile for tiles of `columns` columns:
/// (FUSED_ROWS + 2r)·(columns + 2r) 16-bit entries at the largest
/// radius, 15, two a word.
pub const fn tile_words(columns: u32) -> u32 {
    ((FUSED_ROWS + 30) * (columns + 30)).div_ceil(2)
}

/// The multiplier of `bin_of`: ceil(2^21 / range).
pub fn bin_mul(range: u32) -> u32 {
    (1u32 << 21).div_ceil(range)
}

/// floor(v · bins / range) as the shader computes it, (v · bins · M) >> 21
/// with M = `bin_mul(range)`: with e = M·range − 2^21 < range, the product
/// is v·bins·2^21/range + v·bins·e/range, and v·bins·e < 8160·255 < 2^21,
/// so the floor does not move (the test below checks every case).
pub fn bin_of(v: u32, bins: u32, mul: u32) -> u32 {
    (v * bins * mul) >> 21
}

fn sample(p: &Params, channels: &[u32], x: i32, y: i32) -> u32 {
    let q = clamp_coord(y, p.height) * p.width + clamp_coord(x, p.width);
    channel_value(channels[(2 * q + p.channel / 4) as usize], p.channel)
}

fn outside(p: &Params, refdata: &[u32], v: u32, fence: u32) -> u32 {
    let f = (p.fence_base + 2 * fence) as usize;
    u32::from(v < refdata[f] || v > refdata[f + 1])
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, channels: &[u32], refdata: &[u32], nlogn: &[u32], count: &mut [u32]) {
    let r = p.radius as i32;
    // Thread lx of workgroup g owns column (g mod tiles)·tile + lx, where
    // n = tile · tiles · segments.
    let tile = p.n / (p.tiles * p.segments);
    for t in 0..p.n {
        let (g, lx) = (t / tile, t % tile);
        let x = ((g % p.tiles) * tile + lx) as i32;
        if x >= p.width as i32 {
            continue;
        }
        let y_start = (g / p.tiles) * p.seg_rows;
        let y_end = p.height.min(y_start + p.seg_rows);
        let mut hist = [0u32; 32];
        let (mut s1, mut s2) = (0u32, 0u32);
        for j in y_start as i32 - r..=y_start as i32 + r {
            for i in x - r..=x + r {
                let v = sample(p, channels, i, j);
                hist[bin_of(v, p.bins, p.bin_mul) as usize] += 1;
                s1 += v;
                s2 += v * v;
            }
        }
        for y in y_start..y_end {
            let q = (y * p.width) as usize + x as usize;
            let mut c = if p.accumulate == 1 { count[q] } else { 0 };
            let window = &hist[..p.bins as usize];
            if p.distance == 1 {
                let bottom = &refdata[p.q_base as usize..][..p.bins as usize];
                c += outside(p, refdata, hist_distance::l1(window, bottom, p.area), 0);
            } else {
                for b in 0..p.bins {
                    c += outside(p, refdata, hist[b as usize], b);
                }
                let counts = window.iter().copied();
                let [mean16, std16, entropy] = window_stats::stats(p.area, s1, s2, counts, nlogn);
                c += outside(p, refdata, mean16, p.bins)
                    + outside(p, refdata, std16, p.bins + 1)
                    + outside(p, refdata, entropy, p.bins + 2);
            }
            count[q] = c;
            if y + 1 < y_end {
                let (enter, leave) = (y as i32 + r + 1, y as i32 - r);
                for i in x - r..=x + r {
                    let ve = sample(p, channels, i, enter);
                    hist[bin_of(ve, p.bins, p.bin_mul) as usize] += 1;
                    s1 += ve;
                    s2 += ve * ve;
                }
                for i in x - r..=x + r {
                    let vl = sample(p, channels, i, leave);
                    hist[bin_of(vl, p.bins, p.bin_mul) as usize] -= 1;
                    s1 -= vl;
                    s2 -= vl * vl;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// The shader's tile holds what its largest case needs: rows up to
    /// FUSED_ROWS and radius up to 15 (windows 3..=31) in 64-column tiles.
    #[test]
    fn the_tile_holds_every_window_of_a_workgroup() {
        for r in 1..=15u32 {
            for rows in 1..=super::FUSED_ROWS {
                let entries = (rows + 2 * r) * (64 + 2 * r);
                assert!(
                    entries.div_ceil(2) <= super::tile_words(64),
                    "r {r}, rows {rows}"
                );
            }
        }
        assert!(
            4 * super::tile_words(64) <= 16384,
            "WebGPU's workgroup-memory floor"
        );
    }

    #[test]
    fn the_multiplied_bin_is_the_divided_one() {
        for range in [180, 256] {
            for bins in 2..=32 {
                for v in 0..range {
                    let want = crate::twin::hist_columns::bin_of(v, bins, range);
                    assert_eq!(
                        super::bin_of(v, bins, super::bin_mul(range)),
                        want,
                        "v {v}, bins {bins}, range {range}"
                    );
                }
            }
        }
    }
}
