//! The argument types subcommands share, all parsed by clap: the engine
//! (backend, adapter, parameter and model files), frame sizes, seconds,
//! method lists, rooms, the pilot and what a live flight writes.

use clap::ValueEnum;
use groundseg::engine::BackendChoice;
use groundseg::station::PlannerKind;
use groundseg::{Engine, Method, Params};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

/// The `--backend` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum BackendArg {
    /// A hardware GPU if there is one, else the fast CPU path (a software
    /// adapter such as lavapipe only when asked for: --backend gpu or --adapter).
    Auto,
    /// A GPU adapter, software ones included; an error if there is none.
    Gpu,
    /// The fast CPU path (fused passes; the reference's kernels where a
    /// method has none). `cpu` is its old name.
    #[value(alias = "cpu")]
    Fast,
    /// The scalar CPU reference, the oracle of every other backend.
    Reference,
}

impl BackendArg {
    /// The library's choice for this value and an `--adapter` name.
    pub fn choice(self, adapter: Option<&str>) -> BackendChoice {
        match (self, adapter) {
            (BackendArg::Fast, _) => BackendChoice::Fast,
            (BackendArg::Reference, _) => BackendChoice::Reference,
            (BackendArg::Auto, None) => BackendChoice::Auto,
            (BackendArg::Gpu | BackendArg::Auto, a) => BackendChoice::Gpu(a.map(str::to_owned)),
        }
    }
}

/// Where the engine runs and with what.
#[derive(clap::Args, Clone, Debug)]
pub struct EngineArgs {
    /// Backend to run on.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendArg,
    /// GPU adapter: part of its name, a backend (vulkan, metal, dx12) or
    /// software / hardware / discrete / integrated (also GROUNDSEG_ADAPTER).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Parameter file (TOML); absent fields keep their defaults.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Model file of the `learned` method (`groundseg train`) or network
    /// file of the `cnn` method (tools/train_cnn.py), told apart by their
    /// `format`; without it, the built-in ones (docs/MODEL.md).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

impl EngineArgs {
    /// The parameters: the file's, or the defaults.
    pub fn params(&self) -> anyhow::Result<Params> {
        load_params(self.params.as_deref())
    }

    /// Opens the engine: installs `--model`'s classifier, then opens the
    /// backend, printing what was loaded and (for `auto`) what was chosen and why.
    pub fn open(&self) -> anyhow::Result<Engine> {
        self.open_telling(true)
    }

    /// `open`, saying what it loaded and chose only when `tell` (a command
    /// that opens an engine per flight says it once).
    pub fn open_telling(&self, tell: bool) -> anyhow::Result<Engine> {
        let params = self.params()?;
        if let Some(path) = &self.model {
            let classifier = groundseg::learn::load::Classifier::load(path)?;
            if tell {
                eprintln!("{}", classifier.describe(path));
            }
            groundseg::methods::use_classifier(classifier)?;
        }
        let choice = self.backend.choice(self.adapter.as_deref());
        let (engine, why) = Engine::open_explained(&choice, params)?;
        if tell && choice == BackendChoice::Auto {
            eprintln!("{why}");
        }
        Ok(engine)
    }

    /// The input files it names (outputs must not overwrite them).
    pub fn inputs(&self) -> Vec<&Path> {
        self.params
            .iter()
            .chain(&self.model)
            .map(PathBuf::as_path)
            .collect()
    }
}

/// Loads a parameter file, or the defaults without one.
pub fn load_params(path: Option<&Path>) -> anyhow::Result<Params> {
    Ok(match path {
        Some(p) => Params::load(p)?,
        None => Params::default(),
    })
}

/// A frame size, WIDTHxHEIGHT, within the engine's bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Size, String> {
        let bad = || format!("`{s}` is not WIDTHxHEIGHT");
        let (w, h) = s.split_once('x').ok_or_else(bad)?;
        let (w, h) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
        groundseg::plan::check_size(w, h).map_err(|e| e.to_string())?;
        Ok(Size(w, h))
    }
}

impl Size {
    /// As (width, height).
    pub fn pair(self) -> (u32, u32) {
        (self.0, self.1)
    }
}

