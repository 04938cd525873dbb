//! A ranged free-space scan, like a laser's: per bearing, the distance
//! along the floor to the first obstacle, from a mask's floor profile and
//! the camera's height and attitude (docs/SPEC.md, "The free-space scan").

use super::profile::{bin_centre, FloorProfile, BINS};
use crate::camera::{Attitude, Intrinsics};
use serde::Serialize;

/// Farthest range a scan reports, metres: beyond it a pixel spans too
/// much floor to range anything.
pub const MAX_RANGE: f64 = 6.0;

/// One bearing of a scan.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Ray {
    /// Bearing from the body's forward axis, radians, right positive.
    pub bearing: f64,
    /// Distance along the floor to the obstacle, metres (or to where the
    /// view ends when `open`).
    pub range: f64,
    /// Nearest floor the camera sees along this bearing, metres: nothing
    /// closer is observed.
    pub near: f64,
    /// No obstacle was seen: free up to `range`, unknown beyond.
    pub open: bool,
    /// The bin's confidence, 0..1 (share of its columns with floor at the bottom).
    pub confidence: f64,
}

/// A scan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scan {
    /// Left to right.
    pub rays: Vec<Ray>,
}

/// Where the ray through image point (x, y) meets the floor, in the
/// level body frame (right, forward), metres; None when it does not go down.
fn floor_point(
    camera: &Intrinsics,
    size: (u32, u32),
    attitude: Attitude,
    height: f64,
    (x, y): (f64, f64),
) -> Option<(f64, f64)> {
    let d = camera.ray(size, &crate::camera::BodyAxes::new(0.0, attitude), x, y);
    if d[2] >= -1e-9 {
        return None;
    }
    let t = height / -d[2];
    // With yaw 0 the body's forward axis is +y and its right +x.
    Some((d[0] * t, d[1] * t))
}

impl Scan {
    /// The scan of `profile` seen by `camera` at `height` metres above the
    /// floor with `attitude`. No floor counts above the horizon: a foot
    /// there (a wall read as floor) is the end of the view, not an obstacle.
    pub fn of(
        profile: &FloorProfile,
        camera: &Intrinsics,
        attitude: Attitude,
        height: f64,
    ) -> Scan {
        let size = profile.size;
        let h = size.1 as f64;
        let mut rays = Vec::with_capacity(BINS);
        for i in 0..BINS {
            let x = bin_centre(i, size.0);
            let near_point = floor_point(camera, size, attitude, height, (x, h));
            let Some((nx, ny)) = near_point else {
                continue; // the whole column looks up: nothing to range
            };
            let near = nx.hypot(ny);
            let foot = profile.foot[i] as f64;
            let confidence = profile.floor[i] as f64;
            let bearing = nx.atan2(ny);
            if foot >= h {
                // No floor at the bottom: blocked at the nearest floor seen.
                rays.push(Ray {
                    bearing,
                    range: near,
                    near,
                    open: false,
                    confidence,
                });
                continue;
            }
            let ray = match floor_point(camera, size, attitude, height, (x, foot)) {
                Some((fx, fy)) if fx.hypot(fy) < MAX_RANGE => {
                    let open = foot <= 0.0;
                    Ray {
                        bearing: fx.atan2(fy),
                        range: fx.hypot(fy),
                        near,
                        open,
                        confidence,
                    }
                }
                _ => Ray {
                    bearing,
                    range: MAX_RANGE,
                    near,
                    open: true,
                    confidence,
                },
            };
            rays.push(ray);
        }
        Scan { rays }
    }

    /// The shortest closed range within `half_width` radians of straight ahead.
    pub fn nearest_ahead(&self, half_width: f64) -> Option<f64> {
        self.rays
            .iter()
            .filter(|r| !r.open && r.bearing.abs() <= half_width)
            .map(|r| r.range)
            .min_by(f64::total_cmp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::FRONT;

    fn profile(size: (u32, u32), foot: f32) -> FloorProfile {
        FloorProfile {
            size,
            foot: [foot; BINS],
            floor: [1.0; BINS],
        }
    }

    #[test]
    fn a_level_camera_ranges_a_foot_by_height_over_the_tangent_of_its_depression() {
        let size = (320, 180);
        let f = FRONT.focal_px(320);
        let s = Scan::of(&profile(size, 130.0), &FRONT, Attitude::default(), 0.8);
        assert_eq!(s.rays.len(), BINS);
        let mid = &s.rays[BINS / 2];
        // Depression of row 130 at the centre: atan((130 - 90) / f).
        let want = 0.8 * f / 40.0;
        assert!(
            (mid.range - want).abs() < 0.02 * want,
            "{} vs {want}",
            mid.range
        );
        assert!(!mid.open && mid.bearing.abs() < 0.02);
        let near = 0.8 * f / 90.0;
        assert!((mid.near - near).abs() < 0.01, "{}", mid.near);
        // Bearings run left to right across the field of view.
        let (l, r) = (s.rays[0].bearing, s.rays[BINS - 1].bearing);
        assert!(l < -0.55 && r > 0.55 && l.abs() < 0.66, "{l} {r}");
    }

    #[test]
    fn no_floor_at_the_bottom_blocks_at_the_nearest_floor_seen() {
        let s = Scan::of(
            &profile((320, 180), 180.0),
            &FRONT,
            Attitude::default(),
            0.8,
        );
        assert!(s.rays.iter().all(|r| !r.open && r.range == r.near));
        let ahead = s.nearest_ahead(0.1).unwrap();
        assert!(
            (ahead - 0.8 * FRONT.focal_px(320) / 90.0).abs() < 0.02,
            "{ahead}"
        );
    }

    #[test]
    fn floor_up_to_the_horizon_is_open_and_above_it_never_an_obstacle() {
        let level = Attitude::default();
        for foot in [90.0, 60.0, 0.0] {
            let s = Scan::of(&profile((320, 180), foot), &FRONT, level, 0.8);
            assert!(
                s.rays.iter().all(|r| r.open && r.range == MAX_RANGE),
                "{foot}"
            );
            assert_eq!(s.nearest_ahead(1.0), None);
        }
        // Row 100 is 10 rows under the level horizon: beyond the largest
        // range. Nose down 12 degrees the horizon rises 44 rows at 320x180,
        // and the same row ranges the floor about 3 m ahead.
        let far = Scan::of(&profile((320, 180), 100.0), &FRONT, level, 0.8);
        assert!(far.rays.iter().all(|r| r.open && r.range == MAX_RANGE));
        let down = Attitude {
            pitch: -0.21,
            roll: 0.0,
        };
        let s = Scan::of(&profile((320, 180), 100.0), &FRONT, down, 0.8);
        let ahead = s.nearest_ahead(0.1).unwrap();
        assert!(
            s.rays.iter().all(|r| !r.open) && (2.5..3.6).contains(&ahead),
            "{ahead}"
        );
    }
}
