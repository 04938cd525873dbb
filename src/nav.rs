//! Navigation from a floor mask, as the thesis does it (section II-iv,
//! appendix E-4-1): the largest region of floor pixels connected to the
//! bottom row is the free space; the image is split into columns (left,
//! ahead, right by default); the column holding most of that region is the
//! way to go, or `stop` when the region is too small. The same rule on a
//! label gives the way the drone should go, and the two are compared.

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
    let mut seen = vec![false; mask.len()];
    let mut best: Vec<usize> = Vec::new();
    let mut stack = Vec::new();
    for x in 0..width {
        let start = (height - 1) * width + x;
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

/// Applies a floor-region rule to a mask.
pub fn floor_region(mask: Vec<u8>, width: usize, height: usize, rule: FloorRegion) -> Vec<u8> {
    match rule {
        FloorRegion::All => mask,
        FloorRegion::BottomConnected => bottom_region(&mask, width, height, |v| v == 255),
        FloorRegion::BottomColumns => {
            let columns = column_free_space(&mask, width, height, (height / 40).max(2));
            bottom_region(&columns, width, height, |v| v == 255)
        }
    }
}

/// The way to go from a mask (255 floor; a label's ignored values count as not floor).
pub fn navigate(mask: &[u8], width: u32, height: u32, params: &NavParams) -> Navigation {
    let (w, h) = (width as usize, height as usize);
    let region_mask = bottom_region(mask, w, h, |v| v == 255);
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
}