/// Seconds: finite, more than 0, at most a day (every `--seconds`).
pub fn seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v > 0.0 && v <= 86_400.0 {
        Ok(v)
    } else {
        Err(format!("{s}: more than 0, at most 86400"))
    }
}

/// One method, by name.
pub fn method(s: &str) -> Result<Method, String> {
    Method::parse(s.trim()).map_err(|e| e.to_string())
}

/// A list of methods: comma-separated names, each once, or `all`.
#[derive(Clone, Debug)]
pub struct Methods(pub Vec<Method>);

impl std::str::FromStr for Methods {
    type Err = String;
    fn from_str(list: &str) -> Result<Methods, String> {
        if list == "all" {
            return Ok(Methods(Method::all()));
        }
        let mut methods: Vec<Method> = Vec::new();
        for name in list.split(',') {
            let m = method(name)?;
            if methods.contains(&m) {
                return Err(format!("{m} is listed twice"));
            }
            methods.push(m);
        }
        Ok(Methods(methods))
    }
}

/// Checks a navdata port: video and AT take the next two, so at most 65533
/// (0: free ports, for the emulator).
pub fn port(s: &str) -> Result<u16, String> {
    let p: u16 = s.parse().map_err(|_| format!("`{s}` is not a port"))?;
    if p > u16::MAX - 2 {
        return Err(format!(
            "{p}: video and AT take the next two ports, so at most 65533"
        ));
    }
    Ok(p)
}

/// Where the room comes from: a file, a seed, or (neither) the command's default.
#[derive(clap::Args, Clone, Debug)]
pub struct RoomArgs {
    /// Room description (TOML).
    #[arg(long, conflicts_with = "seed")]
    pub room: Option<PathBuf>,
    /// Generate the room from this seed (also seeds textures and noise).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// How the station flies.
#[derive(clap::Args, Clone, Debug)]
pub struct PilotArgs {
    /// The segmentation method.
    #[arg(long, default_value = "hsv-outlier", value_parser = method)]
    pub method: Method,
    #[command(flatten)]
    pub pilot: PilotFileArgs,
}

/// The pilot file and the planner.
#[derive(clap::Args, Clone, Debug)]
pub struct PilotFileArgs {
    /// Pilot parameter file (TOML: planner, fresh, link_timeout, [vfh], [steer], [refresh]).
    #[arg(long)]
    pub pilot: Option<PathBuf>,
    /// The planner, over the pilot file's: vfh (a local map and a
    /// VFH+-style planner with speed control, the default) or columns
    /// (the thesis's rule).
    #[arg(long, value_parser = planner)]
    pub planner: Option<PlannerKind>,
}

fn planner(s: &str) -> Result<PlannerKind, String> {
    PlannerKind::parse(s)
}

impl PilotFileArgs {
    /// The pilot's parameters: the file's, or the defaults; `--planner` over either.
    pub fn params(&self) -> anyhow::Result<groundseg::station::PilotParams> {
        let mut p = match &self.pilot {
            Some(p) => groundseg::station::PilotParams::load(p)?,
            None => groundseg::station::PilotParams::default(),
        };
        if let Some(k) = self.planner {
            p.planner = k;
        }
        Ok(p)
    }
}

impl PilotArgs {
    /// The pilot's parameters: the file's, or the defaults; `--planner` over either.
    pub fn params(&self) -> anyhow::Result<groundseg::station::PilotParams> {
        self.pilot.params()
    }
}

/// What a live flight writes beside its printing.
#[derive(clap::Args, Clone, Debug)]
pub struct LiveArgs {
    /// Serve the live view (a web page of the newest frame and command) on ADDR, e.g. 127.0.0.1:8080.
    #[arg(long)]
    pub view: Option<SocketAddr>,
    /// Record the flight (navdata, video, AT sent, results, ticks) into FILE, for `groundseg replay`.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Write the flight as MCAP into FILE (camera, scan, map, pose with
    /// Foxglove's schemas), to open in Foxglove Studio.
    #[arg(long)]
    pub mcap: Option<PathBuf>,
}

/// A report folder that is staged and swapped in whole.
#[derive(clap::Args, Clone, Debug)]
pub struct ForceArg {
    /// Replace the output folder even when it holds files that are
    /// not an earlier output of this command.
    #[arg(long)]
    pub force: bool,
}
