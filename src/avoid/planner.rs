//! The planner: each tick, a heading and a speed from the local map
//! (docs/SPEC.md, "The planner"). A polar histogram in the manner of
//! VFH+ (Ulrich & Borenstein 1998): for each of 72 directions, the
//! distance the drone's disc (its half-diagonal plus a margin) travels
//! before it touches an obstacle cell of the map. Among the directions
//! seen free far enough to be worth flying, it keeps the one that costs
//! least: turning away from the present target and heading, a short free
//! range, and floor already flown over (the exploring objective). The
//! speed is the most from which the drone still stops before the nearest
//! obstacle ahead, counting the frame-to-command latency.

use super::grid::{EvidenceGrid, Rolling};
use super::odometry::OdoPose;
use crate::params::check_range;
use serde::{Deserialize, Serialize};

/// Directions of the histogram.
pub const SECTORS: usize = 72;

/// The planner's constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerParams {
    /// Flight height, metres (over `steer.height` while this planner
    /// flies): under desk and table tops (0.72 m and up), over seats and
    /// low clutter, with the near floor 1.4 m ahead in view.
    pub height: f64,
    /// The drone's radius for clearance, metres: its half-diagonal
    /// (0.37 m for the 517 mm hull) plus a margin.
    pub radius: f64,
    /// Fastest forward speed, m/s.
    pub max_speed: f64,
    /// Clearance a direction needs to be flown into, metres.
    pub go: f64,
    /// Distance kept from an obstacle after stopping, metres.
    pub stop_margin: f64,
    /// Seconds from a hover command to standstill per m/s (the hover
    /// brake's time constant: 0.35 s in the flight model).
    pub brake_time: f64,
    /// Seconds from capture to command (the frame's age when it steers).
    pub latency: f64,
    /// Heading error, degrees, beyond which the drone turns in place.
    pub turn_in_place: f64,
    /// Yaw command per 45 degrees of heading error (clamped at 1).
    pub yaw_gain: f64,
    /// Yaw command while searching in place.
    pub search: f64,
    /// Weight of turning away from the present target.
    pub w_target: f64,
    /// Weight of turning away from the heading.
    pub w_heading: f64,
    /// Weight of a short free range.
    pub w_range: f64,
    /// Weight of floor already flown over.
    pub w_visited: f64,
    /// Cost a new target must save to replace the present one.
    pub hysteresis: f64,
    /// Steady forward speed per unit of pitch command, m/s (g·tilt_max /
    /// drag ≈ 2.9 in the flight model).
    pub speed_per_stick: f64,
    /// Extra pitch command per m/s of speed short of the plan's.
    pub speed_gain: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            height: 0.6,
            radius: 0.5,
            max_speed: 0.8,
            go: 1.0,
            stop_margin: 0.35,
            brake_time: 0.35,
            latency: 0.3,
            turn_in_place: 35.0,
            yaw_gain: 0.8,
            search: 0.5,
            w_target: 1.0,
            w_heading: 0.5,
            w_range: 1.2,
            w_visited: 0.6,
            hysteresis: 0.15,
            speed_per_stick: 2.9,
            speed_gain: 0.3,
        }
    }
}

impl PlannerParams {
    /// Checks every field's range, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        let within =
            |name: &str, v: f64, lo: f64, hi: f64| check_range(&format!("vfh.{name}"), v, lo, hi);
        within("height", self.height, 0.3, 2.5)?;
        within("radius", self.radius, 0.2, 2.0)?;
        within("max_speed", self.max_speed, 0.05, 3.0)?;
        within("go", self.go, 0.2, 6.0)?;
        within("stop_margin", self.stop_margin, 0.0, 2.0)?;
        within("brake_time", self.brake_time, 0.0, 5.0)?;
        within("latency", self.latency, 0.0, 2.0)?;
        within("turn_in_place", self.turn_in_place, 1.0, 180.0)?;
        within("yaw_gain", self.yaw_gain, 0.0, 4.0)?;
        within("search", self.search, 0.0, 1.0)?;
        within("speed_per_stick", self.speed_per_stick, 0.1, 20.0)?;
        within("speed_gain", self.speed_gain, 0.0, 5.0)?;
        for (n, v) in [
            ("w_target", self.w_target),
            ("w_heading", self.w_heading),
            ("w_range", self.w_range),
            ("w_visited", self.w_visited),
            ("hysteresis", self.hysteresis),
        ] {
            within(n, v, 0.0, 10.0)?;
        }
        Ok(())
    }

    /// The fastest speed from which the drone stops `clearance` metres
    /// ahead with `stop_margin` to spare, counting the latency.
    pub fn safe_speed(&self, clearance: f64) -> f64 {
        let room = (clearance - self.stop_margin).max(0.0);
        (room / (self.brake_time + self.latency).max(1e-3)).min(self.max_speed)
    }
}

