//! The two cameras of the AR.Drone 2: ray casting through each pixel
//! centre, then each camera's own processing (auto-exposure, white
//! balance, a little blur, gamma, sensor noise). The front label comes
//! from the geometry: 255 where the pixel's ray first meets the floor.

use super::geometry::{along, dot, Reach, World, V3};
use super::noise;
use super::path::Pose;
use super::room::{CameraSpec, Room};
use super::shade::Shading;
use crate::camera::{BodyAxes, BOTTOM, BOTTOM_SENSOR, FRONT};
use crate::frame::{pack, Frame};
use rayon::prelude::*;

/// Radius of the drone's body for its shadow, metres.
const DRONE_RADIUS: f64 = 0.2;

/// A rendered front/bottom pair with the front label.
pub struct Rendered {
    /// Front frame.
    pub front: Frame,
    /// Bottom frame.
    pub bottom: Frame,
    /// 255 floor, 0 anything else, one byte a front pixel.
    pub label: Vec<u8>,
}

/// Linear radiance of every pixel and whether its ray met the floor first.
fn cast(
    room: &Room,
    world: &World,
    eye: V3,
    dirs: impl Fn(f64, f64) -> V3 + Sync,
    (w, h): (u32, u32),
    seed: u64,
    shadow: bool,
) -> (Vec<[f64; 3]>, Vec<u8>) {
    let drone = eye;
    let shadow_fn = move |p: V3, light: V3| -> bool {
        // Does the segment from the floor point to the light pass through the drone's disc?
        let d = [light[0] - p[0], light[1] - p[1], light[2] - p[2]];
        if d[2] <= 0.0 || drone[2] <= p[2] || drone[2] >= light[2] {
            return false;
        }
        let t = (drone[2] - p[2]) / d[2];
        let q = along(p, t, d);
        let (dx, dy) = (q[0] - drone[0], q[1] - drone[1]);
        dx * dx + dy * dy < DRONE_RADIUS * DRONE_RADIUS
    };
    let n = (w * h) as usize;
    let (mut colours, mut labels) = (vec![[0.0; 3]; n], vec![0u8; n]);
    let shading = Shading::new(room);
    let view = world.view(eye);
    let w = w as usize;
    colours
        .par_chunks_mut(w * TILE.1)
        .zip(labels.par_chunks_mut(w * TILE.1))
        .enumerate()
        .for_each(|(band, (colour_band, label_band))| {
            let (y0, rows) = (band * TILE.1, colour_band.len() / w);
            let mut tile_dirs = Vec::with_capacity(TILE.0 * TILE.1);
            let mut reach = Reach::default();
            for x0 in (0..w).step_by(TILE.0) {
                let cols = TILE.0.min(w - x0);
                tile_dirs.clear();
                for y in 0..rows {
                    for x in x0..x0 + cols {
                        tile_dirs.push(dirs(x as f64 + 0.5, (y0 + y) as f64 + 0.5));
                    }
                }
                // Only the obstacle parts this tile's rays may reach are tested.
                world.reachable(&view, &tile_dirs, &mut reach);
                for (y, row_dirs) in tile_dirs.chunks(cols).enumerate() {
                    for (x, &d) in (x0..).zip(row_dirs) {
                        let i = y * w + x;
                        let hit = world.cast_among(d, &reach);
                        let floor = hit.surface == super::geometry::Surface::Floor;
                        colour_band[i] = if shadow && floor {
                            shading.radiance(&hit, eye, seed, Some(&shadow_fn))
                        } else {
                            shading.radiance::<fn(V3, V3) -> bool>(&hit, eye, seed, None)
                        };
                        label_band[i] = if floor { 255 } else { 0 };
                    }
                }
            }
        });
    (colours, labels)
}

/// Pixels of a ray tile (columns, rows): the obstacles its rays may reach
/// are worked out once per tile; rows of tiles are the parallel work items.
const TILE: (usize, usize) = (16, 8);

