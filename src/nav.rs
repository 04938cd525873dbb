//! Navigation from a floor mask, as the thesis does it (section II-iv,
//! appendix E-4-1): the largest region of floor pixels connected to the
//! bottom row is the free space; the image is split into columns (left,
//! ahead, right by default); the column holding most of that region is the
//! way to go, or `stop` when the region is too small. The same rule on a
//! label gives the way the drone should go, and the two are compared.

use crate::camera::{Attitude, FRONT};
use crate::params::{FloorRegion, NavParams};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A way to go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Decision {
    /// Column k of the image (0 leftmost).
    Column(u32),
    /// No way is free.
    Stop,
}

impl Decision {
    /// A name: left / ahead / right for 3 columns, `column k` otherwise, or stop.
    pub fn name(self, columns: u32) -> String {
        match self {
            Decision::Stop => "stop".into(),
            Decision::Column(k) if columns == 3 => ["left", "ahead", "right"][k as usize].into(),
            Decision::Column(k) if columns == 1 => {
                let _ = k;
                "ahead".into()
            }
            Decision::Column(k) => format!("column {k}"),
        }
    }
}

/// How a decision compares with the label's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    /// The same decision as the label's.
    Ideal,
    /// Another decision into a column the label does not show blocked, or a stop when a way was free.
    Neutral,
    /// Into a column the label shows blocked.
    Wrong,
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Outcome::Ideal => "ideal",
            Outcome::Neutral => "neutral",
            Outcome::Wrong => "wrong",
        })
    }
}

/// The free region and the decision taken from it.
#[derive(Clone, Debug, PartialEq)]
pub struct Navigation {
    /// Pixels of the largest floor region touching the bottom row.
    pub region: u64,
    /// Its pixels in each column.
    pub per_column: Vec<u64>,
    /// The decision.
    pub decision: Decision,
    /// The region, one byte a pixel (255 in it), for drawing.
    pub region_mask: Vec<u8>,
}

/// Labels 4-connected components of `floor` pixels and returns the largest
/// one that touches the bottom row (ties: the leftmost seed wins).
pub fn bottom_region(
    mask: &[u8],
    width: usize,
    height: usize,
    is_floor: impl Fn(u8) -> bool,
) -> Vec<u8> {
    bottom_band_region(mask, width, height, 1, is_floor)
}

/// The gap of an image `height` rows high, max(2, ⌊height/40⌋) (the
/// free-space profile's too): `bottom-columns` ends a column's floor at a
/// run of that many obstacle rows, and a hand-drawn label's floor may stop
/// that many rows short of the bottom edge and still reach it (its region
/// is seeded from the bottom that many rows plus one).
pub fn gap_rows(height: usize) -> usize {
    (height / 40).max(2)
}

/// `bottom_region` seeded from the bottom `rows` rows instead of the
/// bottom row alone (seeds bottom row first, left to right, then upwards;
/// ties: the first seed wins).
pub fn bottom_band_region(
    mask: &[u8],
    width: usize,
    height: usize,
    rows: usize,
    is_floor: impl Fn(u8) -> bool,
) -> Vec<u8> {
    let mut seen = vec![false; mask.len()];
    let mut best: Vec<usize> = Vec::new();
    let mut stack = Vec::new();
    let seeds = (0..rows.clamp(1, height.max(1)))
        .flat_map(|k| (0..width).map(move |x| (height - 1 - k) * width + x));
    for start in seeds {
        if seen[start] || !is_floor(mask[start]) {
            continue;
        }
        let mut comp = Vec::new();
        seen[start] = true;
        stack.push(start);
        while let Some(p) = stack.pop() {
            comp.push(p);
            let (px, py) = (p % width, p / width);
            let mut visit = |q: usize| {
                if !seen[q] && is_floor(mask[q]) {
                    seen[q] = true;
                    stack.push(q);
                }
            };
            if px > 0 {
                visit(p - 1);
            }
            if px + 1 < width {
                visit(p + 1);
            }
            if py > 0 {
                visit(p - width);
            }
            if py + 1 < height {
                visit(p + width);
            }
        }
        if comp.len() > best.len() {
            best = comp;
        }
    }
    let mut region = vec![0u8; mask.len()];
    for p in best {
        region[p] = 255;
    }
    region
}

