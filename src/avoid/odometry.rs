//! Dead reckoning from navdata alone (what the real drone gives: body
//! velocities, heading, altitude and attitude), never the emulator's true
//! pose; and the recent poses, so a frame is placed where it was captured.

use crate::camera::Attitude;
use std::collections::VecDeque;

/// Seconds of poses kept for lookups by capture time.
pub const HISTORY: f64 = 2.0;

/// Largest step integrated at once, seconds: after a navdata gap the
/// drone is not assumed to have flown on at its last speed.
const MAX_STEP: f64 = 0.2;

/// A pose in the odometry frame: x east and y north of where the flight
/// began (as the navdata heading has it), heading clockwise from north.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OdoPose {
    /// Station seconds.
    pub time: f64,
    /// Position, metres.
    pub position: [f64; 2],
    /// Heading, degrees clockwise from north (navdata's ψ).
    pub heading_deg: f64,
    /// Altitude, metres.
    pub altitude: f64,
    /// Pitch and roll.
    pub attitude: Attitude,
}

impl OdoPose {
    /// The unit vectors of the body's forward and right axes on the floor.
    pub fn axes(&self) -> ([f64; 2], [f64; 2]) {
        let a = self.heading_deg.to_radians();
        ([a.sin(), a.cos()], [a.cos(), -a.sin()])
    }

    /// The world point at `forward`, `right` metres in the body frame.
    pub fn to_world(&self, forward: f64, right: f64) -> [f64; 2] {
        let (f, r) = self.axes();
        [
            self.position[0] + forward * f[0] + right * r[0],
            self.position[1] + forward * f[1] + right * r[1],
        ]
    }
}

/// One navdata reading, as the pilot has it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reading {
    /// Body velocity forward and right, m/s.
    pub velocity: [f64; 2],
    /// Heading, degrees.
    pub heading_deg: f64,
    /// Altitude, metres.
    pub altitude: f64,
    /// Pitch and roll.
    pub attitude: Attitude,
}

/// The integrator.
#[derive(Clone, Debug, Default)]
pub struct DeadReckoning {
    last: Option<(OdoPose, [f64; 2])>,
    history: VecDeque<OdoPose>,
}

impl DeadReckoning {
    /// Takes a reading at `time`: the position advances by the previous
    /// reading's velocity over the time since it (at most 0.2 s).
    pub fn update(&mut self, time: f64, reading: Reading) {
        let position = match self.last {
            Some((pose, velocity)) => {
                let dt = (time - pose.time).clamp(0.0, MAX_STEP);
                let (f, r) = pose.axes();
                [
                    pose.position[0] + dt * (velocity[0] * f[0] + velocity[1] * r[0]),
                    pose.position[1] + dt * (velocity[0] * f[1] + velocity[1] * r[1]),
                ]
            }
            None => [0.0; 2],
        };
        let pose = OdoPose {
            time,
            position,
            heading_deg: reading.heading_deg,
            altitude: reading.altitude,
            attitude: reading.attitude,
        };
        self.last = Some((pose, reading.velocity));
        self.history.push_back(pose);
        while self
            .history
            .front()
            .is_some_and(|p| time - p.time > HISTORY)
        {
            self.history.pop_front();
        }
    }

    /// The newest pose.
    pub fn pose(&self) -> Option<OdoPose> {
        self.last.map(|(p, _)| p)
    }

    /// The kept pose nearest in time to `time` (None before any reading).
    pub fn pose_at(&self, time: f64) -> Option<OdoPose> {
        self.history
            .iter()
            .min_by(|a, b| (a.time - time).abs().total_cmp(&(b.time - time).abs()))
            .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(velocity: [f64; 2], heading_deg: f64) -> Reading {
        Reading {
            velocity,
            heading_deg,
            altitude: 0.8,
            ..Default::default()
        }
    }

    #[test]
    fn velocities_integrate_along_the_heading() {
        let mut d = DeadReckoning::default();
        // 1 m/s forward heading east, then 0.5 m/s right heading north: each
        // step flies the previous reading's velocity, so 1.1 m east and
        // then 0.5 m more (right of north is east).
        for k in 0..=10 {
            d.update(k as f64 * 0.1, reading([1.0, 0.0], 90.0));
        }
        for k in 11..=20 {
            d.update(k as f64 * 0.1, reading([0.0, 0.5], 0.0));
        }
        d.update(2.1, reading([0.0, 0.0], 0.0));
        let p = d.pose().unwrap().position;
        assert!((p[0] - 1.6).abs() < 1e-9 && p[1].abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn a_gap_in_navdata_is_not_flown_through_and_old_poses_are_dropped() {
        let mut d = DeadReckoning::default();
        d.update(0.0, reading([1.0, 0.0], 0.0));
        d.update(5.0, reading([1.0, 0.0], 0.0));
        assert!((d.pose().unwrap().position[1] - MAX_STEP).abs() < 1e-9);
        assert_eq!(d.pose_at(0.0).unwrap().time, 5.0, "older than the history");
        d.update(5.1, reading([1.0, 0.0], 0.0));
        assert_eq!(d.pose_at(5.04).unwrap().time, 5.0);
        assert_eq!(d.pose_at(9.0).unwrap().time, 5.1);
        let p = d.pose().unwrap();
        let ahead = p.to_world(1.0, 0.5);
        assert!((ahead[0] - 0.5).abs() < 1e-9 && (ahead[1] - p.position[1] - 1.0).abs() < 1e-9);
    }
}
