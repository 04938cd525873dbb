//! Floor plans of the version 2 layouts: the free spaces (rooms and
//! corridor legs) and doorways inside the room's box, and the solid rest
//! cut into the fewest axis-aligned blocks a grid merge gives, which
//! become `partition` obstacles.

use super::super::room::Rng;

/// An axis-aligned rectangle on the floor, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// West edge.
    pub x0: f64,
    /// South edge.
    pub y0: f64,
    /// East edge.
    pub x1: f64,
    /// North edge.
    pub y1: f64,
}

impl Rect {
    /// The rectangle between two corners.
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Rect {
        Rect { x0, y0, x1, y1 }
    }
    /// Width (x).
    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    /// Depth (y).
    pub fn d(&self) -> f64 {
        self.y1 - self.y0
    }
    /// Centre.
    pub fn centre(&self) -> [f64; 2] {
        [(self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0]
    }
    /// Whether the point lies strictly inside.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] > self.x0 && p[0] < self.x1 && p[1] > self.y0 && p[1] < self.y1
    }
    /// Whether the interiors overlap.
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    /// Grown by `m` on every side.
    pub fn grow(&self, m: f64) -> Rect {
        Rect::new(self.x0 - m, self.y0 - m, self.x1 + m, self.y1 + m)
    }
}

/// What a free space is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpaceKind {
    /// A room: furnished.
    Room,
    /// A corridor leg: a few things along its sides.
    Corridor,
}

/// A free space of the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space {
    /// Its rectangle.
    pub rect: Rect,
    /// Room or corridor.
    pub kind: SpaceKind,
}

/// A doorway: the opening through a partition and its height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Opening {
    /// The opening's footprint (the wall's thickness one way, the width the other).
    pub rect: Rect,
    /// Height, metres.
    pub height: f64,
}

/// A floor plan: the box, its free spaces and doorways.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Width, depth and height of the box, metres.
    pub size: [f64; 3],
    /// Rooms and corridor legs (the first touches the south wall: the start).
    pub spaces: Vec<Space>,
    /// Doorways between spaces.
    pub doorways: Vec<Opening>,
}

fn door(rng: &mut Rng, h: f64) -> (f64, f64) {
    (rng.range(0.9, 1.3), rng.range(2.0, 2.15).min(h - 0.3))
}

/// A suite: two or three rooms joined by doorways (stacked south to
/// north, or the north part split in two side by side).
pub fn suite(rng: &mut Rng) -> Plan {
    let three = rng.range(0.0, 1.0) < 0.5;
    let side = three && rng.range(0.0, 1.0) < 0.5;
    // Side by side, each north room keeps at least 2.6 m of width.
    let w = rng.range(if side { 6.5 } else { 5.0 }, 10.0);
    let d = if three {
        rng.range(12.0, 17.0)
    } else {
        rng.range(9.0, 15.0)
    };
    let h = rng.range(2.5, 3.2);
    let t = rng.range(0.1, 0.2);
    let room = |r: Rect| Space {
        rect: r,
        kind: SpaceKind::Room,
    };
    let mut spaces = Vec::new();
    let mut doorways = Vec::new();
    // A doorway through a horizontal partition y0..y0 + t, somewhere in x0..x1.
    let across = |rng: &mut Rng, x0: f64, x1: f64, y0: f64| {
        let (dw, dh) = door(rng, h);
        let c = rng.range(x0 + 0.5 + dw / 2.0, x1 - 0.5 - dw / 2.0);
        Opening {
            rect: Rect::new(c - dw / 2.0, y0, c + dw / 2.0, y0 + t),
            height: dh,
        }
    };
    if three && !side {
        let y1 = rng.range(4.5, d / 3.0 + 0.5);
        let y2 = rng.range(y1 + t + 3.5, d - t - 3.5);
        spaces.push(room(Rect::new(0.0, 0.0, w, y1)));
        spaces.push(room(Rect::new(0.0, y1 + t, w, y2)));
        spaces.push(room(Rect::new(0.0, y2 + t, w, d)));
        doorways.push(across(rng, 0.0, w, y1));
        doorways.push(across(rng, 0.0, w, y2));
    } else {
        let y1 = rng.range(4.5, d - t - 3.5);
        spaces.push(room(Rect::new(0.0, 0.0, w, y1)));
        if side {
            let xs = rng.range(0.4 * w, 0.6 * w);
            spaces.push(room(Rect::new(0.0, y1 + t, xs, d)));
            spaces.push(room(Rect::new(xs + t, y1 + t, w, d)));
            doorways.push(across(rng, 0.0, xs, y1));
            // Between the two north rooms, through the wall xs..xs + t.
            let (dw, dh) = door(rng, h);
            let c = rng.range(y1 + t + 0.5 + dw / 2.0, d - 0.5 - dw / 2.0);
            doorways.push(Opening {
                rect: Rect::new(xs, c - dw / 2.0, xs + t, c + dw / 2.0),
                height: dh,
            });
        } else {
            spaces.push(room(Rect::new(0.0, y1 + t, w, d)));
            doorways.push(across(rng, 0.0, w, y1));
        }
    }
    Plan {
        size: [w, d, h],
        spaces,
        doorways,
    }
}

