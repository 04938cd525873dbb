//! The AR.Drone 2's cameras as pinhole models fixed to the body: one type
//! that the renderer casts rays with and that the station reads the image
//! with, so both agree on where a pixel looks.
//!
//! Frames: the body's axes are forward, right and up (level when pitch
//! and roll are zero). A pixel (x, y) of a w x h image, measured from the
//! top-left corner with pixel centres at +0.5, looks along
//! `forward + a·right − b·up` with a = (x − w/2)/f, b = (y − h/2)/f and
//! f = (w/2) / tan(hfov/2) pixels (square pixels, principal point at the
//! centre). The attitude turns that body frame: first the pitch about the
//! right axis (negative: nose down, as the AR.Drone's navdata theta and
//! the emulator's model have it), then the roll about the pitched forward
//! axis (positive: right side down). docs/SPEC.md, "The cameras", gives
//! the formulas and the sources of the fields of view.

/// A 3-D vector in the world frame (x east, y north, z up).
pub type Vec3 = [f64; 3];

/// A camera's intrinsics: a pinhole with square pixels and the principal
/// point at the image centre, by its horizontal field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Horizontal field of view, degrees (0 to 180 exclusive).
    pub hfov_deg: f64,
}

/// The front camera: 75 degrees across, the thesis's effective field of
/// view of the AR.Drone 2's front camera in its 640x360 stream (the lens
/// is sold as 92 degrees diagonal; the stream is a crop of it).
pub const FRONT: Intrinsics = Intrinsics { hfov_deg: 75.0 };

/// The bottom camera: 45 degrees across its 320x240 sensor (the stream
/// is resized from it).
pub const BOTTOM: Intrinsics = Intrinsics { hfov_deg: 45.0 };

/// The bottom camera's sensor size; its stream is resized from it.
pub const BOTTOM_SENSOR: (u32, u32) = (320, 240);

/// The body's attitude: pitch and roll, radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Attitude {
    /// Pitch, radians; negative is nose down (flying forward).
    pub pitch: f64,
    /// Roll, radians; positive is right side down (flying right).
    pub roll: f64,
}

/// The body's axes in the world: forward, right and up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyAxes {
    /// Where the nose points.
    pub forward: Vec3,
    /// The body's right.
    pub right: Vec3,
    /// The body's up.
    pub up: Vec3,
}

impl BodyAxes {
    /// The axes of a body heading `yaw_deg` (0 along +y, 90 along +x) at
    /// `attitude`. At zero pitch and roll the arithmetic leaves the level
    /// axes exactly as they are (cos 0 = 1, sin 0 = 0), so a level camera
    /// renders the same bytes as before the attitude existed.
    pub fn new(yaw_deg: f64, attitude: Attitude) -> BodyAxes {
        let a = yaw_deg.to_radians();
        let (f, r, u) = (
            [a.sin(), a.cos(), 0.0],
            [a.cos(), -a.sin(), 0.0],
            [0.0, 0.0, 1.0],
        );
        let (sp, cp) = attitude.pitch.sin_cos();
        // Pitch about the right axis: negative pitch tips the nose down.
        let f1 = [0, 1, 2].map(|i| f[i] * cp + u[i] * sp);
        let u1 = [0, 1, 2].map(|i| u[i] * cp - f[i] * sp);
        // Roll about the pitched forward axis: positive tips the right side down.
        let (sr, cr) = attitude.roll.sin_cos();
        let r2 = [0, 1, 2].map(|i| r[i] * cr - u1[i] * sr);
        let u2 = [0, 1, 2].map(|i| u1[i] * cr + r[i] * sr);
        BodyAxes {
            forward: f1,
            right: r2,
            up: u2,
        }
    }
}

impl Intrinsics {
    /// The focal length, pixels, of an image `width` pixels across.
    pub fn focal_px(&self, width: u32) -> f64 {
        width as f64 / 2.0 / (self.hfov_deg / 2.0).to_radians().tan()
    }

    /// The vertical field of view, degrees, of a `width` x `height` image.
    pub fn vfov_deg(&self, (width, height): (u32, u32)) -> f64 {
        2.0 * (height as f64 / 2.0 / self.focal_px(width))
            .atan()
            .to_degrees()
    }

