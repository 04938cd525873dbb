//! Room descriptions: floor, walls, doors, obstacles, lights and the two
//! cameras' processing, from a TOML file or generated from a seed.

pub use super::decor::{Picture, Rug, Window};
use super::walkers::Walker;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Linear RGB reflectance or light colour, 0..1 per channel.
pub type Rgb = [f64; 3];

/// The floor's material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FloorKind {
    /// Carpet: fine fibre noise and blotches.
    Carpet,
    /// Square tiles with grout lines; glossy.
    Tiles,
    /// Wood planks along x with grain.
    Wood,
    /// Linoleum: smooth, strongly glossy.
    Linoleum,
    /// Regions of two colours that change abruptly (thesis figure C-3).
    Patchwork,
    /// Patterned carpet: a repeating diamond motif of the two colours
    /// (`scale`: the motif's size) with fibre noise.
    Pattern,
    /// Large polished stone tiles: very glossy, faint veins, thin grout.
    Polished,
}

/// The floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloorSpec {
    /// Material.
    pub kind: FloorKind,
    /// Main colour.
    pub colour: Rgb,
    /// Second colour: grout, the other patchwork region, plank variation.
    #[serde(default = "default_colour2")]
    pub colour2: Rgb,
    /// Tile, plank or patch size in metres.
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Rugs lying on the floor (still floor for the label).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rugs: Vec<Rug>,
}

fn default_colour2() -> Rgb {
    [0.3, 0.3, 0.3]
}
fn default_scale() -> f64 {
    0.3
}

/// A door in a wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Door {
    /// Which wall: north (y = depth), south (y = 0), east (x = width), west (x = 0).
    pub wall: String,
    /// Position of the door's centre along the wall, metres.
    pub at: f64,
    /// Width, metres.
    #[serde(default = "default_door_width")]
    pub width: f64,
    /// Height, metres.
    #[serde(default = "default_door_height")]
    pub height: f64,
    /// Colour.
    pub colour: Rgb,
}

fn default_door_width() -> f64 {
    0.9
}
fn default_door_height() -> f64 {
    2.05
}

/// The walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Paint colour of the north, east, south and west walls (one colour: all four).
    pub colours: Vec<Rgb>,
    /// Height of the skirting board, metres (0: none).
    #[serde(default)]
    pub skirting: f64,
    /// Skirting colour.
    #[serde(default = "default_colour2")]
    pub skirting_colour: Rgb,
    /// Doors.
    #[serde(default)]
    pub doors: Vec<Door>,
    /// Windows (drawn bright: daylight).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub windows: Vec<Window>,
    /// Pictures hanging on the walls.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pictures: Vec<Picture>,
}

/// The kinds of obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleKind {
    /// An axis-aligned box.
    Box,
    /// A vertical cylinder.
    Cylinder,
    /// Four legs, a seat and a back.
    Chair,
    /// Four legs and a top.
    Table,
    /// A pot and a round crown of leaves.
    Plant,
    /// A bookcase: sides, top, back and open shelves, open to its front.
    Shelf,
    /// A sofa: a base with a seat, a back and two arms.
    Sofa,
    /// A desk: a top at `size[2]` on two side panels, a chair pushed in at its front.
    Desk,
    /// A waste bin: an open-topped cylinder (diameter the width).
    Bin,
    /// A floor lamp: a base, a thin pole and a shade at the top.
    Lamp,
    /// A standing person: legs, body, arms and head (`size[2]` tall).
    Person,
    /// An interior wall from the floor to `size[2]`: drawn as a wall (the
    /// walls' first colour is its usual paint, with the skirting).
    Partition,
    /// A doorway in a partition: the footprint is the opening, `size[2]`
    /// its height; the wall above it (the lintel) reaches the ceiling.
    Doorway,
}

impl ObstacleKind {
    /// The kind's name in room files and reports (`partition`, `shelf`, ...).
    pub fn name(self) -> String {
        format!("{self:?}").to_lowercase()
    }

    /// Whether the kind is part of the building (partition, doorway's lintel) rather than furniture.
    pub fn is_wall(self) -> bool {
        matches!(self, ObstacleKind::Partition | ObstacleKind::Doorway)
    }
}

/// The side an obstacle's front faces (a chair's or sofa's back is on the
/// opposite side, a shelf's open side is its front).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Facing {
    /// Towards +y.
    North,
    /// Towards +x.
    East,
    /// Towards -y (the default: the back towards +y).
    #[default]
    South,
    /// Towards -x.
    West,
}

impl Facing {
    /// Whether it is the default, south (left out of room files).
    pub fn is_south(&self) -> bool {
        *self == Facing::South
    }