/// The shapes of corridor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CorridorShape {
    /// South to north, perhaps with a side branch.
    Straight,
    /// South, then a turn east or west.
    L,
    /// South to a crossing corridor that runs east to west.
    T,
    /// South to north across an east-west corridor.
    Cross,
}

/// The shortest leg a turn or branch adds, metres (longer than a corridor is wide).
const MIN_LEG: f64 = 3.0;

/// Corridors 1.5 to 3 m wide: the south leg (where the flight starts, at
/// least 1.6 m wide and centred on a twentieth of the box's width) and
/// the legs the shape adds, with up to two side rooms off the south leg
/// through doorways.
pub fn corridor(rng: &mut Rng, shape: CorridorShape) -> Plan {
    let w = rng.range(6.0, 14.0);
    let d = rng.range(10.0, 18.0);
    let h = rng.range(2.5, 3.0);
    let t = rng.range(0.12, 0.2);
    let w1 = rng.range(1.6, 3.0);
    // The south leg's centre: a twentieth of the width (where the start is sought).
    let lo = (20.0 * (w1 / 2.0) / w).ceil() as u64;
    let hi = (20.0 * (1.0 - w1 / 2.0 / w)).floor() as u64;
    let i = lo + rng.next_u64() % (hi - lo + 1);
    let xc = w * i as f64 / 20.0;
    let (mx0, mx1) = ((xc - w1 / 2.0).max(0.0), (xc + w1 / 2.0).min(w));
    let w2 = rng.range(1.5, 3.0);
    let yt = rng.range(0.5 * d, d - w2 / 2.0 - 0.5);
    let (cy0, cy1) = (yt - w2 / 2.0, yt + w2 / 2.0);
    let leg = |r: Rect| Space {
        rect: r,
        kind: SpaceKind::Corridor,
    };
    let mut spaces = Vec::new();
    let east = rng.range(0.0, 1.0) < 0.5;
    match shape {
        CorridorShape::Straight => {
            spaces.push(leg(Rect::new(mx0, 0.0, mx1, d)));
            let branch = if east {
                Rect::new(mx1, cy0, w, cy1)
            } else {
                Rect::new(0.0, cy0, mx0, cy1)
            };
            if rng.range(0.0, 1.0) < 0.6 && branch.w() >= MIN_LEG {
                spaces.push(leg(branch));
            }
        }
        CorridorShape::L => {
            // Turn towards the side with more room; too little: on to the north wall.
            let turn = if w - mx1 > mx0 {
                Rect::new(mx1, cy0, w, cy1)
            } else {
                Rect::new(0.0, cy0, mx0, cy1)
            };
            if turn.w() >= MIN_LEG {
                spaces.push(leg(Rect::new(mx0, 0.0, mx1, cy1)));
                spaces.push(leg(turn));
            } else {
                spaces.push(leg(Rect::new(mx0, 0.0, mx1, d)));
            }
        }
        CorridorShape::T => {
            spaces.push(leg(Rect::new(mx0, 0.0, mx1, cy0)));
            spaces.push(leg(Rect::new(0.0, cy0, w, cy1)));
        }
        CorridorShape::Cross => {
            spaces.push(leg(Rect::new(mx0, 0.0, mx1, d)));
            spaces.push(leg(Rect::new(0.0, cy0, w, cy1)));
        }
    }
    let mut doorways = Vec::new();
    // Side rooms off the south leg, between y = 3 and the crossing's wall.
    for _ in 0..(rng.next_u64() % 3) {
        let west = rng.range(0.0, 1.0) < 0.5;
        let depth = rng.range(2.0, 4.0);
        let len = rng.range(2.5, 4.5);
        let y0 = rng.range(3.0, (cy0 - t - len).max(3.0));
        let y1 = y0 + len;
        let (rx0, rx1, wx0, wx1) = if west {
            (mx0 - t - depth, mx0 - t, mx0 - t, mx0)
        } else {
            (mx1 + t, mx1 + t + depth, mx1, mx1 + t)
        };
        let r = Rect::new(rx0.max(0.0), y0, rx1.min(w), y1);
        let fits = r.w() >= 2.0
            && y1 <= d - t
            && spaces.iter().all(|s| !s.rect.grow(t - 1e-6).overlaps(&r));
        if !fits {
            continue;
        }
        let (dw, dh) = door(rng, h);
        let c = rng.range(y0 + 0.3 + dw / 2.0, y1 - 0.3 - dw / 2.0);
        doorways.push(Opening {
            rect: Rect::new(wx0, c - dw / 2.0, wx1, c + dw / 2.0),
            height: dh,
        });
        spaces.push(Space {
            rect: r,
            kind: SpaceKind::Room,
        });
    }
    Plan {
        size: [w, d, h],
        spaces,
        doorways,
    }
}

