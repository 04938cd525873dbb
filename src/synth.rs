//! A small deterministic generator of labelled front/bottom pairs: an
//! indoor scene (floor below a horizon, walls, a door, box obstacles) seen
//! by a front camera in perspective, and the same floor texture seen from
//! above by a bottom camera with its own exposure. It makes the fixtures of
//! the engine's tests and the built-in default; the full room renderer is a
//! separate module. Same kind and seed, same bytes.

use crate::frame::{pack, Frame};

/// The floors the generator knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Floor {
    /// Dark blue-grey carpet under white walls (like the thesis's dataset 1).
    Carpet,
    /// A floor whose colour changes abruptly (like the thesis's dataset 2).
    Multicolour,
    /// Light tiles with dark grout and a glossy highlight.
    Tiles,
}

impl Floor {
    /// Every floor, in fixture order.
    pub const ALL: [Floor; 3] = [Floor::Carpet, Floor::Multicolour, Floor::Tiles];

    /// Lower-case name (the fixture's file stem).
    pub fn name(self) -> &'static str {
        match self {
            Floor::Carpet => "carpet",
            Floor::Multicolour => "multicolour",
            Floor::Tiles => "tiles",
        }
    }
}

/// A labelled scene: front frame, bottom frame and the front's floor label
/// (255 floor, 0 obstacle).
pub struct Scene {
    /// Front camera frame.
    pub front: Frame,
    /// Bottom camera frame.
    pub bottom: Frame,
    /// Floor label of the front frame, one byte a pixel.
    pub label: Vec<u8>,
}

