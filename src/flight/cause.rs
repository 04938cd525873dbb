//! Why a simulated collision happened, from what the station saw before
//! it: the classes of docs/SPEC.md ("Collision causes"), tried in order of
//! precedence, the first that applies naming the collision.
//!
//! The contact point is the edge of the body in the direction it moved:
//! the drone's position plus `half_side + 0.03` m along its motion, at its
//! height. A glimpse (a front frame the pilot steered by) "sees" the
//! point when the point's projection at the impact height or 0.15 m
//! above the floor falls inside the image away from its side margins
//! (`EDGE_MARGIN` of the width each side); it "marks" it when the mask
//! there is not floor.

use crate::camera::{BodyAxes, FRONT};
use crate::emulator::Collision;
use crate::scene::geometry::{Contact, World};
use crate::scene::path::Pose;
use serde::{Deserialize, Serialize};

/// Seconds of glimpses before a collision that are looked at.
pub const LOOK_BACK: f64 = 3.0;
/// A point first marked less than this many seconds before the collision
/// was marked too late to stop (the emulator's hover brake needs about a
/// second from 0.5 m/s, beside the link's and the engine's latency).
pub const TOO_LATE: f64 = 1.0;
/// Seconds after a bottom refresh during which a collision counts as the refresh's.
pub const AFTER_REFRESH: f64 = 0.5;
/// The share of the image's width each side that counts as its edge.
pub const EDGE_MARGIN: f64 = 0.08;
/// A touched part whose bottom is higher than this above the floor, metres,
/// stands over floor (a table top, a seat, a shelf board).
pub const OVERHANG: f64 = 0.25;

/// Why a collision happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// The front camera was off or just back: a bottom refresh at or
    /// within `AFTER_REFRESH` s before the collision.
    Refresh,
    /// What was hit stands above floor the camera sees (a table top, a
    /// shelf): every part the body touched starts above `OVERHANG`.
    Overhang,
    /// The contact point was never inside the image away from its edges
    /// in the last `LOOK_BACK` s (it came in from the side).
    ImageEdge,
    /// Seen but never marked as obstacle.
    NeverMarked,
    /// Marked first less than `TOO_LATE` s before the collision.
    MarkedLate,
    /// Marked in time: the pilot flew into it anyway.
    Pilot,
}

impl Cause {
    /// Every cause, in order of precedence.
    pub const ALL: [Cause; 6] = [
        Cause::Refresh,
        Cause::Overhang,
        Cause::ImageEdge,
        Cause::NeverMarked,
        Cause::MarkedLate,
        Cause::Pilot,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Cause::Refresh => "refresh",
            Cause::Overhang => "overhang",
            Cause::ImageEdge => "image-edge",
            Cause::NeverMarked => "never-marked",
            Cause::MarkedLate => "marked-late",
            Cause::Pilot => "pilot",
        }
    }
}

/// A front frame the pilot was given: when it was captured, where the
/// camera was, and its mask (255 floor) at `size`.
#[derive(Clone, Debug)]
pub struct Glimpse {
    /// Emulator seconds at capture.
    pub captured: f64,
    /// The camera's pose at capture.
    pub pose: Pose,
    /// The mask the pilot steered by.
    pub mask: Vec<u8>,
    /// Its size.
    pub size: (u32, u32),
}

/// What a glimpse made of a world point: not seen, seen as floor, marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sight {
    Unseen,
    Floor,
    Marked,
}

fn sight(g: &Glimpse, points: &[[f64; 3]]) -> Sight {
    let axes = BodyAxes::new(g.pose.yaw_deg, g.pose.attitude);
    let eye = [g.pose.x, g.pose.y, g.pose.height];
    let (w, h) = (g.size.0 as f64, g.size.1 as f64);
    let mut best = Sight::Unseen;
    for &p in points {
        let Some((x, y)) = FRONT.project(g.size, &axes, eye, p) else {
            continue;
        };
        if x < EDGE_MARGIN * w || x >= (1.0 - EDGE_MARGIN) * w || y < 0.0 || y >= h {
            continue;
        }
        let i = y as usize * g.size.0 as usize + x as usize;
        if g.mask.get(i).is_some_and(|&v| v != 255) {
            return Sight::Marked;
        }
        best = Sight::Floor;
    }
    best
}

/// The contact point and the points a glimpse is asked about.
fn contact_points(c: &Collision, half_side: f64) -> Vec<[f64; 3]> {
    let reach = half_side + 0.03;
    let p = [
        c.at[0] + c.towards[0] * reach,
        c.at[1] + c.towards[1] * reach,
    ];
    vec![[p[0], p[1], c.height], [p[0], p[1], 0.15]]
}

/// Whether every part of the obstacle the body touched starts more than
/// `OVERHANG` m above the floor (walls never do).
fn stands_over_floor(c: &Collision, world: &World) -> bool {
    match c.contact {
        Contact::Wall(_) => false,
        Contact::Obstacle(i) => world
            .lowest_touched(&c.body, i)
            .is_some_and(|z| z > OVERHANG),
    }
}