/// The solid part of a `w` x `d` box outside the free rectangles, as
/// blocks: the grid of every rectangle's edges, solid cells merged into
/// runs along x, runs of the same extent merged along y.
pub fn solids(w: f64, d: f64, free: &[Rect]) -> Vec<Rect> {
    let grid = |mut v: Vec<f64>, max: f64| {
        v.retain(|c| *c > 1e-9 && *c < max - 1e-9);
        v.push(0.0);
        v.push(max);
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        v
    };
    let xs = grid(free.iter().flat_map(|r| [r.x0, r.x1]).collect(), w);
    let ys = grid(free.iter().flat_map(|r| [r.y0, r.y1]).collect(), d);
    let mut blocks: Vec<(usize, usize, usize, usize)> = Vec::new(); // i0, i1, j0, j1 (exclusive ends)
    for j in 0..ys.len() - 1 {
        let cy = (ys[j] + ys[j + 1]) / 2.0;
        let solid: Vec<bool> = (0..xs.len() - 1)
            .map(|i| {
                let p = [(xs[i] + xs[i + 1]) / 2.0, cy];
                !free.iter().any(|r| r.contains(p))
            })
            .collect();
        let mut i = 0;
        while i < solid.len() {
            if !solid[i] {
                i += 1;
                continue;
            }
            let i0 = i;
            while i < solid.len() && solid[i] {
                i += 1;
            }
            match blocks
                .iter_mut()
                .find(|b| b.0 == i0 && b.1 == i && b.3 == j)
            {
                Some(b) => b.3 = j + 1,
                None => blocks.push((i0, i, j, j + 1)),
            }
        }
    }
    blocks
        .into_iter()
        .map(|(i0, i1, j0, j1)| Rect::new(xs[i0], ys[j0], xs[i1], ys[j1]))
        .collect()
}
