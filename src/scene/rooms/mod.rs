//! The room generator, version 2: one furnished room, a suite of two or
//! three rooms joined by doorways, or corridors (straight, L, T, cross)
//! with side rooms. Interior walls are `partition` obstacles, doorways
//! `doorway` obstacles (their lintels); the room's box is the outer bound.
//! Version 1 is `Room::from_seed`, unchanged.

pub mod dress;
pub mod furnish;
pub mod plan;
#[cfg(test)]
mod tests;

use super::room::{
    default_bottom_camera, grey, CameraSpec, Obstacle, ObstacleKind, Rng, Room, WallSpec,
};
use plan::{CorridorShape, Plan, Rect, Space, SpaceKind};

/// Which generator, and for version 2 which layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Version 1: `Room::from_seed` (one box room, 3 to 7 obstacles).
    Classic,
    /// One room with more furniture, windows, pictures and rugs.
    Room,
    /// Two or three rooms joined by doorways.
    Suite,
    /// Corridors 1.5 to 3 m wide with turns, junctions and side rooms.
    Corridor,
}

impl Layout {
    /// Every layout, version 1 first.
    pub const ALL: [Layout; 4] = [
        Layout::Classic,
        Layout::Room,
        Layout::Suite,
        Layout::Corridor,
    ];

    /// Parses `classic` (or `v1`), `room`, `suite` or `corridor`.
    pub fn parse(s: &str) -> Result<Layout, String> {
        match s {
            "classic" | "v1" => Ok(Layout::Classic),
            "room" => Ok(Layout::Room),
            "suite" => Ok(Layout::Suite),
            "corridor" => Ok(Layout::Corridor),
            _ => Err(format!(
                "layout `{s}`: classic (v1), room, suite or corridor"
            )),
        }
    }

    /// Its name, as `parse` reads it.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Classic => "classic",
            Layout::Room => "room",
            Layout::Suite => "suite",
            Layout::Corridor => "corridor",
        }
    }
}

impl Room {
    /// A room of `layout` from a seed: `Classic` is `Room::from_seed`, the
    /// others are the version 2 generator ([`v2`]).
    pub fn generate(seed: u64, layout: Layout) -> Room {
        match layout {
            Layout::Classic => Room::from_seed(seed),
            _ => v2(seed, layout),
        }
    }
}

/// Distance a doorway's approach is kept clear on each side, metres.
pub const APPROACH: f64 = 1.3;
/// Depth of the strip along the south wall kept clear for the start, metres.
pub const START_STRIP: f64 = 2.2;

/// The approach of a doorway: its opening stretched `APPROACH` metres
/// through the wall both ways and 0.2 m wider.
pub fn approach(opening: &Rect) -> Rect {
    if opening.w() < opening.d() {
        Rect::new(
            opening.x0 - APPROACH,
            opening.y0 - 0.2,
            opening.x1 + APPROACH,
            opening.y1 + 0.2,
        )
    } else {
        Rect::new(
            opening.x0 - 0.2,
            opening.y0 - APPROACH,
            opening.x1 + 0.2,
            opening.y1 + APPROACH,
        )
    }
}

fn single(rng: &mut Rng) -> Plan {
    let size = [
        rng.range(4.5, 9.0),
        rng.range(8.0, 15.0),
        rng.range(2.5, 3.2),
    ];
    Plan {
        size,
        spaces: vec![Space {
            rect: Rect::new(0.0, 0.0, size[0], size[1]),
            kind: SpaceKind::Room,
        }],
        doorways: Vec::new(),
    }
}

/// The random stream of a version 2 room (its plan is drawn first).
pub fn stream(seed: u64, layout: Layout) -> Rng {
    Rng::new(seed ^ 0x0002_0000_0000_0002 ^ ((layout as u64) << 40))
}

/// The plan of a version 2 layout (`Classic` has none: a single room).
pub fn plan_of(rng: &mut Rng, layout: Layout) -> Plan {
    match layout {
        Layout::Suite => plan::suite(rng),
        Layout::Corridor => {
            let shape = rng.pick(&[
                CorridorShape::Straight,
                CorridorShape::L,
                CorridorShape::T,
                CorridorShape::Cross,
            ]);
            plan::corridor(rng, shape)
        }
        Layout::Room | Layout::Classic => single(rng),
    }
}

/// A version 2 room from a seed: the layout's plan, its partitions and
/// doorways (obstacles first, in that order), furniture, floor, walls and
/// lights. Its random stream is not version 1's: seeds give other rooms.
pub fn v2(seed: u64, layout: Layout) -> Room {
    let mut rng = stream(seed, layout);
    let plan = plan_of(&mut rng, layout);
    let [w, d, h] = plan.size;
    let paint = grey(&mut rng, 0.6, 0.92);
    let accent = if rng.range(0.0, 1.0) < 0.3 {
        grey(&mut rng, 0.45, 0.9)
    } else {
        paint
    };
    let mut free: Vec<Rect> = plan.spaces.iter().map(|s| s.rect).collect();
    free.extend(plan.doorways.iter().map(|o| o.rect));
    let mut obstacles: Vec<Obstacle> = plan::solids(w, d, &free)
        .into_iter()
        .map(|b| Obstacle {
            kind: ObstacleKind::Partition,
            at: b.centre(),
            size: [b.w(), b.d(), h],
            colour: paint,
            facing: Default::default(),
        })
        .collect();
    obstacles.extend(plan.doorways.iter().map(|o| Obstacle {
        kind: ObstacleKind::Doorway,
        at: o.rect.centre(),
        size: [o.rect.w(), o.rect.d(), o.height],
        colour: paint,
        facing: Default::default(),
    }));
    let mut keep_clear: Vec<Rect> = plan.doorways.iter().map(|o| approach(&o.rect)).collect();
    keep_clear.push(Rect::new(0.0, 0.0, w, START_STRIP));
    let legs: Vec<&Space> = plan
        .spaces
        .iter()
        .filter(|s| s.kind == SpaceKind::Corridor)
        .collect();
    for (i, a) in legs.iter().enumerate() {
        for b in &legs[i + 1..] {
            let (ga, gb) = (a.rect.grow(1.0), b.rect.grow(1.0));
            if ga.overlaps(&gb) {
                keep_clear.push(Rect::new(
                    ga.x0.max(gb.x0),
                    ga.y0.max(gb.y0),
                    ga.x1.min(gb.x1),
                    ga.y1.min(gb.y1),
                ));
            }
        }
    }
    let furniture = furnish::furnish(&mut rng, &plan.spaces, &keep_clear, h);
    let floor = dress::floor(&mut rng, &plan.spaces, paint);
    let walls = dress::walls(&mut rng, &plan.spaces, plan.size);
    let mut lights = dress::lights(&mut rng, &plan.spaces, &furniture, h);
    lights.extend(walls.lights);
    lights.truncate(64);
    obstacles.extend(furniture);
    let skirting = rng.pick(&[0.0, 0.08, 0.1, 0.12]);
    Room {
        size: plan.size,
        floor,
        walls: WallSpec {
            colours: vec![paint, paint, paint, accent],
            skirting,
            skirting_colour: grey(&mut rng, 0.1, 0.5),
            doors: walls.doors,
            windows: walls.windows,
            pictures: walls.pictures,
        },
        ceiling: grey(&mut rng, 0.75, 0.9),
        obstacles,
        lights,
        front_camera: CameraSpec::default(),
        bottom_camera: CameraSpec {
            white_balance: [rng.range(0.9, 1.0), 1.0, rng.range(1.0, 1.12)],
            ..default_bottom_camera()
        },
        walkers: Vec::new(),
    }
}
