//! The surfaces and light of a version 2 layout: the floor (seven kinds,
//! one in five the walls' colour, rugs and corridor runners), the walls'
//! doors, windows and pictures where a space meets the outer walls, and
//! the lights: ceiling lamps over every space, daylight by each window,
//! a bulb in each floor lamp.

use super::plan::{Rect, Space, SpaceKind};
use crate::scene::decor::{Picture, Rug, Window};
use crate::scene::room::{
    floor_colours, grey, Door, FloorKind, FloorSpec, Light, Obstacle, ObstacleKind, Rgb, Rng,
};

/// The floor: kind, colours, scale, rugs.
pub fn floor(rng: &mut Rng, spaces: &[Space], paint: Rgb) -> FloorSpec {
    let kind = rng.pick(&[
        FloorKind::Carpet,
        FloorKind::Tiles,
        FloorKind::Wood,
        FloorKind::Linoleum,
        FloorKind::Patchwork,
        FloorKind::Pattern,
        FloorKind::Polished,
    ]);
    let (mut colour, colour2, scale) = floor_colours(rng, kind);
    // One floor in five is the walls' colour (the hard case for colour cues).
    if rng.range(0.0, 1.0) < 0.2 {
        colour = paint.map(|c| c * 0.95);
    }
    let mut rugs = Vec::new();
    for s in spaces {
        let r = s.rect;
        let runner = s.kind == SpaceKind::Corridor;
        if rng.range(0.0, 1.0) >= if runner { 0.3 } else { 0.5 } {
            continue;
        }
        let (along_x, narrow) = (r.w() >= r.d(), r.w().min(r.d()));
        let size = if runner {
            let (len, wid) = (
                rng.range(2.0, 5.0).min(r.w().max(r.d()) - 1.0),
                narrow - 0.5,
            );
            if along_x {
                [len, wid]
            } else {
                [wid, len]
            }
        } else {
            [
                rng.range(1.2, 2.5).min(r.w() - 1.0),
                rng.range(1.0, 2.0).min(r.d() - 1.0),
            ]
        };
        if size[0] < 0.5 || size[1] < 0.5 {
            continue;
        }
        let at = [
            rng.range(r.x0 + size[0] / 2.0 + 0.2, r.x1 - size[0] / 2.0 - 0.2),
            rng.range(r.y0 + size[1] / 2.0 + 0.2, r.y1 - size[1] / 2.0 - 0.2),
        ];
        rugs.push(Rug {
            at,
            size,
            colour: [
                rng.range(0.1, 0.8),
                rng.range(0.1, 0.7),
                rng.range(0.1, 0.7),
            ],
            colour2: grey(rng, 0.2, 0.8),
            border: rng.range(0.0, 0.15),
        });
    }
    FloorSpec {
        kind,
        colour,
        colour2,
        scale,
        rugs,
    }
}

/// A stretch of an outer wall a space touches: wall name, from, to (metres along it).
struct Stretch {
    wall: &'static str,
    lo: f64,
    hi: f64,
    /// The space's rectangle and kind.
    space: Space,
}

fn stretches(spaces: &[Space], w: f64, d: f64) -> Vec<Stretch> {
    let mut out = Vec::new();
    for s in spaces {
        let r = s.rect;
        let on = |a: f64, b: f64| (a - b).abs() < 1e-9;
        for (cond, wall, lo, hi) in [
            (on(r.y1, d), "north", r.x0, r.x1),
            (on(r.y0, 0.0), "south", r.x0, r.x1),
            (on(r.x1, w), "east", r.y0, r.y1),
            (on(r.x0, 0.0), "west", r.y0, r.y1),
        ] {
            if cond {
                out.push(Stretch {
                    wall,
                    lo,
                    hi,
                    space: *s,
                });
            }
        }
    }
    out
}

/// Doors, windows, pictures and the windows' daylight.
pub struct WallDress {
    /// Painted doors.
    pub doors: Vec<Door>,
    /// Windows.
    pub windows: Vec<Window>,
    /// Pictures.
    pub pictures: Vec<Picture>,
    /// The daylight by each window.
    pub lights: Vec<Light>,
}

