//! Surface appearance: the floor's procedural textures, walls with
//! skirting and doors, the ceiling with its lamps, and Lambert plus
//! Blinn-Phong lighting from the room's point lights (no cast shadows
//! except the drone's own in the bottom image).

use super::decor;
use super::geometry::{dot, unit, Hit, Surface, V3};
use super::noise;
use super::room::{FloorKind, Rgb, Room};

const AMBIENT: f64 = 0.35;

/// A look with its exponent as the integer the shading raises to (the
/// decor's looks give whole exponents as f64, as the shading once took them).
fn exponent_i32((albedo, weight, exponent): (Rgb, f64, f64)) -> (Rgb, f64, i32) {
    (albedo, weight, exponent as i32)
}

/// A door as the walls' shading needs it, its bounds worked out once.
#[derive(Clone, Debug)]
struct DoorShade {
    at: f64,
    half_width: f64,
    /// Half the width less the frame.
    inner_half_width: f64,
    height: f64,
    /// The height less the frame.
    inner_height: f64,
    colour: Rgb,
    frame_colour: Rgb,
}

/// A room's shading constants, worked out once per room (or frame) instead
/// of once per pixel: each wall's paint and doors, the lights, the floor's
/// grout width. Every value is the one the per-pixel code computed, by the
/// same operations, so pictures keep their bytes.
#[derive(Clone, Debug)]
pub struct Shading<'a> {
    room: &'a Room,
    paint: [Rgb; 4],
    doors: [Vec<DoorShade>; 4],
    /// Lamp disc radiance per light.
    lamps: Vec<Rgb>,
    grout: f64,
}