    /// The unit vector it points along on the floor.
    pub fn dir(self) -> [f64; 2] {
        match self {
            Facing::North => [0.0, 1.0],
            Facing::East => [1.0, 0.0],
            Facing::South => [0.0, -1.0],
            Facing::West => [-1.0, 0.0],
        }
    }
}

/// One obstacle standing on the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Kind.
    pub kind: ObstacleKind,
    /// Centre on the floor, metres.
    pub at: [f64; 2],
    /// Width (x), depth (y) and height, metres; a cylinder's diameter is the width.
    pub size: [f64; 3],
    /// Colour.
    pub colour: Rgb,
    /// Where its front faces (chairs, sofas, shelves, desks, people); south if left out.
    #[serde(default, skip_serializing_if = "Facing::is_south")]
    pub facing: Facing,
}

/// A point light.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    /// Position, metres.
    pub at: [f64; 3],
    /// Strength (1 lights a surface 2 m below it to about full white).
    pub intensity: f64,
}

/// A camera's processing: exposure, white balance, noise, blur.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSpec {
    /// Auto-exposure target: mean luminance after exposure (0..1, linear).
    pub exposure_target: f64,
    /// Per-channel white balance gains.
    pub white_balance: Rgb,
    /// Sensor noise, standard deviation in 8-bit steps.
    pub noise: f64,
    /// Blur radius: 0 none, 1 a 3x3 binomial filter.
    pub blur: u32,
}

impl CameraSpec {
    /// Checks exposure, white balance, noise and blur (the error names the field).
    pub fn validate(&self) -> std::result::Result<(), String> {
        if !(self.exposure_target > 0.0 && self.exposure_target <= 1.0) {
            return Err(format!(
                "exposure_target {}: must be in (0, 1]",
                self.exposure_target
            ));
        }
        if !self.white_balance.iter().all(|g| *g > 0.0 && *g <= 10.0) {
            return Err(format!(
                "white_balance {:?}: gains in (0, 10]",
                self.white_balance
            ));
        }
        if !(self.noise.is_finite() && (0.0..=64.0).contains(&self.noise)) {
            return Err(format!("noise {}: 0..64 steps", self.noise));
        }
        if self.blur > 1 {
            return Err(format!("blur {}: 0 or 1", self.blur));
        }
        Ok(())
    }
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            exposure_target: 0.22,
            white_balance: [1.0, 1.0, 1.0],
            noise: 1.5,
            blur: 1,
        }
    }
}

/// A room.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// Width (x), depth (y) and height (z), metres.
    pub size: [f64; 3],
    /// The floor.
    pub floor: FloorSpec,
    /// The walls.
    pub walls: WallSpec,
    /// Ceiling colour.
    #[serde(default = "default_ceiling")]
    pub ceiling: Rgb,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Lights (at least one).
    pub lights: Vec<Light>,
    /// The front camera's processing.
    #[serde(default)]
    pub front_camera: CameraSpec,
    /// The bottom camera's processing.
    #[serde(default = "default_bottom_camera")]
    pub bottom_camera: CameraSpec,
    /// People walking to and fro (see [`Room::at`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walkers: Vec<Walker>,
}

/// The ceiling colour of a room file that gives none.
pub fn default_ceiling() -> Rgb {
    [0.85, 0.85, 0.85]
}

/// The bottom camera of a room file that gives none.
pub fn default_bottom_camera() -> CameraSpec {
    CameraSpec {
        exposure_target: 0.3,
        white_balance: [0.95, 1.0, 1.08],
        noise: 2.0,
        blur: 1,
    }
}

fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::Dataset {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

impl Room {
    /// Reads and checks a room file.
    pub fn load(path: &Path) -> Result<Room> {
        let text = crate::files::read_text(path)?;
        Room::parse(&text).map_err(|r| bad(path, r))
    }

    /// Parses and checks the text of a room file.
    pub fn parse(text: &str) -> std::result::Result<Room, String> {
        let room: Room =
            toml::from_str(text).map_err(|e| e.to_string().trim().replace('\n', " "))?;
        room.validate()?;
        Ok(room)
    }

    /// Checks sizes, colours and positions.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let [w, d, h] = self.size;
        if !(w >= 1.0 && d >= 1.0 && h >= 1.0 && w <= 100.0 && d <= 100.0 && h <= 20.0) {
            return Err(format!(
                "size {:?}: each side must be 1..100 m (height 1..20 m)",
                self.size
            ));
        }
        let colour_ok = |c: &Rgb| c.iter().all(|v| (0.0..=1.0).contains(v));
        if !colour_ok(&self.floor.colour)
            || !colour_ok(&self.floor.colour2)
            || !colour_ok(&self.ceiling)
        {
            return Err("colours must be 0..1 per channel".into());
        }
        if !(self.floor.scale > 0.01 && self.floor.scale < 10.0) {
            return Err(format!(
                "floor.scale {} must be 0.01..10 m",
                self.floor.scale
            ));
        }
        if self.walls.colours.is_empty()
            || self.walls.colours.len() > 4
            || !self.walls.colours.iter().all(colour_ok)
        {
            return Err("walls.colours: one to four colours in 0..1".into());
        }
        for door in &self.walls.doors {
            if !["north", "south", "east", "west"].contains(&door.wall.as_str()) {
                return Err(format!(
                    "door wall `{}`: north, south, east or west",
                    door.wall
                ));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if !(o.at[0] >= 0.0 && o.at[0] <= w && o.at[1] >= 0.0 && o.at[1] <= d) {
                return Err(format!("obstacles[{i}].at {:?} is outside the room", o.at));
            }
            if !o.size.iter().all(|&s| s > 0.0 && s < 20.0) || !colour_ok(&o.colour) {
                return Err(format!("obstacles[{i}]: sizes 0..20 m and colours 0..1"));
            }
            if o.kind == ObstacleKind::Doorway && o.size[2] >= h {
                return Err(format!(
                    "obstacles[{i}].size {:?}: a doorway's height must be under the ceiling ({h} m)",
                    o.size
                ));
            }
        }
        super::decor::validate(self)?;
        super::walkers::validate(self)?;
        if self.lights.is_empty() || self.lights.len() > 64 {
            return Err("lights: one to 64 lights".into());
        }
        for (i, l) in self.lights.iter().enumerate() {
            let inside = l.at[0] >= -1.0
                && l.at[0] <= w + 1.0
                && l.at[1] >= -1.0
                && l.at[1] <= d + 1.0
                && l.at[2] >= 0.0
                && l.at[2] <= h + 1.0;
            if !inside {
                return Err(format!(
                    "lights[{i}].at {:?}: within a metre of the room, not below the floor",
                    l.at
                ));
            }
            if !(l.intensity > 0.0 && l.intensity <= 100.0) {
                return Err(format!(
                    "lights[{i}].intensity {}: must be in (0, 100]",
                    l.intensity
                ));
            }
        }
        for (name, c) in [
            ("front_camera", &self.front_camera),
            ("bottom_camera", &self.bottom_camera),
        ] {
            c.validate().map_err(|reason| format!("{name}.{reason}"))?;
        }
        if self.obstacles.len() > 1000 || self.walls.doors.len() > 100 {
            return Err("at most 1000 obstacles and 100 doors".into());
        }
        for (i, door) in self.walls.doors.iter().enumerate() {
            let sane = (0.0..=100.0).contains(&door.at)
                && door.width > 0.0
                && door.width <= 100.0
                && door.height > 0.0
                && door.height <= 20.0;
            if !sane || !colour_ok(&door.colour) {
                return Err(format!(
                    "walls.doors[{i}]: at 0..100 m along its wall, width 0..100 m, height 0..20 m, colour 0..1"
                ));
            }
        }
        let skirting_ok = self.walls.skirting.is_finite()
            && (0.0..=1.0).contains(&self.walls.skirting)
            && colour_ok(&self.walls.skirting_colour);
        if !skirting_ok {
            return Err(format!(
                "walls.skirting {}: 0..1 m, its colour 0..1",
                self.walls.skirting
            ));
        }
        Ok(())
    }
}

/// SplitMix64 step: a deterministic stream of numbers from a seed.
pub struct Rng(u64);

impl Rng {
    /// A stream from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x005E_ED0F_600D)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// One of the items.
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next_u64() % items.len() as u64) as usize]
    }
}