/// Lays doors, windows and pictures along the outer walls without overlaps.
pub fn walls(rng: &mut Rng, spaces: &[Space], size: [f64; 3]) -> WallDress {
    let [w, d, h] = size;
    let mut used: Vec<(&str, f64, f64)> = Vec::new();
    let mut dress = WallDress {
        doors: Vec::new(),
        windows: Vec::new(),
        pictures: Vec::new(),
        lights: Vec::new(),
    };
    let all = stretches(spaces, w, d);
    if all.is_empty() {
        return dress;
    }
    // A free place `width` wide on a stretch (0.3 m from its ends), claimed.
    let mut claim = |rng: &mut Rng, s: &Stretch, width: f64| -> Option<f64> {
        let (lo, hi) = (s.lo + 0.3 + width / 2.0, s.hi - 0.3 - width / 2.0);
        if lo >= hi {
            return None;
        }
        for _ in 0..8 {
            let c = rng.range(lo, hi);
            let (a, b) = (c - width / 2.0 - 0.1, c + width / 2.0 + 0.1);
            if used.iter().all(|u| u.0 != s.wall || b < u.1 || a > u.2) {
                used.push((s.wall, a, b));
                return Some(c);
            }
        }
        None
    };
    let doors = 1 + rng.next_u64() % 2;
    for _ in 0..doors {
        let s = &all[(rng.next_u64() % all.len() as u64) as usize];
        if let Some(at) = claim(rng, s, 0.9) {
            dress.doors.push(Door {
                wall: s.wall.into(),
                at,
                width: 0.9,
                height: 2.05_f64.min(h - 0.2),
                colour: grey(rng, 0.3, 0.7),
            });
        }
    }
    for s in &all {
        let room = s.space.kind == SpaceKind::Room;
        // At most one window a stretch (each brings a light).
        for _ in 0..rng.next_u64() % 2 {
            let width = rng.range(0.8, 1.6);
            let sill = rng.range(0.8, 1.0);
            let height = rng.range(1.0, 1.4).min(h - sill - 0.25);
            let Some(at) = claim(rng, s, width) else {
                continue;
            };
            // Daylight: a light 0.4 m inside the window's centre.
            let z = sill + height / 2.0;
            let inward = 0.4;
            let p = match s.wall {
                "north" => [at, d - inward, z],
                "south" => [at, inward, z],
                "east" => [w - inward, at, z],
                _ => [inward, at, z],
            };
            dress.lights.push(Light {
                at: p,
                intensity: rng.range(0.8, 1.5),
            });
            dress.windows.push(Window {
                wall: s.wall.into(),
                at,
                width,
                sill,
                height,
                colour: grey(rng, 0.7, 0.95),
            });
        }
        for _ in 0..rng.next_u64() % if room { 3 } else { 2 } {
            let size = [rng.range(0.3, 1.0), rng.range(0.3, 0.8)];
            let z = rng.range(1.3, 1.7).min(h - 0.15 - size[1] / 2.0);
            let Some(at) = claim(rng, s, size[0]) else {
                continue;
            };
            dress.pictures.push(Picture {
                wall: s.wall.into(),
                at,
                z,
                size,
                colour: [
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                ],
                colour2: [
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                ],
            });
        }
    }
    dress
}

/// Ceiling lamps over each space (one to three a room, one every 3.5 m
/// along a corridor) and a bulb in each floor lamp.
pub fn lights(rng: &mut Rng, spaces: &[Space], obstacles: &[Obstacle], ceiling: f64) -> Vec<Light> {
    let mut out = Vec::new();
    let z = ceiling - 0.05;
    for s in spaces {
        let r: Rect = s.rect;
        match s.kind {
            SpaceKind::Room => {
                let n = (1 + (r.w() * r.d() / 15.0) as usize).min(3);
                for k in 0..n {
                    let f = (k as f64 + 0.5) / n as f64;
                    let (x, y) = if r.d() >= r.w() {
                        (r.x0 + r.w() * rng.range(0.3, 0.7), r.y0 + r.d() * f)
                    } else {
                        (r.x0 + r.w() * f, r.y0 + r.d() * rng.range(0.3, 0.7))
                    };
                    out.push(Light {
                        at: [x, y, z],
                        intensity: rng.range(1.2, 2.2),
                    });
                }
            }
            SpaceKind::Corridor => {
                let len = r.w().max(r.d());
                let n = ((len / 3.5).round() as usize).max(1);
                let intensity = rng.range(1.0, 1.8);
                for k in 0..n {
                    let f = (k as f64 + 0.5) / n as f64;
                    let [cx, cy] = r.centre();
                    let at = if r.d() >= r.w() {
                        [cx, r.y0 + r.d() * f, z]
                    } else {
                        [r.x0 + r.w() * f, cy, z]
                    };
                    out.push(Light { at, intensity });
                }
            }
        }
    }
    for o in obstacles.iter().filter(|o| o.kind == ObstacleKind::Lamp) {
        out.push(Light {
            at: [o.at[0], o.at[1], o.size[2] - 0.15],
            intensity: rng.range(0.4, 0.8),
        });
    }
    out
}
