//! The parts of the furniture and building kinds added with the room
//! generator's version 2 (shelves, sofas, desks with chairs, bins, lamps,
//! people, partitions and doorways) and of chairs that face another way
//! than south. Each builder lays its parts out with the front towards
//! local -v (south), then turns them to the obstacle's `facing`.

use super::geometry::{Shape, V3};
use super::room::{Facing, Obstacle, ObstacleKind};

/// Turns local coordinates (u across, v from front -b/2 to back +b/2) into the room's.
struct Frame {
    c: [f64; 2],
    facing: Facing,
    /// Across and depth extents in the obstacle's own frame.
    a: f64,
    b: f64,
}

impl Frame {
    fn new(o: &Obstacle) -> Frame {
        let (a, b) = match o.facing {
            Facing::East | Facing::West => (o.size[1], o.size[0]),
            _ => (o.size[0], o.size[1]),
        };
        Frame {
            c: o.at,
            facing: o.facing,
            a,
            b,
        }
    }

    fn point(&self, u: f64, v: f64) -> [f64; 2] {
        let [x, y] = self.c;
        match self.facing {
            Facing::South => [x + u, y + v],
            Facing::North => [x - u, y - v],
            Facing::East => [x - v, y + u],
            Facing::West => [x + v, y - u],
        }
    }

    /// A box from local (u0, v0, z0) to (u1, v1, z1).
    fn cuboid(&self, (u0, u1): (f64, f64), (v0, v1): (f64, f64), (z0, z1): (f64, f64)) -> Shape {
        let (p, q) = (self.point(u0, v0), self.point(u1, v1));
        Shape::Aabb {
            min: [p[0].min(q[0]), p[1].min(q[1]), z0],
            max: [p[0].max(q[0]), p[1].max(q[1]), z1],
        }
    }

    fn cylinder(&self, u: f64, v: f64, r: f64, (z0, z1): (f64, f64)) -> Shape {
        Shape::Cylinder {
            c: self.point(u, v),
            r,
            z0,
            z1,
        }
    }
}

