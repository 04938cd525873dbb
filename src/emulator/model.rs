//! The emulated AR.Drone 2's flight: a documented quadrotor model
//! (docs/SPEC.md, "The emulator's flight model"), stepped in fixed ticks.
//!
//! Not the real drone's dynamics, but their shape: the body tilts towards
//! the commanded angle with a short lag, tilt accelerates it against a
//! linear drag (so a held tilt gives a steady speed), hover brakes it to a
//! stop, the yaw rate and the climb rate follow their commands with a lag,
//! and the altitude is held when the climb command is zero. The cameras
//! stay level (the renderer draws no tilt).

use crate::scene::geometry::{Body, Contact, World};
use crate::scene::path::Pose;

/// Gravity, m/s².
const G: f64 = 9.81;

/// The model's constants.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelParams {
    /// Largest tilt, radians (a pitch or roll command of ±1).
    pub tilt_max: f64,
    /// Lag of the tilt behind its command, seconds.
    pub tilt_lag: f64,
    /// Linear drag, 1/s: the steady speed at tilt θ is g·tan θ / drag.
    pub drag: f64,
    /// Time constant of the hover brake, seconds.
    pub hover_brake: f64,
    /// Largest yaw rate, degrees per second (a yaw command of ±1).
    pub yaw_rate_max: f64,
    /// Lag of the yaw rate, seconds.
    pub yaw_lag: f64,
    /// Largest climb or descent rate, m/s (a gaz command of ±1).
    pub climb_max: f64,
    /// Height the take-off climbs to, metres.
    pub takeoff_height: f64,
    /// Lowest and highest height the altitude control allows, metres.
    pub height_range: (f64, f64),
    /// Battery drain while flying and on the ground, percent per second.
    pub drain: (f64, f64),
    /// Half the side of the body's square footprint, metres (517 mm hull).
    pub half_side: f64,
    /// Half the body's height, metres.
    pub half_height: f64,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            tilt_max: 0.21,
            tilt_lag: 0.12,
            drag: 0.7,
            hover_brake: 0.35,
            yaw_rate_max: 100.0,
            yaw_lag: 0.1,
            climb_max: 0.7,
            takeoff_height: 0.8,
            height_range: (0.25, 2.5),
            drain: (100.0 / 720.0, 0.005),
            half_side: 0.2585,
            half_height: 0.06,
        }
    }
}

/// The flight phase, numbered as the navdata's major control state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// On the ground (2).
    Landed,
    /// Climbing to the take-off height (6).
    TakingOff,
    /// In the air (3 moving, 4 hovering).
    Flying,
    /// Descending to land (8).
    Landing,
}

/// What the drone is told to do this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// Brake to a stop and hold the height.
    Hover,
    /// Tilt and turn: roll (right +), pitch (forward −), gaz (up +), yaw
    /// (right +), each −1..=1.
    Move {
        /// Roll.
        roll: f64,
        /// Pitch.
        pitch: f64,
        /// Climb.
        gaz: f64,
        /// Yaw rate.
        yaw: f64,
    },
}

/// A collision: when, with what, and how fast the drone was going.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// Seconds since the start.
    pub time: f64,
    /// What was hit.
    pub contact: Contact,
    /// Where the drone was, x and y, metres.
    pub at: [f64; 2],
    /// Horizontal speed, m/s.
    pub speed: f64,
    /// The unit horizontal direction it was moving in (zero if it was not).
    pub towards: [f64; 2],
    /// Its height, metres.
    pub height: f64,
    /// The body where it touched (the step that was refused).
    pub body: Body,
}

/// The drone's state.
#[derive(Clone, Debug, PartialEq)]
pub struct Quadrotor {
    /// Constants.
    pub params: ModelParams,
    /// Phase.
    pub phase: Phase,
    /// Position x, y and height, metres.
    pub position: [f64; 3],
    /// Heading, degrees (0 along +y, 90 along +x), in [0, 360).
    pub yaw_deg: f64,
    /// World velocity x, y, z, m/s.
    pub velocity: [f64; 3],
    /// Pitch and roll, radians (pitch − nose down).
    pub tilt: [f64; 2],
    /// Yaw rate, degrees per second.
    pub yaw_rate: f64,
    /// Height the altitude control holds, metres.
    pub hold_height: f64,
    /// Battery, percent.
    pub battery: f64,
    /// Seconds since the start.
    pub time: f64,
    /// Metres flown (horizontal).
    pub distance: f64,
    /// Every collision, in order.
    pub collisions: Vec<Collision>,
    in_contact: bool,
    contact_ended: Option<f64>,
}

