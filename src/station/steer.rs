//! From navigation decisions to stick commands (docs/SPEC.md, "Steering").
//!
//! The last `votes` decisions vote; the newest breaks ties. A newest
//! decision of `stop` stops at once (an obstacle seen is never outvoted by
//! older frames). The way ahead flies forward at `cruise`; a side column
//! turns towards it at `turn` (scaled by how far off centre it is) while
//! creeping forward; `stop` brakes and turns in place to search, the way
//! it last turned. Sideways drift is always damped with roll.

use crate::nav::Decision;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Steering constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteerParams {
    /// Decisions that vote (1..=30).
    pub votes: usize,
    /// Pitch command straight ahead (0..1; forward is negative on the wire).
    pub cruise: f64,
    /// Share of `cruise` while turning towards a side column (0..1).
    pub turn_speed: f64,
    /// Yaw command towards a side column at the image's edge (0..1).
    pub turn: f64,
    /// Yaw command while searching in place (0..1).
    pub search: f64,
    /// Brake gain: pitch and roll per m/s of body velocity (0..4).
    pub brake: f64,
    /// Flight height the gaz command holds, metres (0.3..2.5).
    pub height: f64,
}

impl Default for SteerParams {
    fn default() -> Self {
        SteerParams {
            votes: 5,
            cruise: 0.2,
            turn_speed: 0.3,
            turn: 0.4,
            search: 0.5,
            brake: 0.6,
            height: 0.8,
        }
    }
}

impl SteerParams {
    /// Checks every field's range, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        let unit = |name: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(format!("steer.{name} = {v}: 0..1"))
            }
        };
        if !(1..=30).contains(&self.votes) {
            return Err(format!("steer.votes = {}: 1..30", self.votes));
        }
        unit("cruise", self.cruise)?;
        unit("turn_speed", self.turn_speed)?;
        unit("turn", self.turn)?;
        unit("search", self.search)?;
        if !(0.0..=4.0).contains(&self.brake) {
            return Err(format!("steer.brake = {}: 0..4", self.brake));
        }
        if !(0.3..=2.5).contains(&self.height) {
            return Err(format!("steer.height = {} m: 0.3..2.5", self.height));
        }
        Ok(())
    }
}

/// One stick command: each −1..=1, as AT*PCMD takes them (progressive).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stick {
    /// Roll (right +).
    pub roll: f32,
    /// Pitch (forward −).
    pub pitch: f32,
    /// Climb (up +).
    pub gaz: f32,
    /// Yaw rate (right +).
    pub yaw: f32,
}

impl Stick {
    /// The stick with no motion toward what the camera shows: no forward
    /// pitch (braking, a positive pitch, stays) and no roll; yaw and climb stay.
    pub fn without_advance(self) -> Stick {
        Stick {
            roll: 0.0,
            pitch: self.pitch.max(0.0),
            ..self
        }
    }

    /// Whether every value is finite and in −1..=1 (what AT*PCMD can carry).
    pub fn sendable(&self) -> bool {
        [self.roll, self.pitch, self.gaz, self.yaw]
            .iter()
            .all(|v| v.is_finite() && (-1.0..=1.0).contains(v))
    }
}

/// The drone's motion as navdata reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Body velocity forward and right, m/s.
    pub velocity: [f64; 2],
    /// Altitude, metres.
    pub altitude: f64,
    /// Heading (navdata's ψ), degrees clockwise.
    pub heading_deg: f64,
    /// Pitch and roll (navdata's θ and φ).
    pub attitude: crate::camera::Attitude,
}

/// The voting and the stick law.
#[derive(Clone, Debug)]
pub struct Steering {
    params: SteerParams,
    columns: u32,
    recent: VecDeque<Decision>,
    last_turn: f64,
}

fn clamp(v: f64, limit: f64) -> f32 {
    v.clamp(-limit, limit) as f32
}

impl Steering {
    /// Steering for masks split into `columns`.
    pub fn new(params: SteerParams, columns: u32) -> Steering {
        Steering {
            params,
            columns: columns.max(1),
            recent: VecDeque::new(),
            last_turn: 1.0,
        }
    }

    /// Columns of the masks.
    pub fn columns(&self) -> u32 {
        self.columns
    }

    /// Forgets the votes (after a pause: refresh, take-off).
    pub fn reset(&mut self) {
        self.recent.clear();
    }

    /// Adds a frame's decision.
    pub fn vote(&mut self, decision: Decision) {
        self.recent.push_back(decision);
        while self.recent.len() > self.params.votes {
            self.recent.pop_front();
        }
    }

    /// The decision the votes give (None before any vote).
    pub fn decision(&self) -> Option<Decision> {
        let newest = *self.recent.back()?;
        if newest == Decision::Stop {
            return Some(Decision::Stop);
        }
        let count = |d: Decision| self.recent.iter().filter(|&&x| x == d).count();
        let best = self
            .recent
            .iter()
            .copied()
            .max_by_key(|&d| (count(d), d == newest))
            .expect("not empty");
        Some(best)
    }

    /// The flight height it holds, metres.
    pub fn height(&self) -> f64 {
        self.params.height
    }

    /// The roll command that damps sideways drift.
    pub fn damp_roll(&self, motion: &Motion) -> f32 {
        clamp(-motion.velocity[1] * self.params.brake, 0.3)
    }

    /// The climb command that holds the flight height.
    pub fn gaz(&self, motion: &Motion) -> f32 {
        clamp((self.params.height - motion.altitude) * 1.5, 0.5)
    }

    /// The stick that backs away from a blocking obstacle: backwards at
    /// `cruise`, turning to search.
    pub fn escape(&self, motion: &Motion) -> Stick {
        let p = &self.params;
        Stick {
            roll: clamp(-motion.velocity[1] * p.brake, 0.3),
            pitch: p.cruise.max(0.05) as f32,
            gaz: self.gaz(motion),
            yaw: (p.search * self.last_turn) as f32,
        }
    }

    /// The stick for a decision.
    pub fn stick(&mut self, decision: Decision, motion: &Motion) -> Stick {
        let p = &self.params;
        let [forward, right] = motion.velocity;
        let roll = clamp(-right * p.brake, 0.3);
        let mid = (self.columns - 1) as f64 / 2.0;
        match decision {
            Decision::Column(k) if (k as f64 - mid).abs() < 0.01 => Stick {
                roll,
                pitch: -p.cruise as f32,
                gaz: self.gaz(motion),
                yaw: 0.0,
            },
            Decision::Column(k) => {
                let off = (k as f64 - mid) / mid.max(1.0);
                self.last_turn = off.signum();
                Stick {
                    roll,
                    pitch: -(p.cruise * p.turn_speed) as f32,
                    gaz: self.gaz(motion),
                    yaw: clamp(p.turn * off, 1.0),
                }
            }
            Decision::Stop => Stick {
                roll,
                // Brake only: a stop never pitches forward.
                pitch: (forward * p.brake).clamp(0.0, 0.3) as f32,
                gaz: self.gaz(motion),
                yaw: (p.search * self.last_turn) as f32,
            },
        }
    }
}