/// The cause of collision `c` in `world` for a body of `half_side`:
/// `glimpses` are the frames the pilot was given (any order; those
/// outside the `LOOK_BACK` window before the collision are ignored) and
/// `last_refresh` when the pilot last had the front camera off (None: never in flight).
pub fn classify(
    c: &Collision,
    world: &World,
    half_side: f64,
    glimpses: &[Glimpse],
    last_refresh: Option<f64>,
) -> Cause {
    if last_refresh.is_some_and(|t| c.time - t <= AFTER_REFRESH + 1e-9) {
        return Cause::Refresh;
    }
    if stands_over_floor(c, world) {
        return Cause::Overhang;
    }
    let points = contact_points(c, half_side);
    let mut recent: Vec<&Glimpse> = glimpses
        .iter()
        .filter(|g| g.captured <= c.time && c.time - g.captured <= LOOK_BACK)
        .collect();
    recent.sort_by(|a, b| a.captured.total_cmp(&b.captured));
    let sights: Vec<(f64, Sight)> = recent
        .iter()
        .map(|g| (g.captured, sight(g, &points)))
        .collect();
    if sights.iter().all(|(_, s)| *s == Sight::Unseen) {
        return Cause::ImageEdge;
    }
    match sights.iter().find(|(_, s)| *s == Sight::Marked) {
        None => Cause::NeverMarked,
        Some((t, _)) if c.time - t < TOO_LATE => Cause::MarkedLate,
        Some(_) => Cause::Pilot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Attitude;
    use crate::scene::room::{Obstacle, ObstacleKind, Room};

    const SIZE: (u32, u32) = (160, 90);
    const HALF: f64 = 0.2585;

    fn room(kind: ObstacleKind, size: [f64; 3]) -> Room {
        let mut r: Room = toml::from_str(
            r#"
            size = [6.0, 12.0, 3.0]
            [floor]
            kind = "wood"
            colour = [0.4, 0.3, 0.2]
            [walls]
            colours = [[0.9, 0.9, 0.9]]
            [[lights]]
            at = [3.0, 5.0, 2.9]
            intensity = 2.0
            "#,
        )
        .unwrap();
        r.obstacles.push(Obstacle {
            kind,
            at: [3.0, 5.0 + size[1] / 2.0],
            size,
            colour: [0.2, 0.2, 0.8],
            facing: Default::default(),
        });
        r
    }

    /// A head-on hit at (3, 5 - reach) moving north at 0.8 m height, at time 10 s.
    fn hit() -> Collision {
        let at = [3.0, 5.0 - HALF - 0.01];
        Collision {
            time: 10.0,
            contact: Contact::Obstacle(0),
            at,
            speed: 0.5,
            towards: [0.0, 1.0],
            height: 0.8,
            body: crate::scene::geometry::Body {
                centre: [at[0], at[1] + 0.02, 0.8],
                yaw_deg: 0.0,
                half_side: HALF,
                half_height: 0.06,
            },
        }
    }

    /// A glimpse at `t` from `back` metres behind the hit, looking north
    /// turned by `yaw`; the mask marks rows from `first_obstacle_row` up.
    fn glimpse(t: f64, back: f64, yaw: f64, marked: bool) -> Glimpse {
        let pose = Pose {
            x: 3.0,
            y: 5.0 - back,
            height: 0.8,
            yaw_deg: yaw,
            attitude: Attitude::default(),
        };
        let value = if marked { 0 } else { 255 };
        Glimpse {
            captured: t,
            pose,
            mask: vec![value; (SIZE.0 * SIZE.1) as usize],
            size: SIZE,
        }
    }

    fn cause(r: &Room, glimpses: &[Glimpse], refresh: Option<f64>) -> Cause {
        classify(&hit(), &World::new(r), HALF, glimpses, refresh)
    }

    #[test]
    fn each_cause_on_its_staged_case_in_order_of_precedence() {
        let boxed = room(ObstacleKind::Box, [1.0, 0.5, 1.2]);
        let seen_marked = [glimpse(8.0, 2.0, 0.0, true), glimpse(9.5, 0.8, 0.0, true)];
        // Marked 2 s before: the pilot's fault.
        assert_eq!(cause(&boxed, &seen_marked, None), Cause::Pilot);
        // A refresh just before outranks it.
        assert_eq!(cause(&boxed, &seen_marked, Some(9.7)), Cause::Refresh);
        assert_eq!(cause(&boxed, &seen_marked, Some(8.0)), Cause::Pilot);
        // Seen as floor, then marked 0.5 s before: late.
        let late = [glimpse(8.0, 2.0, 0.0, false), glimpse(9.5, 0.8, 0.0, true)];
        assert_eq!(cause(&boxed, &late, None), Cause::MarkedLate);
        // Seen, never marked.
        let unmarked = [glimpse(8.0, 2.0, 0.0, false), glimpse(9.5, 0.8, 0.0, false)];
        assert_eq!(cause(&boxed, &unmarked, None), Cause::NeverMarked);
        // Only seen while looking 60 degrees away, or too long ago: the image edge.
        let aside = [glimpse(8.0, 2.0, 60.0, true), glimpse(5.0, 3.0, 0.0, true)];
        assert_eq!(cause(&boxed, &aside, None), Cause::ImageEdge);
        assert_eq!(cause(&boxed, &[], None), Cause::ImageEdge);
        // A table top at flight height over open floor: an overhang, whatever the glimpses.
        let table = room(ObstacleKind::Table, [1.2, 0.8, 0.8]);
        assert_eq!(cause(&table, &seen_marked, None), Cause::Overhang);
        assert_eq!(cause(&table, &seen_marked, Some(9.9)), Cause::Refresh);
        // The names are distinct and in the order of precedence.
        let names: std::collections::BTreeSet<&str> = Cause::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names.len(), Cause::ALL.len());
        assert!(Cause::ALL.windows(2).all(|w| w[0] < w[1]));
    }
}