/// Column free space: in each column, from the bottom row up, the mask is
/// kept until the first run of at least `run` obstacle pixels; every pixel
/// above it becomes obstacle.
pub fn column_free_space(mask: &[u8], width: usize, height: usize, run: usize) -> Vec<u8> {
    let mut out = vec![0u8; mask.len()];
    for x in 0..width {
        let mut obstacles = 0;
        for y in (0..height).rev() {
            let v = mask[y * width + x];
            if v == 255 {
                obstacles = 0;
            } else {
                obstacles += 1;
                if obstacles >= run {
                    break;
                }
            }
            out[y * width + x] = v;
        }
    }
    out
}

/// Clears every pixel of `mask` whose centre lies above the horizon of
/// the front camera at `attitude`: in column x, the pixels of rows y with
/// y + 0.5 < the horizon's row at x + 0.5 (`Intrinsics::horizon_row`).
/// Nothing that high can be floor.
pub fn cut_above_horizon(mask: &mut [u8], width: usize, height: usize, attitude: Attitude) {
    let size = (width as u32, height as u32);
    for x in 0..width {
        // With |pitch| and |roll| under 90 degrees (as frames.csv and
        // navdata are checked) the horizon crosses every column; were it
        // not to, the column would look only up or only down.
        let rows = match FRONT.horizon_row(size, attitude, x as f64 + 0.5) {
            Some(r) => (r - 0.5).ceil().clamp(0.0, height as f64) as usize,
            None => 0,
        };
        for y in 0..rows {
            mask[y * width + x] = 0;
        }
    }
}

/// Applies a floor-region rule to a mask of a frame taken at `attitude`
/// (only `below-horizon` reads it).
pub fn floor_region(
    mask: Vec<u8>,
    width: usize,
    height: usize,
    rule: FloorRegion,
    attitude: Option<Attitude>,
) -> Vec<u8> {
    match rule {
        FloorRegion::All => mask,
        FloorRegion::BottomConnected => bottom_region(&mask, width, height, |v| v == 255),
        FloorRegion::BottomColumns => {
            let columns = column_free_space(&mask, width, height, gap_rows(height));
            bottom_region(&columns, width, height, |v| v == 255)
        }
        FloorRegion::BelowHorizon => {
            let mut mask = mask;
            if let Some(a) = attitude {
                cut_above_horizon(&mut mask, width, height, a);
            }
            bottom_region(&mask, width, height, |v| v == 255)
        }
    }
}

/// The way to go from a mask (255 floor; a label's ignored values count as not floor).
pub fn navigate(mask: &[u8], width: u32, height: u32, params: &NavParams) -> Navigation {
    let (w, h) = (width as usize, height as usize);
    navigate_region(bottom_region(mask, w, h, |v| v == 255), width, params)
}

/// The way a label says: as `navigate`, but its floor may stop up to
/// `gap_rows` short of the bottom edge and still count as the
/// drone's (hand-drawn polygons seldom reach the last row exactly).
pub fn navigate_label(label: &[u8], width: u32, height: u32, params: &NavParams) -> Navigation {
    let (w, h) = (width as usize, height as usize);
    let rows = gap_rows(h) + 1;
    let region = bottom_band_region(label, w, h, rows, |v| v == 255);
    navigate_region(region, width, params)
}

/// The decision from a free region (255 in it) `width` pixels wide.
fn navigate_region(region_mask: Vec<u8>, width: u32, params: &NavParams) -> Navigation {
    let w = width as usize;
    let h = region_mask.len() / w.max(1);
    let columns = params.columns.max(1) as usize;
    let mut per_column = vec![0u64; columns];
    for (p, &v) in region_mask.iter().enumerate() {
        if v == 255 {
            per_column[(p % w) * columns / w] += 1;
        }
    }
    let region: u64 = per_column.iter().sum();
    let decision = if (region as f64) < params.min_region * (w * h) as f64 || region == 0 {
        Decision::Stop
    } else {
        // Most region pixels; ties go to the middle, then to the left.
        let mid = (columns - 1) as f64 / 2.0;
        let best = (0..columns)
            .max_by(|&a, &b| {
                per_column[a]
                    .cmp(&per_column[b])
                    .then(((b as f64 - mid).abs()).total_cmp(&(a as f64 - mid).abs()))
                    .then(b.cmp(&a))
            })
            .expect("at least one column");
        Decision::Column(best as u32)
    };
    Navigation {
        region,
        per_column,
        decision,
        region_mask,
    }
}