/// The parts of an obstacle of a kind this file builds (`None` for the
/// kinds `World::new` builds itself); `ceiling` is the room's height.
pub(super) fn parts(o: &Obstacle, ceiling: f64) -> Option<Vec<Shape>> {
    let f = Frame::new(o);
    let (a, b, h) = (f.a, f.b, o.size[2]);
    let (ha, hb) = (a / 2.0, b / 2.0);
    Some(match o.kind {
        ObstacleKind::Chair => chair(&f, (-ha, ha), (-hb, hb), h, false),
        ObstacleKind::Shelf => {
            let t = 0.02_f64.min(a / 4.0);
            let mut p = vec![
                f.cuboid((-ha, -ha + t), (-hb, hb), (0.0, h)),
                f.cuboid((ha - t, ha), (-hb, hb), (0.0, h)),
                f.cuboid((-ha, ha), (hb - 0.015_f64.min(b / 4.0), hb), (0.0, h)),
                f.cuboid((-ha, ha), (-hb, hb), (h - t, h)),
                f.cuboid((-ha, ha), (-hb, hb), (0.0, 0.08_f64.min(h / 2.0))),
            ];
            let boards = ((h - 0.1) / 0.36).floor().max(0.0) as usize;
            for k in 1..=boards {
                let z = h * k as f64 / (boards + 1) as f64;
                p.push(f.cuboid((-ha, ha), (-hb, hb), (z - t / 2.0, z + t / 2.0)));
            }
            p
        }
        ObstacleKind::Sofa => {
            let seat = (0.45 * h).min(0.45);
            let arm = 0.18_f64.min(a / 4.0);
            let back = 0.2_f64.min(b / 3.0);
            vec![
                f.cuboid((-ha, ha), (-hb, hb), (0.0, seat)),
                f.cuboid((-ha, ha), (hb - back, hb), (seat, h)),
                f.cuboid((-ha, -ha + arm), (-hb, hb), (seat, seat + 0.2)),
                f.cuboid((ha - arm, ha), (-hb, hb), (seat, seat + 0.2)),
            ]
        }
        ObstacleKind::Desk => {
            // The chair sits in the front 0.45 m, 0.15 m of it under the top.
            let front = -hb + 0.3_f64.min(b / 3.0);
            let t = 0.03;
            let mut p = vec![
                f.cuboid((-ha, ha), (front, hb), (h - t, h)),
                f.cuboid((-ha, -ha + t), (front, hb), (0.0, h - t)),
                f.cuboid((ha - t, ha), (front, hb), (0.0, h - t)),
                f.cuboid((-ha, ha), (hb - 0.02, hb), ((0.45 * h).min(h - t), h - t)),
            ];
            let cw = 0.45_f64.min(a - 2.0 * t) / 2.0;
            // The chair's back is on the side away from the desk.
            let chair_v = (-hb, -hb + 0.45_f64.min(b));
            p.extend(chair(&f, (-cw, cw), chair_v, (h + 0.15).min(1.0), true));
            p
        }
        ObstacleKind::Bin => vec![f.cylinder(0.0, 0.0, o.size[0] / 2.0, (0.0, h))],
        ObstacleKind::Lamp => {
            let shade = (0.3 * h).min(0.35);
            vec![
                f.cylinder(0.0, 0.0, (a.min(b) / 2.0).min(0.15), (0.0, 0.03)),
                f.cylinder(0.0, 0.0, 0.015, (0.03, h - shade)),
                f.cylinder(0.0, 0.0, a.min(b) / 2.0, (h - shade, h)),
            ]
        }
        ObstacleKind::Person => {
            let (legs, shoulders) = (0.47 * h, 0.82 * h);
            let head = (0.065 * h).min(hb);
            let body = (ha - 0.07).max(0.05);
            vec![
                f.cylinder(
                    -0.1_f64.min(ha / 2.0),
                    0.0,
                    0.07_f64.min(ha / 2.0),
                    (0.0, legs),
                ),
                f.cylinder(
                    0.1_f64.min(ha / 2.0),
                    0.0,
                    0.07_f64.min(ha / 2.0),
                    (0.0, legs),
                ),
                f.cuboid((-body, body), (-hb * 0.7, hb * 0.7), (legs, shoulders)),
                f.cuboid((-ha, -body), (-hb * 0.4, hb * 0.4), (0.5 * h, shoulders)),
                f.cuboid((body, ha), (-hb * 0.4, hb * 0.4), (0.5 * h, shoulders)),
                f.cylinder(0.0, 0.0, 0.05_f64.min(head), (shoulders, h - 2.0 * head)),
                Shape::Sphere {
                    c: [o.at[0], o.at[1], h - head],
                    r: head,
                },
            ]
        }
        ObstacleKind::Partition => vec![f.cuboid((-ha, ha), (-hb, hb), (0.0, h))],
        ObstacleKind::Doorway if h < ceiling => vec![f.cuboid((-ha, ha), (-hb, hb), (h, ceiling))],
        ObstacleKind::Doorway => Vec::new(),
        ObstacleKind::Box | ObstacleKind::Cylinder | ObstacleKind::Table | ObstacleKind::Plant => {
            return None
        }
    })
}

/// Four legs, a seat at half the height and a back at local +v
/// (`back_front`: at local -v instead).
fn chair(
    f: &Frame,
    (u0, u1): (f64, f64),
    (v0, v1): (f64, f64),
    h: f64,
    back_front: bool,
) -> Vec<Shape> {
    let (seat, t) = (0.5 * h, 0.04);
    let mut p: Vec<Shape> = [(u0, v0), (u1 - t, v0), (u0, v1 - t), (u1 - t, v1 - t)]
        .iter()
        .map(|&(u, v)| f.cuboid((u, u + t), (v, v + t), (0.0, seat)))
        .collect();
    p.push(f.cuboid((u0, u1), (v0, v1), (seat, seat + 0.05)));
    let back = if back_front {
        (v0, v0 + 0.05)
    } else {
        (v1 - 0.05, v1)
    };
    p.push(f.cuboid((u0, u1), back, (seat + 0.05, h)));
    p
}

/// The smallest box holding the footprint box `min..max` and every part.
pub(super) fn bounds(parts: &[Shape], mut min: V3, mut max: V3) -> (V3, V3) {
    for s in parts {
        let (lo, hi) = match *s {
            Shape::Aabb { min, max } => (min, max),
            Shape::Cylinder { c, r, z0, z1 } => {
                ([c[0] - r, c[1] - r, z0], [c[0] + r, c[1] + r, z1])
            }
            Shape::Sphere { c, r } => (
                [c[0] - r, c[1] - r, c[2] - r],
                [c[0] + r, c[1] + r, c[2] + r],
            ),
        };
        for i in 0..3 {
            min[i] = min[i].min(lo[i]);
            max[i] = max[i].max(hi[i]);
        }
    }
    (min, max)
}