/// A grey from `lo..hi` with a slight warm or cool tint.
/// A floor kind's main colour, second colour and scale, drawn from `rng`
/// (both generators draw them so; version 1 never picks pattern or polished).
pub fn floor_colours(rng: &mut Rng, kind: FloorKind) -> (Rgb, Rgb, f64) {
    match kind {
        FloorKind::Carpet => (grey(rng, 0.05, 0.35), grey(rng, 0.2, 0.4), 0.3),
        FloorKind::Tiles => (
            grey(rng, 0.55, 0.85),
            grey(rng, 0.25, 0.4),
            rng.range(0.3, 0.6),
        ),
        FloorKind::Wood => (
            [
                rng.range(0.35, 0.55),
                rng.range(0.22, 0.35),
                rng.range(0.1, 0.2),
            ],
            [0.3, 0.18, 0.1],
            0.15,
        ),
        FloorKind::Linoleum => (
            [
                rng.range(0.1, 0.6),
                rng.range(0.1, 0.6),
                rng.range(0.1, 0.6),
            ],
            [0.3, 0.3, 0.3],
            0.3,
        ),
        FloorKind::Patchwork => (
            [0.15, 0.45, 0.2],
            [rng.range(0.3, 0.7), rng.range(0.2, 0.6), 0.25],
            rng.range(1.0, 2.5),
        ),
        FloorKind::Pattern => (
            [
                rng.range(0.1, 0.5),
                rng.range(0.05, 0.3),
                rng.range(0.05, 0.4),
            ],
            grey(rng, 0.3, 0.7),
            rng.range(0.3, 0.8),
        ),
        FloorKind::Polished => (
            grey(rng, 0.6, 0.9),
            grey(rng, 0.3, 0.5),
            rng.range(0.6, 1.0),
        ),
    }
}

pub fn grey(rng: &mut Rng, lo: f64, hi: f64) -> Rgb {
    let k = rng.range(lo, hi);
    let t = rng.range(-0.03, 0.03);
    [k + t, k, k - t]
}

impl Room {
    /// A room generated from a seed: floor kind and colours, wall paint
    /// (sometimes close to the floor's), doors, 3 to 7 obstacles, lights.
    pub fn from_seed(seed: u64) -> Room {
        let mut rng = Rng::new(seed);
        let size = [
            rng.range(4.0, 8.0),
            rng.range(8.0, 14.0),
            rng.range(2.5, 3.2),
        ];
        let kind = rng.pick(&[
            FloorKind::Carpet,
            FloorKind::Tiles,
            FloorKind::Wood,
            FloorKind::Linoleum,
            FloorKind::Patchwork,
        ]);
        let (colour, colour2, scale) = floor_colours(&mut rng, kind);
        // Walls: usually light paint; one room in four close to the floor's colour.
        let wall = if rng.range(0.0, 1.0) < 0.25 {
            colour.map(|c| (c * 1.15 + 0.03).min(1.0))
        } else {
            grey(&mut rng, 0.6, 0.92)
        };
        let accent = grey(&mut rng, 0.5, 0.9);
        let doors = vec![
            Door {
                wall: "north".into(),
                at: rng.range(0.8, size[0] - 0.8),
                width: 0.9,
                height: 2.05,
                colour: [0.45, 0.3, 0.2],
            },
            Door {
                wall: rng.pick(&["east", "west"]).into(),
                at: rng.range(1.0, size[1] - 1.0),
                width: 0.9,
                height: 2.05,
                colour: grey(&mut rng, 0.3, 0.7),
            },
        ];
        let walls = WallSpec {
            colours: vec![wall, wall, wall, accent],
            skirting: rng.pick(&[0.0, 0.08, 0.1]),
            skirting_colour: grey(&mut rng, 0.1, 0.5),
            doors,
            windows: Vec::new(),
            pictures: Vec::new(),
        };
        let count = 3 + (rng.next_u64() % 5) as usize;
        let obstacles = (0..count)
            .map(|_| {
                let kind = rng.pick(&[
                    ObstacleKind::Box,
                    ObstacleKind::Cylinder,
                    ObstacleKind::Chair,
                    ObstacleKind::Table,
                    ObstacleKind::Plant,
                ]);
                let s = match kind {
                    ObstacleKind::Box => [
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.2),
                    ],
                    ObstacleKind::Cylinder => {
                        let d = rng.range(0.2, 0.6);
                        [d, d, rng.range(0.5, 1.8)]
                    }
                    ObstacleKind::Chair => [0.45, 0.45, 0.9],
                    ObstacleKind::Table => [rng.range(0.8, 1.4), rng.range(0.6, 0.9), 0.75],
                    ObstacleKind::Plant => [0.5, 0.5, rng.range(0.8, 1.4)],
                    // Not drawn by version 1.
                    _ => [0.5, 0.5, 0.5],
                };
                let colour = [
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                    rng.range(0.05, 0.9),
                ];
                let at = [rng.range(0.6, size[0] - 0.6), rng.range(2.0, size[1] - 0.6)];
                Obstacle {
                    kind,
                    at,
                    size: s,
                    colour,
                    facing: Facing::South,
                }
            })
            .collect();
        let lights = (0..2)
            .map(|i| Light {
                at: [
                    size[0] * rng.range(0.3, 0.7),
                    size[1] * (0.25 + 0.5 * i as f64),
                    size[2] - 0.05,
                ],
                intensity: rng.range(1.5, 2.5),
            })
            .collect();
        Room {
            size,
            floor: FloorSpec {
                kind,
                colour,
                colour2,
                scale,
                rugs: Vec::new(),
            },
            walls,
            ceiling: grey(&mut rng, 0.75, 0.9),
            obstacles,
            lights,
            front_camera: CameraSpec::default(),
            bottom_camera: CameraSpec {
                white_balance: [rng.range(0.9, 1.0), 1.0, rng.range(1.0, 1.12)],
                ..default_bottom_camera()
            },
            walkers: Vec::new(),
        }
    }
}