/// What the planner chose for one tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// Heading to fly, degrees clockwise from north in the odometry frame
    /// (None: nothing is free; stop and search).
    pub target_deg: Option<f64>,
    /// Forward speed, m/s (0: turn in place or stop).
    pub speed: f64,
    /// Yaw command, −1..=1 (right positive).
    pub yaw: f64,
    /// Clearance along the present heading, metres.
    pub clearance: f64,
}

/// The signed difference `a − b` of two headings, degrees in −180..180.
pub fn heading_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// The distance the disc of `radius` at `from` travels along unit
/// direction `u` before it touches any of `points` (capped at `max`).
pub fn clearance(from: [f64; 2], u: [f64; 2], points: &[[f64; 2]], radius: f64, max: f64) -> f64 {
    let mut best = max;
    let r2 = radius * radius;
    for q in points {
        let p = [q[0] - from[0], q[1] - from[1]];
        let along = p[0] * u[0] + p[1] * u[1];
        let d2 = p[0] * p[0] + p[1] * p[1];
        if d2 <= r2 {
            return 0.0; // already touching
        }
        let off2 = d2 - along * along;
        if along <= 0.0 || off2 > r2 {
            continue;
        }
        best = best.min(along - (r2 - off2).sqrt());
    }
    best.max(0.0)
}

/// Where the drone has been, in 0.5 m cells (seconds spent, capped).
#[derive(Clone, Debug)]
pub struct Visits {
    grid: Rolling<u16>,
}

impl Default for Visits {
    fn default() -> Self {
        Visits {
            grid: Rolling::new(0.5, 64),
        }
    }
}

impl Visits {
    /// Counts `dt` seconds spent at `p`.
    pub fn add(&mut self, p: [f64; 2], dt: f64) {
        self.grid.follow(p);
        let k = self.grid.cell_of(p);
        let ticks = (dt * 100.0).round() as u16;
        self.grid.update(k, |v| v.saturating_add(ticks).min(3000));
    }

    /// 0..1: how much of the floor 1 to 3 m along `heading_deg` from `p`
    /// has been flown over (30 s in a cell counts as fully).
    pub fn along(&self, p: [f64; 2], heading_deg: f64) -> f64 {
        let (s, c) = heading_deg.to_radians().sin_cos();
        let total: f64 = [1.0, 2.0, 3.0]
            .iter()
            .map(|d| {
                self.grid
                    .get(self.grid.cell_of([p[0] + d * s, p[1] + d * c])) as f64
                    / 3000.0
            })
            .sum();
        total / 3.0
    }
}

/// The planner's state between ticks.
#[derive(Clone, Debug)]
pub struct Planner {
    /// Its constants.
    pub params: PlannerParams,
    target: Option<f64>,
    last_turn: f64,
    searching: bool,
    /// Where the drone has been.
    pub visits: Visits,
}

impl Default for Planner {
    fn default() -> Self {
        Planner::new(PlannerParams::default())
    }
}

/// Farthest clearance the histogram looks, metres.
const LOOK: f64 = 4.0;

impl Planner {
    /// A planner with `params`.
    pub fn new(params: PlannerParams) -> Planner {
        Planner {
            params,
            target: None,
            last_turn: 1.0,
            searching: false,
            visits: Visits::default(),
        }
    }

    /// Forgets the target (after a pause).
    pub fn reset(&mut self) {
        self.target = None;
        self.searching = false;
    }

    /// The obstacle cells the histogram and the clearance ahead consider.
    fn obstacles(&self, map: &EvidenceGrid, pose: &OdoPose) -> Vec<[f64; 2]> {
        map.obstacles_near(pose.position, LOOK + self.params.radius)
    }

