//! What is painted on a room's surfaces rather than built: windows and
//! pictures on the walls, rugs on the floor, and the two patterned floor
//! kinds (`pattern`, `polished`). Their descriptions, checks and looks.

use super::noise;
use super::room::{FloorSpec, Rgb, Room, WallSpec};
use serde::{Deserialize, Serialize};

/// A window in an outer wall: its glass is drawn bright (daylight), its
/// frame in `colour`. Its light, if any, is one of the room's lights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Which wall: north, south, east or west.
    pub wall: String,
    /// Centre along the wall, metres.
    pub at: f64,
    /// Width, metres.
    pub width: f64,
    /// Height of the sill above the floor, metres.
    #[serde(default = "default_sill")]
    pub sill: f64,
    /// Height of the glass and frame, metres.
    #[serde(default = "default_window_height")]
    pub height: f64,
    /// Frame colour.
    #[serde(default = "default_frame")]
    pub colour: Rgb,
}

fn default_sill() -> f64 {
    0.9
}
fn default_window_height() -> f64 {
    1.2
}
fn default_frame() -> Rgb {
    [0.85, 0.85, 0.82]
}

/// A framed picture on a wall: blocks of two colours inside a dark frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Picture {
    /// Which wall: north, south, east or west.
    pub wall: String,
    /// Centre along the wall, metres.
    pub at: f64,
    /// Height of its centre above the floor, metres.
    pub z: f64,
    /// Width and height, metres.
    pub size: [f64; 2],
    /// Main colour.
    pub colour: Rgb,
    /// Second colour.
    pub colour2: Rgb,
}

/// A rug on the floor: `colour` with a border of `colour2`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rug {
    /// Centre, metres.
    pub at: [f64; 2],
    /// Width (x) and depth (y), metres.
    pub size: [f64; 2],
    /// Main colour.
    pub colour: Rgb,
    /// Border colour.
    pub colour2: Rgb,
    /// Border width, metres (0: none).
    #[serde(default)]
    pub border: f64,
}

const WALLS: [&str; 4] = ["north", "south", "east", "west"];

fn colour_ok(c: &Rgb) -> bool {
    c.iter().all(|v| (0.0..=1.0).contains(v))
}

fn within(v: f64, lo: f64, hi: f64) -> bool {
    v.is_finite() && v >= lo && v <= hi
}

/// Checks the windows, pictures and rugs of a room (the error names the field).
pub fn validate(room: &Room) -> Result<(), String> {
    let [w, d, h] = room.size;
    let walls = &room.walls;
    if walls.windows.len() > 100 || walls.pictures.len() > 100 || room.floor.rugs.len() > 100 {
        return Err("at most 100 windows, 100 pictures and 100 rugs".into());
    }
    for (i, win) in walls.windows.iter().enumerate() {
        if !WALLS.contains(&win.wall.as_str()) {
            return Err(format!(
                "walls.windows[{i}].wall `{}`: north, south, east or west",
                win.wall
            ));
        }
        let ok = within(win.at, 0.0, 100.0)
            && within(win.width, 0.05, 100.0)
            && within(win.sill, 0.0, h)
            && within(win.height, 0.05, 20.0)
            && colour_ok(&win.colour);
        if !ok {
            return Err(format!(
                "walls.windows[{i}]: at 0..100 m, width 0.05..100 m, sill 0..{h} m, height 0.05..20 m, colour 0..1"
            ));
        }
    }
    for (i, p) in walls.pictures.iter().enumerate() {
        if !WALLS.contains(&p.wall.as_str()) {
            return Err(format!(
                "walls.pictures[{i}].wall `{}`: north, south, east or west",
                p.wall
            ));
        }
        let ok = within(p.at, 0.0, 100.0)
            && within(p.z, 0.0, h)
            && p.size.iter().all(|&s| within(s, 0.05, 20.0))
            && colour_ok(&p.colour)
            && colour_ok(&p.colour2);
        if !ok {
            return Err(format!(
                "walls.pictures[{i}]: at 0..100 m, z 0..{h} m, size 0.05..20 m, colours 0..1"
            ));
        }
    }
    for (i, r) in room.floor.rugs.iter().enumerate() {
        let ok = within(r.at[0], 0.0, w)
            && within(r.at[1], 0.0, d)
            && r.size.iter().all(|&s| within(s, 0.05, 100.0))
            && within(r.border, 0.0, 10.0)
            && colour_ok(&r.colour)
            && colour_ok(&r.colour2);
        if !ok {
            return Err(format!(
                "floor.rugs[{i}]: at inside the room, size 0.05..100 m, border 0..10 m, colours 0..1"
            ));
        }
    }
    Ok(())
}

/// Window glass: brighter than any paint, a little blue (daylight).
const GLASS: Rgb = [1.5, 1.6, 1.8];
/// Width of window and picture frames, metres.
const FRAME: f64 = 0.05;

