//! Furniture for the version 2 layouts: what stands in each room and
//! along each corridor, placed against an edge (shelves, sofas, desks,
//! lamps, bins, plants) or standing free (tables at flight height, chairs,
//! people, boxes, columns), never in a doorway's approach, a junction or
//! the start strip by the south wall, and apart from each other.

use super::plan::{Rect, Space, SpaceKind};
use crate::scene::room::{Facing, Obstacle, ObstacleKind, Rgb, Rng};

/// Whether things of a kind stand against an edge.
fn against_wall(kind: ObstacleKind) -> bool {
    matches!(
        kind,
        ObstacleKind::Shelf
            | ObstacleKind::Sofa
            | ObstacleKind::Desk
            | ObstacleKind::Lamp
            | ObstacleKind::Bin
            | ObstacleKind::Plant
    )
}

/// Across, depth and height of a new thing of `kind` (across and depth in its own frame).
fn size(rng: &mut Rng, kind: ObstacleKind, ceiling: f64) -> [f64; 3] {
    match kind {
        ObstacleKind::Shelf => [
            rng.range(0.6, 1.6),
            rng.range(0.28, 0.4),
            rng.range(0.8, 2.0_f64.min(ceiling - 0.3)),
        ],
        ObstacleKind::Sofa => [
            rng.range(1.4, 2.2),
            rng.range(0.8, 0.95),
            rng.range(0.75, 0.9),
        ],
        ObstacleKind::Desk => [
            rng.range(1.0, 1.6),
            rng.range(0.95, 1.1),
            rng.range(0.72, 0.78),
        ],
        ObstacleKind::Bin => {
            let d = rng.range(0.25, 0.4);
            [d, d, rng.range(0.3, 0.6)]
        }
        ObstacleKind::Lamp => {
            let d = rng.range(0.3, 0.45);
            [d, d, rng.range(1.4, 1.8)]
        }
        ObstacleKind::Plant => [0.5, 0.5, rng.range(0.8, 1.6)],
        ObstacleKind::Person => [0.5, 0.3, rng.range(1.55, 1.9)],
        ObstacleKind::Table => [
            rng.range(0.8, 1.6),
            rng.range(0.6, 1.0),
            rng.range(0.72, 0.8),
        ],
        ObstacleKind::Chair => [0.45, 0.45, rng.range(0.85, 0.95)],
        ObstacleKind::Cylinder => {
            let d = rng.range(0.2, 0.6);
            [d, d, rng.range(0.5, (ceiling - 0.05).min(2.4))]
        }
        _ => [
            rng.range(0.3, 1.0),
            rng.range(0.3, 1.0),
            rng.range(0.3, 1.2),
        ],
    }
}

fn colour(rng: &mut Rng, kind: ObstacleKind) -> Rgb {
    match kind {
        // Wood.
        ObstacleKind::Shelf | ObstacleKind::Desk | ObstacleKind::Table => {
            let k = rng.range(0.5, 1.2);
            [0.42 * k, 0.28 * k, 0.16 * k].map(|c: f64| c.min(1.0))
        }
        // Metal and plastic greys.
        ObstacleKind::Bin | ObstacleKind::Lamp => {
            let k = rng.range(0.15, 0.8);
            [k, k, k * 1.03].map(|c: f64| c.min(1.0))
        }
        ObstacleKind::Plant => [
            rng.range(0.1, 0.25),
            rng.range(0.3, 0.5),
            rng.range(0.1, 0.2),
        ],
        _ => [
            rng.range(0.05, 0.9),
            rng.range(0.05, 0.9),
            rng.range(0.05, 0.9),
        ],
    }
}

/// The footprint of a thing of `across` x `depth` facing `facing` centred at `at`.
fn footprint(at: [f64; 2], across: f64, depth: f64, facing: Facing) -> Rect {
    let (w, d) = match facing {
        Facing::East | Facing::West => (depth, across),
        _ => (across, depth),
    };
    Rect::new(
        at[0] - w / 2.0,
        at[1] - d / 2.0,
        at[0] + w / 2.0,
        at[1] + d / 2.0,
    )
}