/// Steps of the gamma table over linear 0..1.
const GAMMA_STEPS: usize = 4096;

/// 255 * v^(1/2.2) at GAMMA_STEPS + 1 points of 0..1.
fn gamma_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..=GAMMA_STEPS)
            .map(|i| (i as f64 / GAMMA_STEPS as f64).powf(1.0 / 2.2) * 255.0)
            .collect()
    })
}

/// Exposure, white balance, blur, gamma and noise: linear radiance to RGB8.
fn develop(spec: &CameraSpec, linear: &[[f64; 3]], (w, h): (u32, u32), seed: u64) -> Vec<u32> {
    let row_means: Vec<f64> = linear
        .chunks(w as usize)
        .map(|row| {
            row.iter()
                .map(|c| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2])
                .sum::<f64>()
        })
        .collect();
    let mean = row_means.iter().sum::<f64>() / (w * h) as f64;
    let gain = (spec.exposure_target / mean.max(1e-6)).clamp(0.05, 20.0);
    let gamma = gamma_table();
    let (wi, hi) = (w as i64, h as i64);
    let scale = [0, 1, 2].map(|i| gain * spec.white_balance[i] * GAMMA_STEPS as f64);
    let mut out = vec![0u32; (w * h) as usize];
    out.par_chunks_mut(w as usize)
        .enumerate()
        .for_each(|(y, row)| {
            let y = y as i64;
            let line = |yy: i64| &linear[(yy.clamp(0, hi - 1) * wi) as usize..][..w as usize];
            let rows = [line(y - 1), line(y), line(y + 1)];
            for (x, px) in row.iter_mut().enumerate() {
                let x = x as i64;
                // 3x3 binomial blur (1 2 1) x (1 2 1) / 16, replicate border.
                let c = if spec.blur == 0 {
                    rows[1][x as usize]
                } else {
                    let (xl, xr) = ((x - 1).max(0) as usize, (x + 1).min(wi - 1) as usize);
                    let mut acc = [0.0; 3];
                    for (r, wy) in rows.iter().zip([1.0, 2.0, 1.0]) {
                        for i in 0..3 {
                            acc[i] += wy * (r[xl][i] + 2.0 * r[x as usize][i] + r[xr][i]);
                        }
                    }
                    acc.map(|v| v / 16.0)
                };
                // Triangular sensor noise of standard deviation `noise`: two
                // 10-bit uniforms per channel from one hash of the pixel.
                let bits = noise::hash3(seed, x, y, 0);
                let ch = |i: usize| -> u8 {
                    let v = gamma[(c[i] * scale[i]).clamp(0.0, GAMMA_STEPS as f64) as usize];
                    let u1 = ((bits >> (20 * i)) & 1023) as f64 / 1023.0;
                    let u2 = ((bits >> (20 * i + 10)) & 1023) as f64 / 1023.0;
                    let n = spec.noise * 6f64.sqrt() * (u1 + u2 - 1.0);
                    (v + n + 0.5).clamp(0.0, 255.0) as u8
                };
                *px = pack(ch(0), ch(1), ch(2));
            }
        });
    out
}