/// The look (albedo, specular weight, exponent) of a window or picture on
/// wall `name` at `along` metres and height `z`, if one is there.
pub fn wall_feature(
    walls: &WallSpec,
    name: &str,
    along: f64,
    z: f64,
    seed: u64,
) -> Option<(Rgb, f64, f64)> {
    for win in walls.windows.iter().filter(|w| w.wall == name) {
        let edge = (along - win.at).abs();
        if edge < win.width / 2.0 && z > win.sill && z < win.sill + win.height {
            let frame = edge > win.width / 2.0 - FRAME
                || z < win.sill + FRAME
                || z > win.sill + win.height - FRAME
                || edge < FRAME / 2.0;
            return Some(if frame {
                (win.colour, 0.1, 20.0)
            } else {
                (GLASS, 0.3, 60.0)
            });
        }
    }
    for p in walls.pictures.iter().filter(|p| p.wall == name) {
        let (u, v) = (along - p.at, z - p.z);
        let (hw, hh) = (p.size[0] / 2.0, p.size[1] / 2.0);
        if u.abs() < hw && v.abs() < hh {
            if u.abs() > hw - FRAME * 0.6 || v.abs() > hh - FRAME * 0.6 {
                return Some((p.colour2.map(|c| c * 0.3), 0.2, 30.0));
            }
            let cell = (hw.min(hh) / 2.0).max(0.05);
            let k = noise::value(seed ^ 0x9c7, u + 10.0 * p.at, v, cell);
            let c = if k > 0.0 { p.colour } else { p.colour2 };
            return Some((c, 0.15, 40.0));
        }
    }
    None
}

/// The look of a rug at floor point (u, v), if one lies there.
pub fn rug(floor: &FloorSpec, seed: u64, u: f64, v: f64) -> Option<(Rgb, f64, f64)> {
    for r in &floor.rugs {
        let (du, dv) = ((u - r.at[0]).abs(), (v - r.at[1]).abs());
        let (hw, hd) = (r.size[0] / 2.0, r.size[1] / 2.0);
        if du < hw && dv < hd {
            let base = if du > hw - r.border || dv > hd - r.border {
                r.colour2
            } else {
                r.colour
            };
            let fine = noise::signed(
                seed ^ 0x5a6,
                noise::floor_i(u * 200.0),
                noise::floor_i(v * 200.0),
                0,
            );
            return Some((
                base.map(|c| (c * (1.0 + 0.15 * fine)).clamp(0.0, 1.0)),
                0.0,
                1.0,
            ));
        }
    }
    None
}

/// Patterned carpet: diamonds of the two colours, `scale` metres across, with fibre.
pub fn pattern(floor: &FloorSpec, fine: f64, u: f64, v: f64) -> (Rgb, f64, f64) {
    let (a, b) = ((u + v) / floor.scale, (u - v) / floor.scale);
    let ring = (a.rem_euclid(1.0) - 0.5).abs() + (b.rem_euclid(1.0) - 0.5).abs();
    let base = if ring < 0.35 || (noise::floor_i(a) + noise::floor_i(b)) % 3 == 0 {
        floor.colour2
    } else {
        floor.colour
    };
    (
        base.map(|c| (c * (1.0 + 0.18 * fine)).clamp(0.0, 1.0)),
        0.0,
        1.0,
    )
}

/// Polished stone tiles: `scale`-metre tiles, thin grout, veins, strong gloss.
pub fn polished(floor: &FloorSpec, seed: u64, fine: f64, u: f64, v: f64) -> (Rgb, f64, f64) {
    let (gu, gv) = (
        (u / floor.scale).rem_euclid(1.0),
        (v / floor.scale).rem_euclid(1.0),
    );
    let grout = 0.004 / floor.scale;
    if gu < grout || gv < grout {
        return (floor.colour2, 0.1, 10.0);
    }
    let vein = noise::value(seed ^ 0x3ab, u * 1.7 + v, v * 0.6, 0.25).abs();
    let k = if vein < 0.04 { 0.8 } else { 1.0 + 0.02 * fine };
    (floor.colour.map(|c| (c * k).clamp(0.0, 1.0)), 0.9, 120.0)
}

/// An interior wall's look: the skirting below `walls.skirting`, else its
/// paint with the outer walls' faint mottling.
pub fn partition(walls: &WallSpec, paint: Rgb, along: f64, z: f64, seed: u64) -> (Rgb, f64, f64) {
    if z < walls.skirting {
        return (walls.skirting_colour, 0.05, 20.0);
    }
    let k = 1.0 + 0.02 * noise::value(seed ^ 0x3a11, along, z, 0.5);
    (paint.map(|v| (v * k).min(1.0)), 0.0, 1.0)
}
