//! The floor's reach in each bearing bin of a mask: how far up the image
//! the bottom-connected floor goes before an obstacle starts
//! (docs/SPEC.md, "The free-space scan"). Computed where the mask is made
//! (the engine's side), so only these few numbers travel to the pilot.

/// Bearing bins of a profile (the image's columns, left to right).
pub const BINS: usize = 48;

/// A mask's floor reach per bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorProfile {
    /// The mask's width and height, pixels.
    pub size: (u32, u32),
    /// Per bin, the image row (y from the top edge, 0..=height) where the
    /// floor ends: the top edge of the highest floor pixel of the run
    /// from the bottom. `height` means no floor at the bottom.
    pub foot: [f32; BINS],
    /// Per bin, the share of its columns whose bottom rows are floor
    /// (0..1): the confidence of the bin's reach.
    pub floor: [f32; BINS],
}

impl Default for FloorProfile {
    /// An empty mask's profile.
    fn default() -> Self {
        FloorProfile {
            size: (0, 0),
            foot: [0.0; BINS],
            floor: [0.0; BINS],
        }
    }
}

/// The columns of bin `i` of `width`: `[start, end)`, never empty.
pub fn bin_columns(i: usize, width: u32) -> (usize, usize) {
    let w = width as usize;
    let start = (i * w / BINS).min(w.saturating_sub(1));
    let end = ((i + 1) * w / BINS).max(start + 1).min(w.max(1));
    (start, end)
}

/// The image column at the centre of bin `i`.
pub fn bin_centre(i: usize, width: u32) -> f64 {
    let (s, e) = bin_columns(i, width);
    (s + e) as f64 / 2.0
}

impl FloorProfile {
    /// The profile of `region` (255 floor; the bottom-connected region of
    /// a mask, as `nav::navigate` gives it), `width` x `height`. In each
    /// column the floor runs up from the bottom row over gaps of fewer
    /// than `gap` rows (height / 40, at least 2); the bin's foot is its
    /// nearest column's (the lowest in the image), so a table leg or a
    /// lamp's pole a few columns wide is not averaged away.
    pub fn of_region(region: &[u8], width: u32, height: u32) -> FloorProfile {
        let (w, h) = (width as usize, height as usize);
        let gap = (h / 40).max(2);
        let column_foot = |x: usize| -> (f32, bool) {
            let floor = |y: usize| region.get(y * w + x) == Some(&255);
            let bottom = (0..gap.min(h)).any(|k| floor(h - 1 - k));
            if !bottom {
                return (h as f32, false);
            }
            let (mut top, mut misses) = (h, 0);
            for y in (0..h).rev() {
                if floor(y) {
                    top = y;
                    misses = 0;
                } else {
                    misses += 1;
                    if misses >= gap {
                        break;
                    }
                }
            }
            (top as f32, true)
        };
        let mut foot = [h as f32; BINS];
        let mut share = [0f32; BINS];
        for i in 0..BINS {
            let (s, e) = bin_columns(i, width);
            if w == 0 || h == 0 {
                break;
            }
            let (mut nearest, mut bottoms) = (0f32, 0u32);
            for x in s..e {
                let (f, b) = column_foot(x);
                nearest = nearest.max(f);
                bottoms += b as u32;
            }
            foot[i] = nearest;
            share[i] = bottoms as f32 / (e - s) as f32;
        }
        FloorProfile {
            size: (width, height),
            foot,
            floor: share,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(w: u32, h: u32, floor: impl Fn(u32, u32) -> bool) -> Vec<u8> {
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| if floor(x, y) { 255 } else { 0 })
            .collect()
    }

    #[test]
    fn the_foot_is_where_the_floor_run_from_the_bottom_ends() {
        // Floor below row 120 on the left half, below row 60 on the right;
        // a one-row speck of obstacle at row 150 is bridged.
        let m = mask(96, 180, |x, y| {
            y != 150 && y >= if x < 48 { 120 } else { 60 }
        });
        let p = FloorProfile::of_region(&m, 96, 180);
        assert_eq!(p.foot[0], 120.0);
        assert_eq!(p.foot[BINS - 1], 60.0);
        assert!(p.floor.iter().all(|&s| s == 1.0));
    }

    #[test]
    fn no_floor_at_the_bottom_puts_the_foot_at_the_bottom_edge() {
        let m = mask(64, 90, |x, _| x >= 32);
        let p = FloorProfile::of_region(&m, 64, 90);
        assert_eq!((p.foot[0], p.floor[0]), (90.0, 0.0));
        assert_eq!((p.foot[BINS - 1], p.floor[BINS - 1]), (0.0, 1.0));
    }

    #[test]
    fn a_bin_reports_its_nearest_column() {
        // In bins of 4 columns, three reach row 10, one (a leg) only row 100.
        let m = mask(192, 200, |x, y| y >= if x % 4 == 0 { 100 } else { 10 });
        let p = FloorProfile::of_region(&m, 192, 200);
        assert!(p.foot.iter().all(|&f| f == 100.0), "{:?}", p.foot);
    }

    #[test]
    fn narrow_and_empty_masks_give_every_bin_a_column() {
        let p = FloorProfile::of_region(&mask(5, 4, |_, _| true), 5, 4);
        assert!(p.foot.iter().all(|&f| f == 0.0));
        let e = FloorProfile::of_region(&[], 0, 0);
        assert!(e.foot.iter().all(|&f| f == 0.0));
    }
}
