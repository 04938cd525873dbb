//! The pilot's map-and-planner steering (`planner = "vfh"`): navdata feeds
//! the dead reckoning, each front result's floor profile becomes a scan
//! laid into the local map at the pose where its frame was captured, and
//! each tick the planner's heading and speed become a stick
//! (docs/SPEC.md, "Avoidance").

use super::steer::{Motion, Steering, Stick};
use crate::avoid::picture::{beside, draw_map};
use crate::avoid::{DeadReckoning, EvidenceGrid, Plan, Planner, PlannerParams, Reading, Scan};
use crate::camera::FRONT;
use crate::nav::Decision;

/// Speed margin over the plan's at which the drone hovers to brake
/// (the hover brake is the strongest), m/s.
const BRAKE_OVER: f64 = 0.25;

/// The nearest visible floor before any scan, metres (the front camera's
/// at 0.8 m).
const NEAR: f64 = 1.9;

/// The planner's steering state.
#[derive(Clone, Debug)]
pub struct Avoidance {
    odometry: DeadReckoning,
    map: EvidenceGrid,
    planner: Planner,
    scan: Option<(Scan, f64)>,
    plan: Option<Plan>,
    last_tick: Option<f64>,
}

/// What one tick of the planner gives the pilot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steer {
    /// The stick (None: hover, to brake).
    pub stick: Option<Stick>,
    /// The plan read as a column decision, for the log and the tables.
    pub decision: Decision,
}

impl Avoidance {
    /// A planner with `params`.
    pub fn new(params: PlannerParams) -> Avoidance {
        Avoidance {
            odometry: DeadReckoning::default(),
            map: EvidenceGrid::new(),
            planner: Planner::new(params),
            scan: None,
            plan: None,
            last_tick: None,
        }
    }

    /// Flying again after a pause (a refresh of the bottom reference):
    /// the target is dropped, the map kept (the obstacles are where they
    /// were, and dead reckoning ran on through the pause).
    pub fn resume(&mut self) {
        self.planner.reset();
        self.plan = None;
    }

    /// Takes navdata's motion at `now`.
    pub fn on_navdata(&mut self, now: f64, motion: &Motion) {
        self.odometry.update(
            now,
            Reading {
                velocity: motion.velocity,
                heading_deg: motion.heading_deg,
                altitude: motion.altitude,
                attitude: motion.attitude,
            },
        );
    }

    /// Takes a front frame's floor profile, captured at `captured`.
    pub fn on_profile(&mut self, profile: &crate::avoid::FloorProfile, captured: f64) {
        let Some(pose) = self.odometry.pose_at(captured) else {
            return;
        };
        let scan = Scan::of(profile, &FRONT, pose.attitude, pose.altitude.max(0.05));
        self.map.insert(&scan, &pose);
        self.scan = Some((scan, captured));
    }

    /// The drone pushed forward without moving: something it did not see
    /// is right ahead. Its hull's width 0.3 to 0.6 m ahead becomes obstacle
    /// in the map, so the planner turns away from it after the escape.
    pub fn bumped(&mut self) {
        let Some(pose) = self.odometry.pose() else {
            return;
        };
        for f in 0..=6 {
            for r in -7..=7 {
                let p = pose.to_world(0.3 + 0.05 * f as f64, 0.05 * r as f64);
                self.map.mark_obstacle(p);
            }
        }
        self.planner.reset();
    }

    /// The newest dead-reckoned pose.
    pub fn pose(&self) -> Option<crate::avoid::OdoPose> {
        self.odometry.pose()
    }

    /// The newest scan and its frame's capture time.
    pub fn scan_at(&self) -> Option<(&Scan, f64)> {
        self.scan.as_ref().map(|(s, t)| (s, *t))
    }

    /// The newest plan.
    pub fn plan(&self) -> Option<Plan> {
        self.plan
    }

    /// The map around the drone with the newest scan and the planner's
    /// heading, `side` pixels square (None before any navdata).
    pub fn picture(&self, side: u32) -> Option<image::RgbImage> {
        let pose = self.odometry.pose()?;
        let scan = self.scan.as_ref().map(|(s, _)| s);
        Some(draw_map(&self.map, scan, self.plan, &pose, side))
    }

    /// `frame` with the map picture beside it, as tall as the frame.
    pub fn beside(&self, frame: &image::RgbImage) -> image::RgbImage {
        match self.picture(frame.height()) {
            Some(map) => beside(frame, &map),
            None => frame.clone(),
        }
    }

    /// The steering of one tick at `now` (None before any navdata).
    pub fn tick(&mut self, now: f64, motion: &Motion, steering: &Steering) -> Option<Steer> {
        let columns = steering.columns();
        let pose = self.odometry.pose()?;
        let dt = self.last_tick.map_or(0.0, |t| (now - t).clamp(0.0, 0.2));
        self.last_tick = Some(now);
        self.map.decay(now);
        self.planner.visits.add(pose.position, dt);
        let near = self.scan.as_ref().map_or(NEAR, |(s, _)| {
            let mut near: Vec<f64> = s.rays.iter().map(|r| r.near).collect();
            near.sort_by(f64::total_cmp);
            near.get(near.len() / 2).copied().unwrap_or(NEAR)
        });
        let plan = self.planner.plan(&self.map, &pose, near.min(4.0));
        self.plan = Some(plan);
        let decision = decision_of(&plan, pose.heading_deg, columns);
        let forward = motion.velocity[0];
        if forward > plan.speed + BRAKE_OVER {
            return Some(Steer {
                stick: None,
                decision,
            });
        }
        let p = &self.planner.params;
        let pitch = plan.speed / p.speed_per_stick + p.speed_gain * (plan.speed - forward);
        let gaz = steering.gaz(motion);
        let stick = Stick {
            roll: steering.damp_roll(motion),
            pitch: (-pitch).clamp(-0.6, 0.3) as f32,
            gaz,
            yaw: plan.yaw as f32,
        };
        Some(Steer {
            stick: Some(stick),
            decision,
        })
    }
}

/// A plan as the columns rule would name it: stop when nothing is free,
/// the middle column within 10 degrees of the heading, else the side.
pub fn decision_of(plan: &Plan, heading_deg: f64, columns: u32) -> Decision {
    let Some(t) = plan.target_deg else {
        return Decision::Stop;
    };
    let columns = columns.max(1);
    let error = crate::avoid::planner::heading_diff(t, heading_deg);
    match error {
        e if e.abs() <= 10.0 => Decision::Column(columns / 2),
        e if e < 0.0 => Decision::Column(0),
        _ => Decision::Column(columns - 1),
    }
}