    /// The image-plane offsets (a, b) of image point (x, y): right and
    /// down, in units of the focal length.
    pub fn plane(&self, (width, height): (u32, u32), x: f64, y: f64) -> (f64, f64) {
        let f = self.focal_px(width);
        ((x - width as f64 / 2.0) / f, (y - height as f64 / 2.0) / f)
    }

    /// The world direction (not unit) that image point (x, y) looks along
    /// for a camera looking along the body's forward axis.
    pub fn ray(&self, size: (u32, u32), axes: &BodyAxes, x: f64, y: f64) -> Vec3 {
        let (a, b) = self.plane(size, x, y);
        let (f, r, u) = (axes.forward, axes.right, axes.up);
        [
            f[0] + a * r[0] - b * u[0],
            f[1] + a * r[1] - b * u[1],
            f[2] + a * r[2] - b * u[2],
        ]
    }

    /// The image row (fractional, from the top edge) where the horizon
    /// crosses column `x`: the row whose ray there is level. None when the
    /// horizon does not cross that column (a roll of 90 degrees or more).
    /// Rows above it look up; nothing there can be floor.
    pub fn horizon_row(&self, size: (u32, u32), attitude: Attitude, x: f64) -> Option<f64> {
        // The ray's height component, f_z + a·r_z − b·u_z, is zero at the horizon.
        let axes = BodyAxes::new(0.0, attitude);
        let f = self.focal_px(size.0);
        let (a, _) = self.plane(size, x, 0.0);
        let uz = axes.up[2];
        if uz.abs() < 1e-9 {
            return None;
        }
        let b = (axes.forward[2] + a * axes.right[2]) / uz;
        Some(size.1 as f64 / 2.0 + b * f)
    }

    /// Where world point `point` appears in the image of a camera at `eye`
    /// with body axes `axes`: (x, y) in pixels from the top-left corner
    /// (possibly outside the image), None when it is behind the camera.
    pub fn project(
        &self,
        size: (u32, u32),
        axes: &BodyAxes,
        eye: Vec3,
        point: Vec3,
    ) -> Option<(f64, f64)> {
        let d = [0, 1, 2].map(|i| point[i] - eye[i]);
        let along = |v: Vec3| d[0] * v[0] + d[1] * v[1] + d[2] * v[2];
        let z = along(axes.forward);
        if z <= 1e-9 {
            return None;
        }
        let f = self.focal_px(size.0);
        let x = size.0 as f64 / 2.0 + f * along(axes.right) / z;
        let y = size.1 as f64 / 2.0 - f * along(axes.up) / z;
        Some((x, y))
    }

