//! `groundseg scene` and `groundseg fixtures`: rooms rendered into datasets.

use crate::args::{ForceArg, RoomArgs, Size};
use groundseg::files::{OutputDir, OutputKind};
use groundseg::scene::path::PathKind;
use groundseg::scene::room::Room;
use groundseg::scene::rooms::Layout;
use groundseg::scene::{write_sequence, SceneSpec, DEFAULT_SCENES, MAX_FRAMES};
use groundseg::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The texture seed of a room given as a file.
const FILE_ROOM_SEED: u64 = 1;

/// Renders a room along a path into a dataset.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    room: RoomArgs,
    /// With --seed: draw the room's lights, cameras (exposure, white
    /// balance, noise, blur), floor tint and clutter over wider ranges
    /// (training data that varies as real buildings do).
    #[arg(long, requires = "seed")]
    wide: bool,
    /// With --seed: the generator's layout: classic (version 1, the
    /// default), room, suite or corridor (version 2).
    #[arg(long, requires = "seed", conflicts_with = "wide")]
    layout: Option<String>,
    /// Frames to render.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    frames: u32,
    /// Flight height, metres.
    #[arg(long, default_value_t = 0.5)]
    height: f64,
    /// Path: walk, circle or spin.
    #[arg(long, default_value = "walk")]
    path: String,
    /// Tilt the drone: each frame's pitch and roll drawn from ±DEG degrees
    /// (0..=30; 0, the default, keeps the cameras level). frames.csv gives them.
    #[arg(long, default_value_t = 0.0)]
    tilt: f64,
    /// Front frame size.
    #[arg(long, default_value = "640x360")]
    front_size: Size,
    /// Bottom frame size (the 320x240 sensor is resized to it).
    #[arg(long, default_value = "640x360")]
    bottom_size: Size,
    /// Output dataset folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
}

/// Regenerates the fixtures.
#[derive(clap::Args, Debug)]
pub struct FixturesArgs {
    /// Output folder.
    #[arg(long, default_value = "fixtures")]
    out: PathBuf,
}

/// Runs `scene`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let room = match (&a.room.room, a.room.seed) {
        (Some(r), _) => Room::load(r)?,
        (None, Some(s)) if a.wide => Room::from_seed(s).widen(s),
        (None, Some(s)) if a.layout.is_some() => {
            let name = a.layout.as_deref().unwrap_or("classic");
            let layout = Layout::parse(name).map_err(|r| Error::param("layout", r))?;
            Room::generate(s, layout)
        }
        (None, Some(s)) => Room::from_seed(s),
        (None, None) => {
            return Err(Error::param("room", "give --room ROOM.toml or --seed N").into())
        }
    };
    let frames = a.frames;
    let spec = SceneSpec {
        room,
        seed: a.room.seed.unwrap_or(FILE_ROOM_SEED),
        frames,
        height: a.height,
        path: PathKind::parse(&a.path)?,
        front_size: a.front_size.pair(),
        bottom_size: a.bottom_size.pair(),
        tilt_deg: a.tilt,
    };
    let inputs: Vec<&Path> = a.room.room.iter().map(PathBuf::as_path).collect();
    // Rendered beside --out and swapped in whole: no frame of an earlier,
    // longer render survives.
    let staged = OutputDir::stage("out", &a.out, OutputKind::Scene, a.force.force, &inputs)?;
    let start = Instant::now();
    write_sequence(&spec, staged.path(), |k| eprint!("\rrendered {k}/{frames}"))?;
    eprintln!();
    staged.commit()?;
    let ms = start.elapsed().as_secs_f64() * 1e3 / frames.max(1) as f64;
    println!(
        "wrote {} ({frames} frames, {ms:.1} ms per frame pair including PNG encoding)",
        a.out.display()
    );
    Ok(())
}

/// Runs `fixtures`: every scene is rendered before any replaces its
/// folder, so a failure leaves the fixtures as they were.
pub fn run_fixtures(a: FixturesArgs) -> anyhow::Result<()> {
    let rooms = a.out.join("rooms");
    let mut staged = Vec::new();
    for (name, height) in DEFAULT_SCENES {
        let spec = SceneSpec::default_scene(&rooms, name, height)?;
        let dir = a.out.join("scenes").join(name);
        let s = OutputDir::stage("out", &dir, OutputKind::Scene, false, &[&rooms])?;
        write_sequence(&spec, s.path(), |_| {})?;
        staged.push(s);
    }
    for s in staged {
        println!("wrote {}", s.commit()?.display());
    }
    Ok(())
}