fn approach(value: f64, target: f64, dt: f64, lag: f64) -> f64 {
    value + (target - value) * (1.0 - (-dt / lag.max(1e-6)).exp())
}

impl Quadrotor {
    /// A landed drone at `pose` (its height is ignored: on the floor).
    pub fn new(params: ModelParams, pose: &Pose) -> Quadrotor {
        Quadrotor {
            params,
            phase: Phase::Landed,
            position: [pose.x, pose.y, 0.0],
            yaw_deg: pose.yaw_deg.rem_euclid(360.0),
            velocity: [0.0; 3],
            tilt: [0.0; 2],
            yaw_rate: 0.0,
            hold_height: 0.0,
            battery: 100.0,
            time: 0.0,
            distance: 0.0,
            collisions: Vec::new(),
            in_contact: false,
            contact_ended: None,
        }
    }

    /// The cameras' pose.
    pub fn pose(&self) -> Pose {
        Pose {
            x: self.position[0],
            y: self.position[1],
            height: self.position[2].max(0.05),
            yaw_deg: self.yaw_deg,
            attitude: crate::camera::Attitude {
                pitch: self.tilt[0],
                roll: self.tilt[1],
            },
        }
    }

    /// The body at a position.
    pub fn body_at(&self, position: [f64; 3]) -> Body {
        Body {
            centre: position,
            yaw_deg: self.yaw_deg,
            half_side: self.params.half_side,
            half_height: self.params.half_height,
        }
    }

    /// Starts a take-off (landed only).
    pub fn take_off(&mut self) {
        if self.phase == Phase::Landed {
            self.phase = Phase::TakingOff;
            self.hold_height = self.params.takeoff_height;
        }
    }

    /// Starts a landing (in the air only).
    pub fn land(&mut self) {
        if matches!(self.phase, Phase::TakingOff | Phase::Flying) {
            self.phase = Phase::Landing;
        }
    }

    /// Cuts the motors (emergency): down at once.
    pub fn cut(&mut self) {
        self.phase = Phase::Landed;
        self.position[2] = 0.0;
        self.velocity = [0.0; 3];
        self.tilt = [0.0; 2];
        self.yaw_rate = 0.0;
    }

    /// Whether it is moving (the navdata's "flying" rather than "hovering").
    pub fn moving(&self) -> bool {
        let [vx, vy, vz] = self.velocity;
        (vx * vx + vy * vy + vz * vz).sqrt() > 0.05 || self.yaw_rate.abs() > 2.0
    }