impl Room {
    /// The same room with its light, cameras, floor colour and clutter
    /// drawn over wider ranges from a second stream of `seed` (`scene
    /// --wide`), so that a classifier trained on the renders sees what a
    /// real building varies: 1 to 4 lights of intensity 0.6 to 3.5, the
    /// front camera's exposure target 0.12 to 0.38, its white balance
    /// ±15 %, its noise 0.5 to 4 steps and blur on or off, the bottom
    /// camera's exposure 0.18 to 0.42, the floor's colours tinted by up to
    /// ±25 % a channel, and 0 to 4 more obstacles (copies of its own moved
    /// elsewhere). Rooms made without it are unchanged.
    pub fn widen(mut self, seed: u64) -> Room {
        let mut rng = Rng::new(seed ^ 0x0057_1DE5_EED5);
        let [w, d, h] = self.size;
        let lights = 1 + (rng.next_u64() % 4) as usize;
        self.lights = (0..lights)
            .map(|_| Light {
                at: [w * rng.range(0.2, 0.8), d * rng.range(0.15, 0.85), h - 0.05],
                intensity: rng.range(0.6, 3.5),
            })
            .collect();
        self.front_camera = CameraSpec {
            exposure_target: rng.range(0.12, 0.38),
            white_balance: [rng.range(0.85, 1.15), 1.0, rng.range(0.85, 1.15)],
            noise: rng.range(0.5, 4.0),
            blur: (rng.next_u64() % 2) as u32,
        };
        self.bottom_camera.exposure_target = rng.range(0.18, 0.42);
        let tint: [f64; 3] = [
            rng.range(0.75, 1.25),
            rng.range(0.75, 1.25),
            rng.range(0.75, 1.25),
        ];
        for c in 0..3 {
            self.floor.colour[c] = (self.floor.colour[c] * tint[c]).clamp(0.02, 1.0);
            self.floor.colour2[c] = (self.floor.colour2[c] * tint[c]).clamp(0.02, 1.0);
        }
        let more = (rng.next_u64() % 5) as usize;
        for k in 0..more.min(self.obstacles.len()) {
            let mut o = self.obstacles[k].clone();
            o.at = [rng.range(0.6, w - 0.6), rng.range(2.0, d - 0.6)];
            self.obstacles.push(o);
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_and_built_in_rooms_pass_the_checks() {
        for seed in 0..2000 {
            let room = Room::from_seed(seed);
            assert_eq!(room.validate(), Ok(()), "seed {seed}");
            let wide = room.clone().widen(seed);
            assert_eq!(wide.validate(), Ok(()), "seed {seed}, widened");
            assert_eq!((wide.size, &wide.walls), (room.size, &room.walls));
        }
        for text in [
            include_str!("../../fixtures/rooms/dark-carpet.toml"),
            include_str!("../../fixtures/rooms/patchwork.toml"),
            include_str!("../../fixtures/rooms/tiled-corridor.toml"),
            include_str!("../../fixtures/flight/demo-room.toml"),
        ] {
            Room::parse(text).unwrap();
        }
    }

    #[test]
    fn fields_that_mean_nothing_are_named() {
        let base = include_str!("../../fixtures/rooms/dark-carpet.toml");
        for (extra, field) in [
            (
                "[front_camera]\nexposure_target = nan\n",
                "front_camera.exposure_target",
            ),
            ("[bottom_camera]\nnoise = -1.0\n", "bottom_camera.noise"),
            (
                "[[lights]]\nat = [1.0, 1.0, 2.0]\nintensity = 0.0\n",
                "intensity",
            ),
            ("[[lights]]\nat = [nan, 1.0, 2.0]\nintensity = 1.0\n", ".at"),
        ] {
            let err = Room::parse(&format!("{base}\n{extra}")).unwrap_err();
            assert!(err.contains(field), "{field}: {err}");
        }
    }
}