/// Compares a decision with the label's navigation.
pub fn outcome(decision: Decision, truth: &Navigation, params: &NavParams) -> Outcome {
    if decision == truth.decision {
        return Outcome::Ideal;
    }
    let best = truth.per_column.iter().copied().max().unwrap_or(0);
    match decision {
        Decision::Stop => Outcome::Neutral,
        Decision::Column(k) => {
            let share = truth.per_column.get(k as usize).copied().unwrap_or(0);
            if truth.decision == Decision::Stop
                || (share as f64) < params.blocked_fraction * best as f64
            {
                Outcome::Wrong
            } else {
                Outcome::Neutral
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> (Vec<u8>, u32, u32) {
        let w = rows[0].len() as u32;
        let m = rows
            .iter()
            .flat_map(|r| r.bytes().map(|c| if c == b'#' { 255 } else { 0 }))
            .collect();
        (m, w, rows.len() as u32)
    }

    #[test]
    fn region_and_decision_by_hand() {
        // The right blob is larger but not connected to the bottom row; the
        // bottom region is mostly in the left third.
        let (m, w, h) = grid(&["......###", "##....###", "###...###", "####....."]);
        let p = NavParams {
            columns: 3,
            min_region: 0.0,
            blocked_fraction: 0.25,
        };
        let n = navigate(&m, w, h, &p);
        assert_eq!(n.region, 2 + 3 + 4);
        assert_eq!(n.per_column, vec![8, 1, 0]);
        assert_eq!(n.decision, Decision::Column(0));
        assert_eq!(n.decision.name(3), "left");
    }

    #[test]
    fn stop_when_too_small_and_outcomes() {
        let (m, w, h) = grid(&["......", "......", "....#."]);
        let p = NavParams {
            columns: 3,
            min_region: 0.1,
            blocked_fraction: 0.25,
        };
        assert_eq!(navigate(&m, w, h, &p).decision, Decision::Stop);
        // Truth: per column 10, 4, 1 -> left. Ahead has 4 >= 2.5: neutral; right 1 < 2.5: wrong.
        let truth = Navigation {
            region: 15,
            per_column: vec![10, 4, 1],
            decision: Decision::Column(0),
            region_mask: vec![],
        };
        assert_eq!(outcome(Decision::Column(0), &truth, &p), Outcome::Ideal);
        assert_eq!(outcome(Decision::Column(1), &truth, &p), Outcome::Neutral);
        assert_eq!(outcome(Decision::Column(2), &truth, &p), Outcome::Wrong);
        assert_eq!(outcome(Decision::Stop, &truth, &p), Outcome::Neutral);
        let blocked = Navigation {
            region: 0,
            per_column: vec![0, 0, 0],
            decision: Decision::Stop,
            region_mask: vec![],
        };
        assert_eq!(outcome(Decision::Column(1), &blocked, &p), Outcome::Wrong);
        assert_eq!(outcome(Decision::Stop, &blocked, &p), Outcome::Ideal);
    }

    #[test]
    fn column_free_space_stops_at_the_first_obstacle_run() {
        // Column 0, bottom up: floor, one obstacle pixel (a run of 1 < 2 is
        // kept), floor, then two obstacles: the floor above them is cut.
        let (m, w, h) = grid(&["#.", "..", "..", "##", ".#", "##"]);
        let out = column_free_space(&m, w as usize, h as usize, 2);
        let col0: Vec<u8> = (0..h as usize).map(|y| out[y * 2]).collect();
        assert_eq!(col0, vec![0, 0, 0, 255, 0, 255]);
        let col1: Vec<u8> = (0..h as usize).map(|y| out[y * 2 + 1]).collect();
        assert_eq!(col1, vec![0, 0, 0, 255, 255, 255]);
    }

    #[test]
    fn ties_prefer_ahead() {
        let (m, w, h) = grid(&["######"]);
        let n = navigate(&m, w, h, &NavParams::default());
        assert_eq!(n.decision, Decision::Column(1));
    }

    #[test]
    fn below_horizon_clears_what_a_level_camera_sees_above_the_middle_row() {
        let (w, h) = (64usize, 36usize);
        let all = vec![255u8; w * h];
        let level = Attitude::default();
        let cut = floor_region(all.clone(), w, h, FloorRegion::BelowHorizon, Some(level));
        // The level horizon is row 18.0: rows 0..=17 have centres above it.
        for y in 0..h {
            let row = &cut[y * w..(y + 1) * w];
            let want = if y < 18 { 0 } else { 255 };
            assert!(row.iter().all(|&v| v == want), "row {y}");
        }
        // Without an attitude the rule is the bottom-connected one.
        let none = floor_region(all.clone(), w, h, FloorRegion::BelowHorizon, None);
        assert_eq!(
            none,
            floor_region(all.clone(), w, h, FloorRegion::BottomConnected, None)
        );
        assert!(none.iter().all(|&v| v == 255));
        // Nose down lifts the horizon: fewer rows are cleared; nose up, more.
        let cleared = |pitch_deg: f64| {
            let a = Attitude {
                pitch: pitch_deg.to_radians(),
                roll: 0.0,
            };
            let m = floor_region(all.clone(), w, h, FloorRegion::BelowHorizon, Some(a));
            m.iter().filter(|&&v| v == 0).count() / w
        };
        assert!(cleared(-10.0) < 18 && cleared(10.0) > 18);
        assert_eq!(
            cleared(-60.0),
            0,
            "the horizon above the image clears nothing"
        );
        assert_eq!(
            cleared(60.0),
            h,
            "the horizon below the image clears everything"
        );
    }

    #[test]
    fn below_horizon_follows_a_rolled_horizon_and_keeps_only_the_bottom_region() {
        let (w, h) = (64usize, 36usize);
        // Right side down: the horizon is lower on the left than on the right.
        let roll = Attitude {
            pitch: 0.0,
            roll: 15f64.to_radians(),
        };
        let m = floor_region(
            vec![255; w * h],
            w,
            h,
            FloorRegion::BelowHorizon,
            Some(roll),
        );
        let top = |x: usize| (0..h).find(|&y| m[y * w + x] == 255).unwrap();
        assert!(top(0) > top(w - 1), "left {} right {}", top(0), top(w - 1));
        // A floor patch joined to the bottom only through rows above the
        // horizon (row 2 of 6; a level horizon is row 3.0) is dropped.
        let (blob, bw, bh) = grid(&["......", "......", "####..", "#..#..", "#..#..", "#....."]);
        let (bw, bh) = (bw as usize, bh as usize);
        let joined = floor_region(blob.clone(), bw, bh, FloorRegion::BottomConnected, None);
        assert_eq!(joined.iter().filter(|&&v| v == 255).count(), 4 + 3 + 2);
        let level = Some(Attitude::default());
        let out = floor_region(blob, bw, bh, FloorRegion::BelowHorizon, level);
        assert_eq!(
            out.iter().filter(|&&v| v == 255).count(),
            3,
            "column 0, rows 3..=5"
        );
    }

    #[test]
    fn a_label_that_stops_short_of_the_bottom_edge_still_reaches_it() {
        // Hand-drawn floor ending two rows above the bottom edge of 8 rows
        // (the band is max(2, 8/40) = 2 rows): the label's way is ahead,
        // while a mask so drawn has no region touching the bottom row.
        let rows = [
            "........", "........", "..####..", "..####..", ".######.", "########", "........",
            "........",
        ];
        let (m, w, h) = grid(&rows);
        let p = NavParams::default();
        assert_eq!(navigate_label(&m, w, h, &p).decision, Decision::Column(1));
        assert_eq!(navigate(&m, w, h, &p).decision, Decision::Stop);
        // Three rows short is beyond the band: stop.
        let short = [
            "........", "..####..", ".######.", "########", "........", "........", "........",
            "........",
        ];
        let (m3, _, _) = grid(&short[..7]);
        assert_eq!(gap_rows(7), 2);
        assert_eq!(navigate_label(&m3, w, 7, &p).decision, Decision::Stop);
        // A label reaching the edge decides as navigate does.
        let (full, _, _) = grid(&["....####", "....####", "########"]);
        assert_eq!(navigate_label(&full, w, 3, &p), navigate(&full, w, 3, &p));
    }
}
