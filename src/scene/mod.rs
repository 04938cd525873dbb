//! The scene renderer: indoor rooms (from TOML or a seed) seen by the
//! AR.Drone 2's front and bottom cameras along a path, with exact floor
//! labels, written in the dataset layout. Deterministic: the same room,
//! seed and path give the same bytes.

pub mod decor;
mod furniture;
pub mod geometry;
pub mod noise;
pub mod path;
pub mod render;
pub mod room;
pub mod room_source;
pub mod rooms;
pub mod shade;
pub mod walkers;

use crate::camera::Attitude;
use crate::error::{Error, Result};
use crate::frame::{save_mask, save_rgb};
use path::{poses, PathKind, Pose};
use room::Room;
use std::path::Path;

/// The built-in default scenes: room file stem in fixtures/rooms/ and flight height.
pub const DEFAULT_SCENES: [(&str, f64); 3] = [
    ("dark-carpet", 0.5),
    ("patchwork", 1.5),
    ("tiled-corridor", 0.5),
];
/// Seed of the built-in default scenes.
pub const DEFAULT_SEED: u64 = 2016;
/// Frames per built-in default scene.
pub const DEFAULT_FRAMES: u32 = 8;
/// The most frames one sequence renders (an hour at 30 fps is 108000).
pub const MAX_FRAMES: u32 = 100_000;
/// Frame size of the built-in default scenes (half the AR.Drone 2's 640x360 streams, to keep the repository small).
pub const DEFAULT_SIZE: (u32, u32) = (320, 180);

