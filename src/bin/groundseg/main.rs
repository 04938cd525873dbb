//! The groundseg command line: one module a subcommand (`cmd/`), each a
//! clap `Args` struct and a short `run` over library calls; the argument
//! types they share are `args`. Parsing and printing only.

mod args;
mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "groundseg",
    version,
    about = "Floor recognition for AR.Drone 2 obstacle avoidance (bottom camera as the floor reference)"
)]
struct Cli {
    /// Without a subcommand: `demo` with its defaults.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Segments one front image against one or more bottom images.
    Segment(cmd::segment::Args),
    /// The main job: the emulated AR.Drone 2 and the station in one process
    /// over loopback sockets, a real-time flight through the built-in room,
    /// the steering printed as it goes, a summary and a report (trajectory,
    /// overlay frames, index.html).
    Demo(cmd::demo::Args),
    /// Closed-loop flights in generated rooms, in lock-step virtual time
    /// (deterministic: the same seed gives the same flights): per room and
    /// in total, as a table, JSON and trajectory plots.
    Sim(cmd::sim::Args),
    /// Joins `sim --shard I/N` reports into the report one run of the
    /// whole set would have written.
    SimMerge(cmd::sim::MergeArgs),
    /// A fake AR.Drone 2 on the network (navdata, video, AT), flying in a
    /// room, until Ctrl-C or --seconds.
    Emulate(cmd::emulate::Args),
    /// The ground station: flies an AR.Drone 2 (or `emulate`) on the masks;
    /// Ctrl-C lands.
    Fly(cmd::fly::Args),
    /// Runs a recorded flight (`demo --record`, `fly --record`) back through
    /// the station offline and compares every AT datagram and tick with the
    /// recording; with another method or pilot file, shows where it differs.
    Replay(cmd::replay::Args),
    /// The evaluation demo: every method on every fixture scene, masks and
    /// overlays written, accuracy against the labels printed.
    EvalDemo(cmd::eval::DemoArgs),
    /// Renders a room as the AR.Drone 2's front and bottom cameras see it,
    /// along a path, into a dataset (front/, bottom/, label/, frames.csv).
    Scene(cmd::scene::Args),
    /// Regenerates the fixtures (deterministic): the engine's scene pairs
    /// and the rendered default sequences of fixtures/rooms/*.toml.
    Fixtures(cmd::scene::FixturesArgs),
    /// Evaluates methods on a labelled dataset: metrics.json, frames.csv,
    /// plots, overlays and index.html in the report folder.
    Eval(cmd::eval::Args),
    /// Trains a learned floor classifier on labelled datasets and writes
    /// its model file (use it with `--model FILE --method learned`).
    Train(cmd::train::Args),
    /// Writes the `cnn` method's training data: per labelled frame of
    /// each dataset, the input grid the engine computes and the label, into
    /// OUT/<dataset name>/ (for tools/train_cnn.py).
    CnnData(cmd::cnn_data::Args),
    /// Searches a method's thresholds to maximise a metric on a labelled
    /// dataset and writes them as a parameter file; with --test, shows how
    /// they do on another dataset.
    Calibrate(cmd::calibrate::Args),
    /// Describes an AR.Drone 2 recording: the PaVE frames of a video
    /// capture (TCP 5555) with their fields and what they decode to, or the
    /// navdata packets (UDP 5554) of a navdata capture with their options.
    Probe(cmd::probe::Args),
    /// Lists the GPU adapters wgpu can run compute on, best first.
    Adapters,
    /// Measures every backend side by side: frames/s, p50 and p99 frame
    /// time, the ratio to the scalar reference, the bottom refresh, threads
    /// and peak memory, per method and frame size.
    Bench(cmd::bench::Args),
}

fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Segment(a) => cmd::segment::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Sim(a) => cmd::sim::run(a),
        Command::SimMerge(a) => cmd::sim::run_merge(a),
        Command::Emulate(a) => cmd::emulate::run(a),
        Command::Fly(a) => cmd::fly::run(a),
        Command::Replay(a) => cmd::replay::run(a),
        Command::EvalDemo(a) => cmd::eval::run_demo(a),
        Command::Scene(a) => cmd::scene::run(a),
        Command::Fixtures(a) => cmd::scene::run_fixtures(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::CnnData(a) => cmd::cnn_data::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
        Command::Probe(a) => cmd::probe::run(a),
        Command::Adapters => cmd::bench::adapters(),
        Command::Bench(a) => cmd::bench::run(a),
    }
}

fn main() -> ExitCode {
    // Before any thread starts: no loader complaint in the user's terminal.
    groundseg::gpu::quiet_loader_environment();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Every failure, a bad flag included, exits 1.
            let _ = e.print();
            return ExitCode::FAILURE;
        }
    };
    // The bare command is `demo` with the defaults its flags declare.
    let command = cli
        .command
        .unwrap_or_else(|| Command::Demo(cmd::demo::Args::defaults()));
    match run(command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes in one line, each cause once: a cause whose
/// text its error already shows (as `path: io error` does) is not repeated.
fn chain(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if !text.contains(&s) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&s);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::chain;

    #[test]
    fn each_cause_is_shown_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = groundseg::Error::Io {
            path: "f.png".into(),
            source: io,
        };
        let e = anyhow::Error::new(e).context("--front");
        assert_eq!(chain(&e), "--front: f.png: gone");
        let plain = anyhow::anyhow!("nothing behind it");
        assert_eq!(chain(&plain), "nothing behind it");
    }
}