impl<'a> Shading<'a> {
    /// The shading constants of `room`.
    pub fn new(room: &'a Room) -> Shading<'a> {
        let walls = &room.walls;
        let names = ["north", "east", "south", "west"];
        let paint = [0, 1, 2, 3].map(|i| walls.colours[i.min(walls.colours.len() - 1)]);
        let doors = names.map(|name| {
            walls
                .doors
                .iter()
                .filter(|d| d.wall == name)
                .map(|d| DoorShade {
                    at: d.at,
                    half_width: d.width / 2.0,
                    inner_half_width: d.width / 2.0 - 0.05,
                    height: d.height,
                    inner_height: d.height - 0.05,
                    colour: d.colour,
                    frame_colour: d.colour.map(|v| v * 0.7),
                })
                .collect()
        });
        Shading {
            room,
            paint,
            doors,
            lamps: room.lights.iter().map(|l| [3.0 * l.intensity; 3]).collect(),
            grout: 0.012 / room.floor.scale,
        }
    }

    /// Albedo and glossiness (specular weight, integer exponent) of a hit.
    fn material(&self, hit: &Hit, seed: u64) -> (Rgb, f64, i32) {
        let [x, y, z] = hit.point;
        match hit.surface {
            Surface::Floor => self.floor(seed, x, y),
            Surface::Ceiling => (self.room.ceiling, 0.0, 1),
            Surface::Wall(i) => {
                let walls = &self.room.walls;
                let along = if i % 2 == 0 { x } else { y };
                for door in &self.doors[i] {
                    let edge = (along - door.at).abs();
                    if edge < door.half_width && z < door.height {
                        let frame = edge > door.inner_half_width || z > door.inner_height;
                        let c = if frame {
                            door.frame_colour
                        } else {
                            door.colour
                        };
                        return (c, 0.05, 20);
                    }
                }
                if let Some(look) = decor::wall_feature(
                    walls,
                    ["north", "east", "south", "west"][i],
                    along,
                    z,
                    seed,
                ) {
                    return exponent_i32(look);
                }
                if z < walls.skirting {
                    return (walls.skirting_colour, 0.05, 20);
                }
                let k = 1.0 + 0.02 * noise::value(seed ^ 0x3a11, along, z, 0.5);
                (self.paint[i].map(|v| (v * k).min(1.0)), 0.0, 1)
            }
            Surface::Obstacle(colour) => {
                let k = 1.0 + 0.04 * noise::value(seed ^ 0x0b57, x + y, z, 0.1);
                (colour.map(|v| (v * k).min(1.0)), 0.1, 30)
            }
            Surface::Partition(paint) => {
                let along = if hit.normal[0].abs() > 0.5 { y } else { x };
                exponent_i32(decor::partition(&self.room.walls, paint, along, z, seed))
            }
        }
    }

    fn floor(&self, seed: u64, u: f64, v: f64) -> (Rgb, f64, i32) {
        let f = &self.room.floor;
        if let Some(look) = decor::rug(f, seed, u, v) {
            return exponent_i32(look);
        }
        let fine = noise::signed(
            seed ^ 0xf1,
            noise::floor_i(u * 250.0),
            noise::floor_i(v * 250.0),
            0,
        );
        let tint = |c: Rgb, k: f64| c.map(|x| (x * k).clamp(0.0, 1.0));
        match f.kind {
            FloorKind::Carpet => {
                let blotch = noise::value(seed ^ 0xb1, u, v, 0.4);
                (tint(f.colour, 1.0 + 0.18 * fine + 0.12 * blotch), 0.0, 1)
            }
            FloorKind::Tiles => {
                let (gu, gv) = ((u / f.scale).rem_euclid(1.0), (v / f.scale).rem_euclid(1.0));
                if gu < self.grout || gv < self.grout {
                    (f.colour2, 0.05, 10)
                } else {
                    let cell = noise::signed(
                        seed ^ 0x7e,
                        noise::floor_i(u / f.scale),
                        noise::floor_i(v / f.scale),
                        1,
                    );
                    (tint(f.colour, 1.0 + 0.04 * cell + 0.03 * fine), 0.5, 60)
                }
            }
            FloorKind::Wood => {
                let plank = noise::floor_i(u / f.scale);
                let offset = noise::signed(seed ^ 0x9d, plank, 0, 2) * 3.0;
                let grain =
                    (40.0 * (v + offset) + 3.0 * noise::value(seed ^ 0x9e, u * 4.0, v, 0.3)).sin();
                let plank_tint = 1.0 + 0.12 * noise::signed(seed ^ 0x9f, plank, 0, 3);
                let seam = (u / f.scale).rem_euclid(1.0) < 0.03;
                let c = if seam {
                    f.colour2
                } else {
                    tint(f.colour, plank_tint * (1.0 + 0.08 * grain + 0.04 * fine))
                };
                (c, 0.2, 30)
            }
            FloorKind::Linoleum => {
                let blotch = noise::value(seed ^ 0xb1, u, v, 0.4);
                (tint(f.colour, 1.0 + 0.05 * blotch + 0.03 * fine), 0.8, 80)
            }
            FloorKind::Patchwork => {
                let blotch = noise::value(seed ^ 0xb1, u, v, 0.4);
                let region = noise::value(seed ^ 0xc3, u, v, f.scale) > 0.0;
                let base = if region { f.colour } else { f.colour2 };
                (tint(base, 1.0 + 0.08 * fine + 0.06 * blotch), 0.05, 10)
            }
            FloorKind::Pattern => exponent_i32(decor::pattern(f, fine, u, v)),
            FloorKind::Polished => exponent_i32(decor::polished(f, seed, fine, u, v)),
        }
    }

    /// Radiance leaving a hit towards the eye at `eye`, before exposure;
    /// `shadow(point, light)` says whether the drone's body shadows the
    /// point from the light (None: no shadows).
    pub fn radiance<S: Fn(V3, V3) -> bool + ?Sized>(
        &self,
        hit: &Hit,
        eye: V3,
        seed: u64,
        shadow: Option<&S>,
    ) -> Rgb {
        let room = self.room;
        // Lamps: bright discs in the ceiling.
        if hit.surface == Surface::Ceiling {
            for (l, lamp) in room.lights.iter().zip(&self.lamps) {
                let (dx, dy) = (hit.point[0] - l.at[0], hit.point[1] - l.at[1]);
                if dx * dx + dy * dy < 0.04 {
                    return *lamp;
                }
            }
        }
        let (albedo, spec, shininess) = self.material(hit, seed);
        let n = hit.normal;
        let glossy = spec > 0.0;
        let view = if glossy {
            unit([
                eye[0] - hit.point[0],
                eye[1] - hit.point[1],
                eye[2] - hit.point[2],
            ])
        } else {
            [0.0; 3]
        };
        let (mut diffuse, mut specular) = (AMBIENT, 0.0);
        for l in &room.lights {
            let to = [
                l.at[0] - hit.point[0],
                l.at[1] - hit.point[1],
                l.at[2] - hit.point[2],
            ];
            let dist2 = dot(to, to);
            let dir = unit(to);
            let cos = dot(n, dir);
            if cos <= 0.0 {
                continue;
            }
            let shade = if shadow.is_some_and(|s| s(hit.point, l.at)) {
                1.0 - SHADOW_DEPTH
            } else {
                1.0
            };
            let e = shade * l.intensity / (1.0 + dist2 / 4.0);
            diffuse += e * cos;
            if glossy {
                let half = unit([dir[0] + view[0], dir[1] + view[1], dir[2] + view[2]]);
                specular += e * powi(dot(n, half).max(0.0), shininess);
            }
        }
        albedo.map(|a| a * diffuse + spec * specular)
    }
}

/// `x` to a positive integer power by repeated squaring: the multiplications,
/// in their order, of the runtime library's `powi` (`__powidf2`) that the
/// renderer used, without the call.
#[inline]
fn powi(mut x: f64, n: i32) -> f64 {
    debug_assert!(n > 0);
    let (mut p, mut r) = (n as u32, 1.0);
    loop {
        if p & 1 != 0 {
            r *= x;
        }
        p >>= 1;
        if p == 0 {
            return r;
        }
        x *= x;
    }
}

/// Share of a light the drone's body blocks where it casts its shadow
/// (lamps are not points; the shadow is soft).
const SHADOW_DEPTH: f64 = 0.6;

/// Radiance leaving a hit towards the eye at `eye`, before exposure (the
/// room's [`Shading`] built for this one hit; a renderer builds it once).
pub fn radiance(
    room: &Room,
    hit: &Hit,
    eye: V3,
    seed: u64,
    shadow: Option<&dyn Fn(V3, V3) -> bool>,
) -> Rgb {
    Shading::new(room).radiance(hit, eye, seed, shadow)
}

#[cfg(test)]
mod tests {
    use super::powi;

    #[test]
    fn powi_matches_the_runtime_library() {
        for (i, x) in [0.0, 0.3, 0.731, 0.99999, 1.0, 0.123456789]
            .iter()
            .enumerate()
        {
            for n in [1, 2, 7, 10, 20, 30, 60, 80] {
                let want = std::hint::black_box::<f64>(*x).powi(std::hint::black_box(n));
                assert_eq!(powi(*x, n).to_bits(), want.to_bits(), "case {i}: {x}^{n}");
            }
        }
    }
}