impl SceneSpec {
    /// The spec of a built-in default scene, from its room file.
    pub fn default_scene(rooms: &Path, name: &str, height: f64) -> Result<SceneSpec> {
        Ok(SceneSpec {
            room: Room::load(&rooms.join(format!("{name}.toml")))?,
            seed: DEFAULT_SEED,
            frames: DEFAULT_FRAMES,
            height,
            path: PathKind::Walk,
            front_size: DEFAULT_SIZE,
            bottom_size: DEFAULT_SIZE,
            tilt_deg: 0.0,
        })
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct SceneSpec {
    /// The room.
    pub room: Room,
    /// Seed of the textures and sensor noise.
    pub seed: u64,
    /// Frames.
    pub frames: u32,
    /// Flight height, metres.
    pub height: f64,
    /// Path.
    pub path: PathKind,
    /// Front frame size (AR.Drone 2 stream: 640x360).
    pub front_size: (u32, u32),
    /// Bottom frame size (AR.Drone 2 stream: 640x360, from a 320x240 sensor).
    pub bottom_size: (u32, u32),
    /// Tilt of the body and its cameras, degrees: 0 keeps them level;
    /// otherwise each frame's pitch and roll are drawn uniformly from
    /// ±`tilt_deg` (0..=30), as a drone accelerating and braking shows them.
    pub tilt_deg: f64,
}

/// The largest `SceneSpec::tilt_deg`.
pub const MAX_TILT_DEG: f64 = 30.0;

/// Frame `k`'s attitude at tilt `tilt_deg` from `seed`: pitch, then roll,
/// uniform in ±tilt (exactly level at tilt 0).
fn tilted(seed: u64, k: usize, tilt_deg: f64) -> Attitude {
    if tilt_deg == 0.0 {
        return Attitude::default();
    }
    let mut rng = room::Rng::new(seed ^ 0x7117_0000 ^ ((k as u64 + 1) << 32));
    // In thousandths of a degree, as frames.csv writes them, so that a
    // reader of the file gets the attitude the frame was rendered at.
    let mut angle = || ((rng.range(-tilt_deg, tilt_deg) * 1000.0).round() / 1000.0).to_radians();
    let pitch = angle();
    Attitude {
        pitch,
        roll: angle(),
    }
}

use crate::files::{make_dir, write_text as write};

/// One rendered pair of the first built-in room (compiled in), at the
/// given sizes, frame `k` of its walk: for benchmarks and tests that
/// need a realistic frame without files.
pub fn render_default(
    k: u32,
    front_size: (u32, u32),
    bottom_size: (u32, u32),
) -> Result<render::Rendered> {
    let room: Room = toml::from_str(include_str!("../../fixtures/rooms/dark-carpet.toml"))
        .map_err(|e| Error::param("room", e.to_string()))?;
    let world = geometry::World::new(&room);
    let pose =
        poses(&room, PathKind::Walk, DEFAULT_FRAMES, 0.5)[k as usize % DEFAULT_FRAMES as usize];
    Ok(render::render(
        &room,
        &world,
        &pose,
        front_size,
        bottom_size,
        DEFAULT_SEED,
        DEFAULT_SEED ^ ((k as u64 + 1) << 20),
    ))
}

/// Renders a sequence into `out` (front/, bottom/, label/, frames.csv,
/// room.toml), calling `progress` after each frame.
pub fn write_sequence(spec: &SceneSpec, out: &Path, mut progress: impl FnMut(u32)) -> Result<()> {
    if !(1..=MAX_FRAMES).contains(&spec.frames) {
        return Err(Error::param(
            "frames",
            format!("{}: 1..={MAX_FRAMES} frames", spec.frames),
        ));
    }
    for (w, h) in [spec.front_size, spec.bottom_size] {
        crate::frame::check_size(w, h)?;
    }
    spec.room.validate().map_err(|r| Error::param("room", r))?;
    if !(0.0..=MAX_TILT_DEG).contains(&spec.tilt_deg) {
        return Err(Error::param(
            "tilt",
            format!("{} degrees: 0..={MAX_TILT_DEG}", spec.tilt_deg),
        ));
    }
    if !(0.1..=5.0).contains(&spec.height) || spec.height >= spec.room.size[2] - 0.1 {
        return Err(Error::param(
            "height",
            format!("{} m: 0.1..5 m and under the ceiling", spec.height),
        ));
    }
    for sub in ["front", "bottom", "label"] {
        make_dir(&out.join(sub))?;
    }
    let world = geometry::World::new(&spec.room);
    let mut csv = String::from("frame,time_s,x_m,y_m,height_m,yaw_deg,pitch_deg,roll_deg\n");
    for (k, pose) in poses(&spec.room, spec.path, spec.frames, spec.height)
        .into_iter()
        .enumerate()
    {
        let pose = &Pose {
            attitude: tilted(spec.seed, k, spec.tilt_deg),
            ..pose
        };
        let name = format!("{:06}", k + 1);
        let r = render::render(
            &spec.room,
            &world,
            pose,
            spec.front_size,
            spec.bottom_size,
            spec.seed,
            spec.seed ^ ((k as u64 + 1) << 20),
        );
        save_rgb(&out.join(format!("front/{name}.png")), &r.front.to_rgb())?;
        save_rgb(&out.join(format!("bottom/{name}.png")), &r.bottom.to_rgb())?;
        save_mask(
            &out.join(format!("label/{name}.png")),
            r.front.width,
            r.front.height,
            &r.label,
        )?;
        csv += &format!(
            "{name},{:.4},{:.4},{:.4},{:.4},{:.3},{:.3},{:.3}\n",
            k as f64 / path::FRAME_RATE,
            pose.x,
            pose.y,
            pose.height,
            pose.yaw_deg,
            pose.attitude.pitch.to_degrees(),
            pose.attitude.roll.to_degrees()
        );
        progress(k as u32 + 1);
    }
    write(&out.join("frames.csv"), &csv)?;
    let room = toml::to_string(&spec.room).map_err(|e| Error::param("room", e.to_string()))?;
    write(
        &out.join("room.toml"),
        &format!(
            "# The room this sequence was rendered from (seed {}).\n{room}",
            spec.seed
        ),
    )?;
    Ok(())
}