/// SplitMix64 hash of a lattice point and seed.
fn hash(seed: u64, x: i64, y: i64) -> u64 {
    let mut z = seed
        ^ (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform value in [-1, 1) from a lattice point.
fn noise(seed: u64, x: i64, y: i64) -> f64 {
    (hash(seed, x, y) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Smooth value noise at a floor position (cells of `scale` metres).
fn value_noise(seed: u64, u: f64, v: f64, scale: f64) -> f64 {
    let (fu, fv) = (u / scale, v / scale);
    let (iu, iv) = (fu.floor() as i64, fv.floor() as i64);
    let (tu, tv) = (fu - iu as f64, fv - iv as f64);
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let a = noise(seed, iu, iv) * (1.0 - s(tu)) + noise(seed, iu + 1, iv) * s(tu);
    let b = noise(seed, iu, iv + 1) * (1.0 - s(tu)) + noise(seed, iu + 1, iv + 1) * s(tu);
    a * (1.0 - s(tv)) + b * s(tv)
}

/// The floor's reflectance (0..1 RGB) at floor position (u, v) in metres.
fn floor_colour(floor: Floor, seed: u64, u: f64, v: f64) -> [f64; 3] {
    let fine = noise(seed ^ 7, (u * 400.0) as i64, (v * 400.0) as i64);
    let blotch = value_noise(seed ^ 11, u, v, 0.3);
    match floor {
        Floor::Carpet => {
            let k = 0.16 + 0.03 * blotch + 0.04 * fine;
            [k * 0.9, k, k * 1.25]
        }
        Floor::Multicolour => {
            let k = 0.04 * fine + 0.03 * blotch;
            if value_noise(seed ^ 13, u, v, 1.5) > 0.0 {
                [0.15 + k, 0.45 + k, 0.2 + k]
            } else {
                [0.3 + k, 0.6 + k, 0.3 + k]
            }
        }
        Floor::Tiles => {
            let (gu, gv) = ((u / 0.3).rem_euclid(1.0), (v / 0.3).rem_euclid(1.0));
            if gu < 0.04 || gv < 0.04 {
                [0.35, 0.33, 0.3]
            } else {
                let k = 0.78 + 0.03 * fine + 0.02 * blotch;
                [k, k * 0.97, k * 0.92]
            }
        }
    }
}

fn to_pixel(rgb: [f64; 3], gain: f64, offset: f64, seed: u64, x: i64, y: i64) -> u32 {
    let c = |i: usize| -> u8 {
        let n = 3.0 * noise(seed ^ (i as u64 + 101), x, y);
        (rgb[i] * gain * 255.0 + offset + n)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    pack(c(0), c(1), c(2))
}

/// An obstacle: a box standing on the floor, in front-image coordinates
/// derived from its floor distance and lateral offset.
struct BoxObstacle {
    depth: f64,
    lateral: f64,
    half_width: f64,
    height: f64,
    colour: [f64; 3],
}

/// Renders a scene of `width` x `height` (front) and `bw` x `bh` (bottom).
pub fn scene(floor: Floor, seed: u64, (width, height): (u32, u32), (bw, bh): (u32, u32)) -> Scene {
    let cam_h = 0.8; // metres above the floor
    let focal = width as f64 / 2.0 / (37.5f64.to_radians()).tan(); // 75 degree field of view
    let (cx, horizon) = (width as f64 / 2.0, height as f64 * 0.42);
    let wall_depth = 6.0;
    let wall: [f64; 3] = match floor {
        Floor::Carpet => [0.85, 0.85, 0.82],
        Floor::Multicolour => [0.9, 0.88, 0.8],
        Floor::Tiles => [0.7, 0.75, 0.8],
    };
    let boxes = [
        BoxObstacle {
            depth: 2.2,
            lateral: -0.7 + 0.2 * noise(seed, 1, 0),
            half_width: 0.3,
            height: 0.6,
            colour: [0.55, 0.3, 0.15],
        },
        BoxObstacle {
            depth: 3.5,
            lateral: 1.0 + 0.2 * noise(seed, 2, 0),
            half_width: 0.25,
            height: 1.0,
            colour: [0.2, 0.3, 0.7],
        },
    ];
    let front_gain = 1.0;
    let mut pixels = Vec::with_capacity((width * height) as usize);
    let mut label = Vec::with_capacity((width * height) as usize);
    // Floor row of the wall's foot.
    let wall_foot = horizon + focal * cam_h / wall_depth;
    for y in 0..height {
        for x in 0..width {
            let (xf, yf) = (x as f64 + 0.5, y as f64 + 0.5);
            let mut colour;
            let mut is_floor = false;
            if yf > wall_foot {
                let z = focal * cam_h / (yf - horizon);
                let u = (xf - cx) * z / focal;
                colour = floor_colour(floor, seed, u, z);
                if floor == Floor::Tiles {
                    // A glossy reflection of a ceiling light, ahead in the middle.
                    let d = ((u / 0.6).powi(2) + ((z - 3.0) / 1.2).powi(2)).sqrt();
                    let g = (1.0 - d).max(0.0) * 0.25;
                    colour = [colour[0] + g, colour[1] + g, colour[2] + g];
                }
                is_floor = true;
            } else {
                // Wall at wall_depth, a skirting band and a door on the left.
                let u = (xf - cx) * wall_depth / focal;
                let hgt = (horizon - yf) * wall_depth / focal + cam_h;
                let k = 0.02 * noise(seed ^ 3, x as i64 / 2, y as i64 / 2);
                colour = if hgt < 0.1 {
                    [0.3, 0.3, 0.3]
                } else if (-2.2..-1.3).contains(&u) && hgt < 2.0 {
                    [0.45, 0.3, 0.2]
                } else {
                    [wall[0] + k, wall[1] + k, wall[2] + k]
                };
            }
            // Boxes hide what is behind them; nearest first.
            for b in &boxes {
                let foot = horizon + focal * cam_h / b.depth;
                let top = horizon - focal * (b.height - cam_h) / b.depth;
                let left = cx + focal * (b.lateral - b.half_width) / b.depth;
                let right = cx + focal * (b.lateral + b.half_width) / b.depth;
                if yf <= foot && yf >= top && xf >= left && xf <= right {
                    let shade = 0.85 + 0.15 * ((xf - left) / (right - left));
                    colour = [
                        b.colour[0] * shade,
                        b.colour[1] * shade,
                        b.colour[2] * shade,
                    ];
                    is_floor = false;
                    break;
                }
            }
            pixels.push(to_pixel(
                colour,
                front_gain,
                0.0,
                seed ^ 0xF0,
                x as i64,
                y as i64,
            ));
            label.push(if is_floor { 255 } else { 0 });
        }
    }
    // Bottom camera: looking down, 45 degree field of view, brighter
    // exposure (a dark floor looks grey), centred under the drone.
    let ground_half = cam_h * (22.5f64.to_radians()).tan();
    let mut bottom = Vec::with_capacity((bw * bh) as usize);
    for y in 0..bh {
        for x in 0..bw {
            let u = ((x as f64 + 0.5) / bw as f64 - 0.5) * 2.0 * ground_half;
            let v = 0.3
                - ((y as f64 + 0.5) / bh as f64 - 0.5) * 2.0 * ground_half * bh as f64 / bw as f64;
            bottom.push(to_pixel(
                floor_colour(floor, seed, u, v),
                1.25,
                12.0,
                seed ^ 0xB0,
                x as i64,
                y as i64,
            ));
        }
    }
    Scene {
        front: Frame::new(width, height, pixels),
        bottom: Frame::new(bw, bh, bottom),
        label,
    }
}

/// Seeded random frame: blocks of random colour with per-pixel noise, so
/// that windows see both uniform and mixed content.
pub fn random_frame(seed: u64, width: u32, height: u32, block: u32) -> Frame {
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let (bx, by) = ((x / block) as i64, (y / block) as i64);
            let base = hash(seed, bx, by);
            let c = |i: u32| -> u8 {
                let b = ((base >> (8 * i)) & 255) as i64;
                let n = (hash(seed ^ 0x55, x as i64, y as i64) >> (8 * i)) as i64 & 31;
                (b + n - 16).clamp(0, 255) as u8
            };
            pixels.push(pack(c(0), c(1), c(2)));
        }
    }
    Frame::new(width, height, pixels)
}

/// Seed of the committed fixture scenes.
pub const FIXTURE_SEED: u64 = 2016;
/// Front size of the fixture scenes (a quarter of the AR.Drone 2's 640x360).
pub const FIXTURE_FRONT: (u32, u32) = (320, 180);
/// Bottom size of the fixture scenes (half the 320x240 sensor).
pub const FIXTURE_BOTTOM: (u32, u32) = (160, 120);