    /// Advances `dt` seconds under `control`; collisions against `world`
    /// stop the drone where it was and are recorded.
    pub fn step(&mut self, dt: f64, control: Control, world: &World) {
        let p = self.params.clone();
        self.time += dt;
        let airborne = self.phase != Phase::Landed;
        self.battery = (self.battery - dt * if airborne { p.drain.0 } else { p.drain.1 }).max(0.0);
        if !airborne {
            return;
        }
        let (roll, pitch, gaz, yaw) = match (self.phase, control) {
            (
                Phase::Flying,
                Control::Move {
                    roll,
                    pitch,
                    gaz,
                    yaw,
                },
            ) => (
                roll.clamp(-1.0, 1.0),
                pitch.clamp(-1.0, 1.0),
                gaz.clamp(-1.0, 1.0),
                yaw.clamp(-1.0, 1.0),
            ),
            _ => (0.0, 0.0, 0.0, 0.0),
        };
        let hovering = !matches!((self.phase, control), (Phase::Flying, Control::Move { .. }));
        // Attitude and yaw rate.
        self.tilt[0] = approach(self.tilt[0], pitch * p.tilt_max, dt, p.tilt_lag);
        self.tilt[1] = approach(self.tilt[1], roll * p.tilt_max, dt, p.tilt_lag);
        self.yaw_rate = approach(self.yaw_rate, yaw * p.yaw_rate_max, dt, p.yaw_lag);
        self.yaw_deg = (self.yaw_deg + self.yaw_rate * dt).rem_euclid(360.0);
        // Horizontal velocity: tilt accelerates against drag; hover brakes.
        let a = self.yaw_deg.to_radians();
        let (fwd, right) = ([a.sin(), a.cos()], [a.cos(), -a.sin()]);
        for i in 0..2 {
            let v = self.velocity[i];
            self.velocity[i] = if hovering {
                approach(v, 0.0, dt, p.hover_brake)
            } else {
                let acc = G * (-self.tilt[0]).tan() * fwd[i] + G * self.tilt[1].tan() * right[i];
                v + (acc - p.drag * v) * dt
            };
        }
        // Vertical: the phase's climb, the pilot's gaz or the altitude hold.
        let z = self.position[2];
        let vz_target = match self.phase {
            Phase::TakingOff => p.climb_max,
            Phase::Landing => -0.5,
            _ if gaz != 0.0 => gaz * p.climb_max,
            _ => ((self.hold_height - z) * 2.0).clamp(-p.climb_max, p.climb_max),
        };
        self.velocity[2] = approach(self.velocity[2], vz_target, dt, 0.15);
        let mut next = [
            self.position[0] + self.velocity[0] * dt,
            self.position[1] + self.velocity[1] * dt,
            (z + self.velocity[2] * dt).max(0.0),
        ];
        if self.phase == Phase::Flying && gaz != 0.0 {
            next[2] = next[2].clamp(p.height_range.0, p.height_range.1);
            self.hold_height = next[2];
        }
        match self.phase {
            Phase::TakingOff if next[2] >= p.takeoff_height => {
                next[2] = p.takeoff_height;
                self.phase = Phase::Flying;
            }
            Phase::Landing if next[2] <= 0.0 => {
                self.cut();
                return;
            }
            _ => {}
        }
        let yaw_after = self.yaw_deg;
        let yaw_before = (self.yaw_deg - self.yaw_rate * dt).rem_euclid(360.0);
        // Resolve the step: the move and the turn together, else the move
        // alone, else the turn alone, else neither.
        let clear = |q: &Quadrotor, pos: [f64; 3], yaw: f64| {
            let mut b = q.body_at(pos);
            b.yaw_deg = yaw;
            world.contact(&b)
        };
        let here = self.position;
        let hit = clear(self, next, yaw_after);
        let (position, yaw) = match hit {
            None => (next, yaw_after),
            Some(_) if clear(self, next, yaw_before).is_none() => (next, yaw_before),
            Some(_) if clear(self, here, yaw_after).is_none() => (here, yaw_after),
            Some(_) => (here, yaw_before),
        };
        match hit {
            Some(contact) => {
                // One collision per contact, and touches less than a second apart are one.
                let new =
                    !self.in_contact && self.contact_ended.is_none_or(|t| self.time - t >= 1.0);
                if new {
                    let [vx, vy, _] = self.velocity;
                    let speed = (vx * vx + vy * vy).sqrt();
                    let towards = if speed > 1e-9 {
                        [vx / speed, vy / speed]
                    } else {
                        [0.0; 2]
                    };
                    self.collisions.push(Collision {
                        time: self.time,
                        contact,
                        at: [here[0], here[1]],
                        speed,
                        towards,
                        height: here[2],
                        body: {
                            let mut b = self.body_at(next);
                            b.yaw_deg = yaw_after;
                            b
                        },
                    });
                }
                self.in_contact = true;
            }
            None => {
                if self.in_contact {
                    self.contact_ended = Some(self.time);
                }
                self.in_contact = false;
            }
        }
        if position == here {
            // The bump: stopped where it was.
            self.velocity = [0.0; 3];
        }
        if yaw != yaw_after {
            self.yaw_rate = 0.0;
        }
        let (dx, dy) = (position[0] - here[0], position[1] - here[1]);
        self.distance += (dx * dx + dy * dy).sqrt();
        self.position = position;
        self.yaw_deg = yaw;
    }
}