/// Where one thing goes in `space`: against one of its edges, front
/// inwards, or free inside it.
/// In a corridor (`corridor`) only against its long sides.
fn spot(
    rng: &mut Rng,
    space: &Rect,
    kind: ObstacleKind,
    s: [f64; 3],
    corridor: bool,
) -> Option<(Rect, Facing)> {
    let (a, b) = (s[0], s[1]);
    let gap = 0.02;
    if against_wall(kind) || corridor {
        let facing = if !corridor {
            rng.pick(&[Facing::North, Facing::East, Facing::South, Facing::West])
        } else if space.w() < space.d() {
            rng.pick(&[Facing::East, Facing::West])
        } else {
            rng.pick(&[Facing::North, Facing::South])
        };
        // The edge is behind it.
        let (along_lo, along_hi) = match facing {
            Facing::North | Facing::South => (space.x0 + a / 2.0 + gap, space.x1 - a / 2.0 - gap),
            _ => (space.y0 + a / 2.0 + gap, space.y1 - a / 2.0 - gap),
        };
        if along_lo >= along_hi {
            return None;
        }
        let t = rng.range(along_lo, along_hi);
        let at = match facing {
            Facing::South => [t, space.y1 - b / 2.0 - gap],
            Facing::North => [t, space.y0 + b / 2.0 + gap],
            Facing::West => [space.x1 - b / 2.0 - gap, t],
            Facing::East => [space.x0 + b / 2.0 + gap, t],
        };
        return Some((footprint(at, a, b, facing), facing));
    }
    let facing = rng.pick(&[Facing::North, Facing::East, Facing::South, Facing::West]);
    let r = footprint([0.0, 0.0], a, b, facing);
    let m = 0.3;
    let (xl, xh) = (space.x0 + m - r.x0, space.x1 - m - r.x1);
    let (yl, yh) = (space.y0 + m - r.y0, space.y1 - m - r.y1);
    if xl >= xh || yl >= yh {
        return None;
    }
    Some((
        footprint([rng.range(xl, xh), rng.range(yl, yh)], a, b, facing),
        facing,
    ))
}

/// The things in the spaces: 6 to 12 a room (fewer in small ones), 0 to
/// 4 along a corridor leg (leaving at least a metre of its width free).
/// `keep_clear` are the doorway approaches, junctions and the start strip.
pub fn furnish(
    rng: &mut Rng,
    spaces: &[Space],
    keep_clear: &[Rect],
    ceiling: f64,
) -> Vec<Obstacle> {
    use ObstacleKind as K;
    let room_kinds = [
        K::Shelf,
        K::Shelf,
        K::Sofa,
        K::Desk,
        K::Desk,
        K::Bin,
        K::Lamp,
        K::Plant,
        K::Person,
        K::Table,
        K::Table,
        K::Chair,
        K::Box,
        K::Cylinder,
    ];
    let corridor_kinds = [K::Bin, K::Plant, K::Person, K::Person, K::Box, K::Shelf];
    let mut placed: Vec<Rect> = Vec::new();
    let mut out = Vec::new();
    for space in spaces {
        let r = space.rect;
        let (kinds, count): (&[K], u64) = match space.kind {
            SpaceKind::Room => {
                let by_area = (r.w() * r.d() / 5.0).floor() as u64;
                (&room_kinds, (6 + rng.next_u64() % 7).min(by_area.max(2)))
            }
            SpaceKind::Corridor => (&corridor_kinds, rng.next_u64() % 5),
        };
        let narrow = r.w().min(r.d());
        for _ in 0..count {
            let kind = rng.pick(kinds);
            let mut s = size(rng, kind, ceiling);
            if space.kind == SpaceKind::Corridor {
                // Things along a corridor are shallow: a metre of its width stays free.
                s[1] = s[1].min(narrow - 1.1);
                if kind == K::Box || kind == K::Bin || kind == K::Plant {
                    s[0] = s[0].min(narrow - 1.1);
                }
                if s[0] < 0.2 || s[1] < 0.2 {
                    continue;
                }
            }
            let col = colour(rng, kind);
            for _attempt in 0..30 {
                let corridor = space.kind == SpaceKind::Corridor;
                let Some((fp, facing)) = spot(rng, &r, kind, s, corridor) else {
                    break;
                };
                let clear = keep_clear.iter().all(|z| !z.overlaps(&fp))
                    && placed.iter().all(|p| !p.grow(0.35).overlaps(&fp));
                if !clear {
                    continue;
                }
                placed.push(fp);
                out.push(Obstacle {
                    kind,
                    at: fp.centre(),
                    size: [fp.w(), fp.d(), s[2]],
                    colour: col,
                    facing,
                });
                break;
            }
        }
    }
    out
}
