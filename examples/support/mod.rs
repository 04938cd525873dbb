//! What the timing examples share: their arguments (METHOD WIDTH COUNT),
//! the exit code of their errors and the summary of a sample of times.

use std::process::ExitCode;

/// A timing example's arguments: the method's name, the frame width (the
/// height 9/16 of it) and how many times to measure.
pub struct Args {
    pub method: String,
    pub width: u32,
    pub count: usize,
}

impl Args {
    /// From the command line, with the defaults for absent ones; `what`
    /// names the count in errors.
    pub fn parse(what: &str, default_count: usize) -> Result<Args, String> {
        let args: Vec<String> = std::env::args().skip(1).collect();
        let number = |i: usize, name: &str, default: usize| -> Result<usize, String> {
            args.get(i)
                .map_or(Ok(default), |s| s.parse())
                .map_err(|e| format!("{name} `{}`: {e}", args[i]))
        };
        let width = number(1, "WIDTH", 640)?;
        let count = number(2, what, default_count)?;
        if count == 0 || !(16..=4096).contains(&width) {
            return Err(format!("{what} must be at least 1 and WIDTH in 16..=4096"));
        }
        Ok(Args {
            method: args
                .first()
                .map_or("hsv-outlier", String::as_str)
                .to_string(),
            width: width as u32,
            count,
        })
    }

    /// The frame size, WIDTH x 9/16 of it.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.width * 9 / 16)
    }
}

/// Runs `run`, printing its error and failing on one.
pub fn exit(run: impl FnOnce() -> Result<(), Box<dyn std::error::Error>>) -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `what: min … p25 … p50 … ms` of a sample of times in ms (not empty).
pub fn summary(what: &str, mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    let n = ms.len();
    format!(
        "{what}: min {:.2} p25 {:.2} p50 {:.2} ms",
        ms[0],
        ms[n / 4],
        ms[n / 2]
    )
}