    /// The clearance of every sector from `pose` among `obstacles`
    /// (sector k points k·5 degrees clockwise from north).
    pub fn histogram(&self, obstacles: &[[f64; 2]], pose: &OdoPose) -> [f64; SECTORS] {
        std::array::from_fn(|k| {
            let a = (k as f64 * 360.0 / SECTORS as f64).to_radians();
            clearance(
                pose.position,
                [a.sin(), a.cos()],
                obstacles,
                self.params.radius,
                LOOK,
            )
        })
    }

    /// The plan for this tick from `map` at `pose`, where the camera's
    /// nearest visible floor is `near` metres ahead: a direction is a
    /// candidate only if the map has observed half of the floor from
    /// there to 1.5 m further.
    pub fn plan(&mut self, map: &EvidenceGrid, pose: &OdoPose, near: f64) -> Plan {
        let p = self.params.clone();
        let obstacles = self.obstacles(map, pose);
        let hist = self.histogram(&obstacles, pose);
        let step = 360.0 / SECTORS as f64;
        let sector_of = |deg: f64| ((deg.rem_euclid(360.0) / step).round() as usize) % SECTORS;
        let cost = |deg: f64, target: Option<f64>| {
            let free = hist[sector_of(deg)];
            let t = target.map_or(0.0, |t| heading_diff(deg, t).abs() / 180.0);
            p.w_target * t
                + p.w_heading * heading_diff(deg, pose.heading_deg).abs() / 180.0
                + p.w_range * (1.0 - free.min(LOOK) / LOOK)
                + p.w_visited * self.visits.along(pose.position, deg)
        };
        let candidate = |deg: f64| {
            hist[sector_of(deg)] >= p.go && map.observed(pose.position, deg, near, near + 1.5)
        };
        let best = (0..SECTORS)
            .map(|k| k as f64 * step)
            .filter(|&d| candidate(d))
            .map(|d| (d, cost(d, self.target)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        self.target = match (self.target, best) {
            (_, None) => None,
            (Some(t), Some((_, c))) if candidate(t) && cost(t, Some(t)) <= c + p.hysteresis => {
                Some(t)
            }
            (_, Some((d, _))) => Some(d),
        };
        let ahead = {
            let a = pose.heading_deg.to_radians();
            clearance(
                pose.position,
                [a.sin(), a.cos()],
                &obstacles,
                p.radius,
                LOOK,
            )
        };
        let Some(target) = self.target else {
            if !self.searching {
                // Search towards the side with more clearance, else the way it last turned.
                let side = |sign: f64| -> f64 {
                    (1..=12)
                        .map(|k| hist[sector_of(pose.heading_deg + sign * k as f64 * step)])
                        .sum()
                };
                let (right, left) = (side(1.0), side(-1.0));
                if (right - left).abs() > 0.5 {
                    self.last_turn = (right - left).signum();
                }
                self.searching = true;
            }
            return Plan {
                target_deg: None,
                speed: 0.0,
                yaw: p.search * self.last_turn,
                clearance: ahead,
            };
        };
        self.searching = false;
        let error = heading_diff(target, pose.heading_deg);
        if error.abs() > 1.0 {
            self.last_turn = error.signum();
        }
        let yaw = (p.yaw_gain * error / 45.0).clamp(-1.0, 1.0);
        let along = (1.0 - error.abs() / p.turn_in_place).max(0.0);
        Plan {
            target_deg: Some(target),
            speed: p.safe_speed(ahead) * along,
            yaw,
            clearance: ahead,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::scan::{Ray, Scan};
    use super::*;

    fn pose(heading_deg: f64) -> OdoPose {
        OdoPose {
            heading_deg,
            altitude: 0.8,
            ..Default::default()
        }
    }

    /// A scan over the front camera's field of view with `range(bearing)`.
    fn scan(range: impl Fn(f64) -> (f64, bool)) -> Scan {
        let rays = (-32..=32)
            .map(|k| {
                let bearing = k as f64 * 0.02;
                let (range, open) = range(bearing);
                Ray {
                    bearing,
                    range,
                    near: 0.5,
                    open,
                    confidence: 1.0,
                }
            })
            .collect();
        Scan { rays }
    }

    #[test]
    fn clearance_is_where_the_disc_first_touches() {
        let pts = [[0.3, 3.0], [5.0, 0.0]];
        let c = clearance([0.0, 0.0], [0.0, 1.0], &pts, 0.5, 6.0);
        assert!((c - (3.0 - 0.4)).abs() < 1e-9, "{c}");
        assert_eq!(clearance([0.0, 0.0], [0.0, -1.0], &pts, 0.5, 6.0), 6.0);
        assert_eq!(clearance([0.0, 2.8], [1.0, 0.0], &pts, 0.5, 6.0), 0.0);
    }

    #[test]
    fn the_speed_stops_the_drone_short_of_the_obstacle() {
        let p = PlannerParams::default();
        assert_eq!(p.safe_speed(0.2), 0.0);
        let v = p.safe_speed(0.6);
        // Latency then the brake: v·(latency + brake_time) ends the margin short.
        assert!((v * (p.latency + p.brake_time) + p.stop_margin - 0.6).abs() < 1e-9);
        assert_eq!(p.safe_speed(10.0), p.max_speed);
    }

    #[test]
    fn an_open_way_is_flown_at_speed_and_a_wall_ahead_turns_it_to_the_free_side() {
        let mut map = EvidenceGrid::new();
        map.insert(&scan(|_| (5.0, true)), &pose(0.0));
        let mut planner = Planner::default();
        let plan = planner.plan(&map, &pose(0.0), 1.0);
        assert!(
            plan.target_deg
                .is_some_and(|t| heading_diff(t, 0.0).abs() <= 10.0),
            "{plan:?}"
        );
        assert!(plan.speed > 0.5, "{plan:?}");
        // A wall 1.2 m ahead on the left half; the right is open.
        let mut map = EvidenceGrid::new();
        for _ in 0..3 {
            map.insert(
                &scan(|b| if b <= 0.0 { (1.2, false) } else { (5.0, true) }),
                &pose(0.0),
            );
        }
        let mut planner = Planner::default();
        let plan = planner.plan(&map, &pose(0.0), 1.0);
        let t = plan.target_deg.expect("the right is free");
        assert!(heading_diff(t, 0.0) > 15.0, "{plan:?}");
        assert!(plan.yaw > 0.0 && plan.speed < 0.3, "{plan:?}");
    }

    #[test]
    fn the_speed_falls_as_a_wall_ahead_comes_closer() {
        let p = PlannerParams::default();
        let mut speeds = Vec::new();
        for d in [4.0, 2.5, 1.6, 1.2] {
            let mut map = EvidenceGrid::new();
            for _ in 0..3 {
                map.insert(&scan(|_| (d, false)), &pose(0.0));
            }
            let plan = Planner::default().plan(&map, &pose(0.0), 0.5);
            assert!(plan.clearance <= d - p.radius + 0.1, "{d}: {plan:?}");
            assert!(
                plan.speed <= p.safe_speed(plan.clearance) + 1e-9,
                "{d}: {plan:?}"
            );
            speeds.push(plan.speed);
        }
        assert!(
            speeds.windows(2).all(|w| w[1] <= w[0]) && speeds[3] < speeds[0],
            "{speeds:?}"
        );
        assert_eq!(speeds[3], 0.0, "a wall 1.2 m ahead leaves no way forward");
    }

    #[test]
    fn nothing_free_stops_and_searches_and_a_kept_target_does_not_dither() {
        let mut map = EvidenceGrid::new();
        for _ in 0..3 {
            map.insert(&scan(|_| (1.0, false)), &pose(0.0));
        }
        let mut planner = Planner::default();
        let plan = planner.plan(&map, &pose(0.0), 1.0);
        assert_eq!((plan.target_deg, plan.speed), (None, 0.0));
        assert!(plan.yaw != 0.0);
        // Two equal ways: once one is chosen, small changes keep it.
        let mut map = EvidenceGrid::new();
        map.insert(
            &scan(|b| {
                if b.abs() < 0.05 {
                    (2.0, false)
                } else {
                    (5.0, true)
                }
            }),
            &pose(0.0),
        );
        let mut planner = Planner::default();
        let first = planner.plan(&map, &pose(0.0), 1.0).target_deg.unwrap();
        for h in [-3.0, 2.0, -1.0, 3.0] {
            assert_eq!(planner.plan(&map, &pose(h), 1.0).target_deg, Some(first));
        }
    }
}
