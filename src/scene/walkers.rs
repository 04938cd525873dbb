//! People walking through a room: each walks to and fro along a segment
//! at a steady speed. `Room::at(t)` is the room at time `t` with each
//! walker standing where it is then (a `person` obstacle after the room's
//! own), so `World::new(&room.at(t))` is the world of that instant.

use super::room::{Facing, Obstacle, ObstacleKind, Rgb, Room};
use serde::{Deserialize, Serialize};

/// A person walking to and fro between two points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Walker {
    /// One end of the walk, metres.
    pub from: [f64; 2],
    /// The other end, metres.
    pub to: [f64; 2],
    /// Walking speed, metres a second.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Height, metres.
    #[serde(default = "default_height")]
    pub height: f64,
    /// Clothes colour.
    pub colour: Rgb,
}

fn default_speed() -> f64 {
    1.0
}
fn default_height() -> f64 {
    1.75
}

/// Footprint of a walking person: shoulders (x) by depth (y), metres.
pub const WALKER_FOOTPRINT: [f64; 2] = [0.5, 0.3];

impl Walker {
    /// Where the walker is at time `t` seconds (at `from` at t = 0) and the way it faces.
    pub fn position(&self, t: f64) -> ([f64; 2], Facing) {
        let (dx, dy) = (self.to[0] - self.from[0], self.to[1] - self.from[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-9 || self.speed <= 0.0 || !t.is_finite() {
            return (self.from, Facing::South);
        }
        let s = (self.speed * t.max(0.0)).rem_euclid(2.0 * len);
        let (k, sign) = if s <= len {
            (s / len, 1.0)
        } else {
            (2.0 - s / len, -1.0)
        };
        let facing = if dx.abs() >= dy.abs() {
            if dx * sign > 0.0 {
                Facing::East
            } else {
                Facing::West
            }
        } else if dy * sign > 0.0 {
            Facing::North
        } else {
            Facing::South
        };
        ([self.from[0] + k * dx, self.from[1] + k * dy], facing)
    }

    /// The walker at time `t` as a `person` obstacle.
    pub fn obstacle(&self, t: f64) -> Obstacle {
        let (at, facing) = self.position(t);
        let [a, b] = WALKER_FOOTPRINT;
        let size = match facing {
            Facing::East | Facing::West => [b, a, self.height],
            _ => [a, b, self.height],
        };
        Obstacle {
            kind: ObstacleKind::Person,
            at,
            size,
            colour: self.colour,
            facing,
        }
    }
}

impl Room {
    /// The room at time `t` seconds: its walkers stand where they are
    /// then, as `person` obstacles after the room's own (obstacle
    /// `obstacles.len() + k` is walker `k`); a room without walkers is
    /// returned as it is. Cheap: build `World::new(&room.at(t))` each tick.
    pub fn at(&self, t: f64) -> Room {
        let mut room = self.clone();
        room.obstacles
            .extend(self.walkers.iter().map(|w| w.obstacle(t)));
        room
    }
}

/// Checks the walkers (the error names the field).
pub fn validate(room: &Room) -> Result<(), String> {
    let [w, d, h] = room.size;
    if room.walkers.len() > 16 {
        return Err("walkers: at most 16".into());
    }
    let inside = |p: [f64; 2]| {
        p[0].is_finite()
            && p[1].is_finite()
            && (0.0..=w).contains(&p[0])
            && (0.0..=d).contains(&p[1])
    };
    for (i, k) in room.walkers.iter().enumerate() {
        if !inside(k.from) || !inside(k.to) {
            return Err(format!("walkers[{i}]: from and to must be inside the room"));
        }
        if !(k.speed.is_finite() && (0.0..=5.0).contains(&k.speed)) {
            return Err(format!("walkers[{i}].speed {}: 0..5 m/s", k.speed));
        }
        if !(k.height.is_finite() && k.height >= 0.5 && k.height < h.min(2.5)) {
            return Err(format!(
                "walkers[{i}].height {}: 0.5..2.5 m and under the ceiling",
                k.height
            ));
        }
        if !k.colour.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err(format!("walkers[{i}].colour: 0..1 per channel"));
        }
    }
    Ok(())
}