    /// The distance along the floor, metres, from the point under the
    /// camera to where image point (x, y) meets the floor, for a camera
    /// `height` metres above it; None when the ray does not go down.
    pub fn floor_distance(
        &self,
        size: (u32, u32),
        attitude: Attitude,
        height: f64,
        x: f64,
        y: f64,
    ) -> Option<f64> {
        let d = self.ray(size, &BodyAxes::new(0.0, attitude), x, y);
        if d[2] >= -1e-12 {
            return None;
        }
        let t = height / -d[2];
        Some((d[0] * t).hypot(d[1] * t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIZE: (u32, u32) = (640, 360);

    #[test]
    fn a_level_camera_has_its_horizon_on_the_middle_row() {
        let level = Attitude::default();
        for x in [0.0, 320.0, 640.0] {
            assert_eq!(FRONT.horizon_row(SIZE, level, x), Some(180.0));
        }
    }

    #[test]
    fn pitching_down_lifts_the_horizon_by_focal_times_tan_pitch() {
        let f = FRONT.focal_px(640);
        assert!((f - 417.0).abs() < 0.5, "{f}");
        for deg in [-12.0f64, -5.0, 3.0, 12.0] {
            let pitch = Attitude {
                pitch: deg.to_radians(),
                roll: 0.0,
            };
            let row = FRONT.horizon_row(SIZE, pitch, 320.0).unwrap();
            let want = 180.0 + f * deg.to_radians().tan();
            assert!((row - want).abs() < 1e-9, "{deg}: {row} vs {want}");
        }
        // 12 degrees nose down (full stick) lifts it 89 rows.
        let full = Attitude {
            pitch: -0.21,
            roll: 0.0,
        };
        let lift = 180.0 - FRONT.horizon_row(SIZE, full, 320.0).unwrap();
        assert!((lift - 89.0).abs() < 1.0, "{lift}");
    }

    #[test]
    fn rolling_right_tilts_the_horizon_down_on_the_left() {
        let roll = Attitude {
            pitch: 0.0,
            roll: 0.1,
        };
        let left = FRONT.horizon_row(SIZE, roll, 0.0).unwrap();
        let right = FRONT.horizon_row(SIZE, roll, 640.0).unwrap();
        let f = FRONT.focal_px(640);
        // The slope of a rolled horizon is tan(roll).
        assert!(((right - left) / 640.0 + 0.1f64.tan()).abs() < 1e-9);
        assert!(left > right && (left + right) / 2.0 - 180.0 < 1e-9);
        assert!(f > 0.0);
        let sideways = Attitude {
            pitch: 0.0,
            roll: std::f64::consts::FRAC_PI_2,
        };
        assert_eq!(FRONT.horizon_row(SIZE, sideways, 10.0), None);
    }

    #[test]
    fn the_axes_stay_orthonormal_and_level_axes_are_exact() {
        let level = BodyAxes::new(30.0, Attitude::default());
        let a = 30f64.to_radians();
        assert_eq!(level.forward, [a.sin(), a.cos(), 0.0]);
        assert_eq!(level.right, [a.cos(), -a.sin(), 0.0]);
        assert_eq!(level.up, [0.0, 0.0, 1.0]);
        let dot = |p: Vec3, q: Vec3| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let t = BodyAxes::new(
            200.0,
            Attitude {
                pitch: -0.2,
                roll: 0.15,
            },
        );
        for (p, q) in [(t.forward, t.right), (t.forward, t.up), (t.right, t.up)] {
            assert!(dot(p, q).abs() < 1e-12);
        }
        for v in [t.forward, t.right, t.up] {
            assert!((dot(v, v) - 1.0).abs() < 1e-12);
        }
        assert!(t.forward[2] < 0.0, "nose down");
        assert!(t.right[2] < 0.0, "right side down");
    }

    #[test]
    fn projecting_a_ray_s_point_gives_back_its_pixel() {
        let axes = BodyAxes::new(
            40.0,
            Attitude {
                pitch: -0.15,
                roll: 0.1,
            },
        );
        let eye = [1.0, 2.0, 0.8];
        for (x, y) in [(0.5, 0.5), (320.0, 180.0), (600.25, 17.5)] {
            let d = FRONT.ray(SIZE, &axes, x, y);
            let p = [0, 1, 2].map(|i| eye[i] + 3.0 * d[i]);
            let (px, py) = FRONT.project(SIZE, &axes, eye, p).unwrap();
            assert!((px - x).abs() < 1e-9 && (py - y).abs() < 1e-9, "{px} {py}");
        }
        let behind = [0, 1, 2].map(|i| eye[i] - axes.forward[i]);
        assert_eq!(FRONT.project(SIZE, &axes, eye, behind), None);
    }

    #[test]
    fn floor_distance_follows_the_angle_below_the_horizon() {
        let level = Attitude::default();
        let f = FRONT.focal_px(640);
        // 45 degrees down at the centre column: as far as the camera is high.
        let d = FRONT
            .floor_distance(SIZE, level, 0.8, 320.0, 180.0 + f)
            .unwrap();
        assert!((d - 0.8).abs() < 1e-9, "{d}");
        assert_eq!(FRONT.floor_distance(SIZE, level, 0.8, 320.0, 100.0), None);
        let down = Attitude {
            pitch: -0.2,
            roll: 0.0,
        };
        // Nose down, the centre pixel meets the floor at height / tan(0.2).
        let d = FRONT.floor_distance(SIZE, down, 0.8, 320.0, 180.0).unwrap();
        assert!((d - 0.8 / 0.2f64.tan()).abs() < 1e-9, "{d}");
        assert!((FRONT.vfov_deg(SIZE) - 46.7).abs() < 0.1);
    }
}