/// Bilinear resize of an RGB8 frame (the bottom sensor to its stream size).
fn resize(src: &Frame, w: u32, h: u32) -> Frame {
    if (src.width, src.height) == (w, h) {
        return src.clone();
    }
    let (sw, sh) = (src.width as f64, src.height as f64);
    let px = |x: i64, y: i64| {
        crate::frame::unpack(
            src.pixels[(y.clamp(0, sh as i64 - 1) * src.width as i64 + x.clamp(0, sw as i64 - 1))
                as usize],
        )
    };
    let mut pixels = vec![0u32; (w * h) as usize];
    pixels
        .par_chunks_mut(w as usize)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, out) in row.iter_mut().enumerate() {
                let fx = (x as f64 + 0.5) * sw / w as f64 - 0.5;
                let fy = (y as f64 + 0.5) * sh / h as f64 - 0.5;
                let (x0, y0) = (super::noise::floor_i(fx), super::noise::floor_i(fy));
                let (tx, ty) = (fx - x0 as f64, fy - y0 as f64);
                let (a, b, c, d) = (
                    px(x0, y0),
                    px(x0 + 1, y0),
                    px(x0, y0 + 1),
                    px(x0 + 1, y0 + 1),
                );
                let ch = |i: usize| {
                    let top = a[i] as f64 * (1.0 - tx) + b[i] as f64 * tx;
                    let bottom = c[i] as f64 * (1.0 - tx) + d[i] as f64 * tx;
                    (top * (1.0 - ty) + bottom * ty + 0.5) as u8
                };
                *out = pack(ch(0), ch(1), ch(2));
            }
        });
    Frame::new(w, h, pixels)
}

/// Renders the front and bottom frames of one pose. `frame_seed` varies the
/// sensor noise from frame to frame; the room's textures depend on `seed` only.
pub fn render(
    room: &Room,
    world: &World,
    pose: &Pose,
    front_size: (u32, u32),
    bottom_size: (u32, u32),
    seed: u64,
    frame_seed: u64,
) -> Rendered {
    let (front, label) = render_front(room, world, pose, front_size, seed, frame_seed);
    let bottom = render_bottom(room, world, pose, bottom_size, seed, frame_seed);
    Rendered {
        front,
        bottom,
        label,
    }
}

/// The front camera's frame of one pose and its label (255 floor).
pub fn render_front(
    room: &Room,
    world: &World,
    pose: &Pose,
    front_size: (u32, u32),
    seed: u64,
    frame_seed: u64,
) -> (Frame, Vec<u8>) {
    let eye = [pose.x, pose.y, pose.height];
    // The camera is fixed to the body: the pose's pitch and roll turn it.
    let axes = BodyAxes::new(pose.yaw_deg, pose.attitude);
    let front_dir = move |x: f64, y: f64| -> V3 { FRONT.ray(front_size, &axes, x, y) };
    debug_assert!(dot(axes.forward, axes.right).abs() < 1e-12);
    let (linear, label) = cast(room, world, eye, front_dir, front_size, seed, false);
    let front = Frame::new(
        front_size.0,
        front_size.1,
        develop(&room.front_camera, &linear, front_size, frame_seed ^ 0xF0),
    );
    (front, label)
}

/// The bottom camera's frame of one pose: its 320x240 sensor, resized to `bottom_size`.
pub fn render_bottom(
    room: &Room,
    world: &World,
    pose: &Pose,
    bottom_size: (u32, u32),
    seed: u64,
    frame_seed: u64,
) -> Frame {
    let eye = [pose.x, pose.y, pose.height];
    let axes = BodyAxes::new(pose.yaw_deg, pose.attitude);
    let (bw, bh) = BOTTOM_SENSOR;
    // Looking down the body's −up axis, the image's right along the body's
    // right and its top towards the nose.
    let bottom_dir = move |x: f64, y: f64| -> V3 {
        let (a, b) = BOTTOM.plane(BOTTOM_SENSOR, x, y);
        let (f, r, u) = (axes.forward, axes.right, axes.up);
        [
            -u[0] + a * r[0] - b * f[0],
            -u[1] + a * r[1] - b * f[1],
            -u[2] + a * r[2] - b * f[2],
        ]
    };
    let (blinear, _) = cast(room, world, eye, bottom_dir, BOTTOM_SENSOR, seed, true);
    let sensor = Frame::new(
        bw,
        bh,
        develop(
            &room.bottom_camera,
            &blinear,
            BOTTOM_SENSOR,
            frame_seed ^ 0xB0,
        ),
    );
    resize(&sensor, bottom_size.0, bottom_size.1)
}
