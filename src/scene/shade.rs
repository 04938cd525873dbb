//! Surface appearance: the floor's procedural textures, walls with
//! skirting and doors, the ceiling with its lamps, and Lambert plus
//! Blinn-Phong lighting from the room's point lights (no cast shadows
//! except the drone's own in the bottom image).

use super::decor;
use super::geometry::{dot, unit, Hit, Surface, V3};
use super::noise;
use super::room::{FloorKind, Rgb, Room};

const AMBIENT: f64 = 0.35;

/// Albedo and glossiness (specular weight, integer exponent) of a hit.
fn material(room: &Room, hit: &Hit, seed: u64) -> (Rgb, f64, f64) {
    let [x, y, z] = hit.point;
    match hit.surface {
        Surface::Floor => floor(room, seed, x, y),
        Surface::Ceiling => (room.ceiling, 0.0, 1.0),
        Surface::Wall(i) => {
            let walls = &room.walls;
            let paint = walls.colours[i.min(walls.colours.len() - 1)];
            let name = ["north", "east", "south", "west"][i];
            let along = if i % 2 == 0 { x } else { y };
            for door in walls.doors.iter().filter(|d| d.wall == name) {
                let edge = (along - door.at).abs();
                if edge < door.width / 2.0 && z < door.height {
                    let frame = edge > door.width / 2.0 - 0.05 || z > door.height - 0.05;
                    let c = if frame {
                        door.colour.map(|v| v * 0.7)
                    } else {
                        door.colour
                    };
                    return (c, 0.05, 20.0);
                }
            }
            if let Some(look) = decor::wall_feature(walls, name, along, z, seed) {
                return look;
            }
            if z < walls.skirting {
                return (walls.skirting_colour, 0.05, 20.0);
            }
            let k = 1.0 + 0.02 * noise::value(seed ^ 0x3a11, along, z, 0.5);
            (paint.map(|v| (v * k).min(1.0)), 0.0, 1.0)
        }
        Surface::Obstacle(colour) => {
            let k = 1.0 + 0.04 * noise::value(seed ^ 0x0b57, x + y, z, 0.1);
            (colour.map(|v| (v * k).min(1.0)), 0.1, 30.0)
        }
        Surface::Partition(paint) => {
            let along = if hit.normal[0].abs() > 0.5 { y } else { x };
            decor::partition(&room.walls, paint, along, z, seed)
        }
    }
}

fn floor(room: &Room, seed: u64, u: f64, v: f64) -> (Rgb, f64, f64) {
    let f = &room.floor;
    if let Some(look) = decor::rug(f, seed, u, v) {
        return look;
    }
    let fine = noise::signed(
        seed ^ 0xf1,
        noise::floor_i(u * 250.0),
        noise::floor_i(v * 250.0),
        0,
    );
    let blotch = noise::value(seed ^ 0xb1, u, v, 0.4);
    let tint = |c: Rgb, k: f64| c.map(|x| (x * k).clamp(0.0, 1.0));
    match f.kind {
        FloorKind::Carpet => (tint(f.colour, 1.0 + 0.18 * fine + 0.12 * blotch), 0.0, 1.0),
        FloorKind::Tiles => {
            let (gu, gv) = ((u / f.scale).rem_euclid(1.0), (v / f.scale).rem_euclid(1.0));
            let grout = 0.012 / f.scale;
            if gu < grout || gv < grout {
                (f.colour2, 0.05, 10.0)
            } else {
                let cell = noise::signed(
                    seed ^ 0x7e,
                    noise::floor_i(u / f.scale),
                    noise::floor_i(v / f.scale),
                    1,
                );
                (tint(f.colour, 1.0 + 0.04 * cell + 0.03 * fine), 0.5, 60.0)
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
            (c, 0.2, 30.0)
        }
        FloorKind::Linoleum => (tint(f.colour, 1.0 + 0.05 * blotch + 0.03 * fine), 0.8, 80.0),
        FloorKind::Patchwork => {
            let region = noise::value(seed ^ 0xc3, u, v, f.scale) > 0.0;
            let base = if region { f.colour } else { f.colour2 };
            (tint(base, 1.0 + 0.08 * fine + 0.06 * blotch), 0.05, 10.0)
        }
        FloorKind::Pattern => decor::pattern(f, fine, u, v),
        FloorKind::Polished => decor::polished(f, seed, fine, u, v),
    }
}

/// Share of a light the drone's body blocks where it casts its shadow
/// (lamps are not points; the shadow is soft).
const SHADOW_DEPTH: f64 = 0.6;

/// Radiance leaving a hit towards the eye at `eye`, before exposure.
pub fn radiance(
    room: &Room,
    hit: &Hit,
    eye: V3,
    seed: u64,
    shadow: Option<&dyn Fn(V3, V3) -> bool>,
) -> Rgb {
    // Lamps: bright discs in the ceiling.
    if hit.surface == Surface::Ceiling {
        for l in &room.lights {
            let (dx, dy) = (hit.point[0] - l.at[0], hit.point[1] - l.at[1]);
            if dx * dx + dy * dy < 0.04 {
                return [3.0 * l.intensity; 3];
            }
        }
    }
    let (albedo, spec, shininess) = material(room, hit, seed);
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
            specular += e * dot(n, half).max(0.0).powi(shininess as i32);
        }
    }
    albedo.map(|a| a * diffuse + spec * specular)
}
