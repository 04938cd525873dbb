//! Drone paths: one pose per frame.

use super::room::Room;
use crate::camera::Attitude;
use crate::error::{Error, Result};

/// Where the drone is: position on the floor plan, height, heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Height above the floor, metres.
    pub height: f64,
    /// Heading, degrees; 0 looks along +y, 90 along +x.
    pub yaw_deg: f64,
    /// Pitch and roll of the body and its cameras (level on the rendered paths).
    pub attitude: Attitude,
}

/// The kinds of path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathKind {
    /// From the south wall towards the north, weaving and looking around.
    Walk,
    /// A circle around the room's centre, looking along it.
    Circle,
    /// Turning on the spot at the room's centre.
    Spin,
}

impl PathKind {
    /// Parses `walk`, `circle` or `spin`.
    pub fn parse(s: &str) -> Result<PathKind> {
        match s {
            "walk" => Ok(PathKind::Walk),
            "circle" => Ok(PathKind::Circle),
            "spin" => Ok(PathKind::Spin),
            _ => Err(Error::param("path", format!("`{s}`: walk, circle or spin"))),
        }
    }
}

/// Frames per second of the rendered sequences' clock.
pub const FRAME_RATE: f64 = 15.0;

/// The pose of each of `frames` frames. In a room with interior walls
/// (version 2 suites and corridors) a walk goes straight north from the
/// clear spot by the south wall nearest its middle, as far as it stays clear.
pub fn poses(room: &Room, kind: PathKind, frames: u32, height: f64) -> Vec<Pose> {
    let walled = room.obstacles.iter().any(|o| o.kind.is_wall());
    if kind == PathKind::Walk && walled {
        if let Some(p) = clear_walk(room, frames, height) {
            return p;
        }
    }
    let [w, d, _] = room.size;
    (0..frames)
        .map(|k| {
            let s = if frames > 1 {
                k as f64 / (frames - 1) as f64
            } else {
                0.0
            };
            match kind {
                PathKind::Walk => Pose {
                    x: w / 2.0 + 0.15 * w * (std::f64::consts::PI * 1.5 * s).sin(),
                    y: 0.8 + s * (d - 2.8),
                    height,
                    yaw_deg: 20.0 * (std::f64::consts::TAU * s).sin(),
                    attitude: Attitude::default(),
                },
                PathKind::Circle => {
                    let a = std::f64::consts::TAU * s;
                    let r = 0.3 * w.min(d);
                    Pose {
                        x: w / 2.0 + r * a.cos(),
                        y: d / 2.0 + r * a.sin(),
                        height,
                        yaw_deg: -a.to_degrees(),
                        attitude: Attitude::default(),
                    }
                }
                PathKind::Spin => Pose {
                    x: w / 2.0,
                    y: d / 2.0,
                    height,
                    yaw_deg: 360.0 * s,
                    attitude: Attitude::default(),
                },
            }
        })
        .collect()
}

/// A walk north from the clear spot by the south wall nearest its middle,
/// to 2 m from the north wall or the first thing in the way.
fn clear_walk(room: &Room, frames: u32, height: f64) -> Option<Vec<Pose>> {
    use super::geometry::{Body, World};
    let world = World::new(room);
    let [w, d, _] = room.size;
    let clear = |x: f64, y: f64| {
        world
            .contact(&Body {
                centre: [x, y, height],
                yaw_deg: 0.0,
                half_side: 0.35,
                half_height: 0.1,
            })
            .is_none()
    };
    let mut xs: Vec<f64> = (0..=20).map(|i| w * i as f64 / 20.0).collect();
    xs.sort_by(|a, b| (a - w / 2.0).abs().total_cmp(&(b - w / 2.0).abs()));
    let x = xs.into_iter().find(|&x| clear(x, 0.8))?;
    let mut end = 0.8;
    while end + 0.1 <= d - 2.0 && clear(x, end + 0.1) {
        end += 0.1;
    }
    Some(
        (0..frames)
            .map(|k| {
                let s = if frames > 1 {
                    k as f64 / (frames - 1) as f64
                } else {
                    0.0
                };
                Pose {
                    x,
                    y: 0.8 + s * (end - 0.8),
                    height,
                    yaw_deg: 20.0 * (std::f64::consts::TAU * s).sin(),
                    attitude: Attitude::default(),
                }
            })
            .collect(),
    )
}
