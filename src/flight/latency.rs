//! The engine's latency in a lock-step flight: a constant, or drawn per
//! frame from times measured on this machine. A flight must stay a
//! function of its spec (so that rooms flown in parallel, or on other
//! machines, give the figures of a serial run), so the times are measured
//! once, before the flights, and each frame's latency is the measured time
//! that a hash of the flight's seed and the frame's number picks.

use crate::engine::Engine;
use crate::error::Result;
use crate::methods::Method;
use crate::scene::render_default;
use crate::station::vision::Vision;
use crate::station::{Job, Stamp};
use serde::{Deserialize, Serialize};

/// Frames `measure` times.
pub const MEASURED_FRAMES: u32 = 24;

/// How long the engine takes for a front frame, seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EngineLatency {
    /// Always this long.
    Fixed(f64),
    /// One of these, per frame (measured, sorted).
    Drawn(Vec<f64>),
}

impl EngineLatency {
    /// The latency of frame `number` of the flight of `seed`.
    pub fn of(&self, seed: u64, number: u32) -> f64 {
        match self {
            EngineLatency::Fixed(s) => *s,
            EngineLatency::Drawn(times) if times.is_empty() => 0.0,
            EngineLatency::Drawn(times) => {
                let h = crate::scene::noise::hash3(seed, number as i64, 0x1A7E, 0);
                times[(h % times.len() as u64) as usize]
            }
        }
    }

    /// The median, seconds.
    pub fn median(&self) -> f64 {
        match self {
            EngineLatency::Fixed(s) => *s,
            EngineLatency::Drawn(t) if t.is_empty() => 0.0,
            EngineLatency::Drawn(t) => t[t.len() / 2],
        }
    }
}

/// Times `method` on `engine` over `MEASURED_FRAMES` rendered front frames
/// of the built-in room at `size` (after a bottom reference of its bottom
/// frames, and one untimed frame to warm up): the engine's own time per
/// frame, sorted, as `EngineLatency::Drawn`.
pub fn measure(engine: Engine, method: Method, size: (u32, u32)) -> Result<EngineLatency> {
    let mut vision = Vision::new(engine, method);
    let frames: Vec<_> = (0..=MEASURED_FRAMES)
        .map(|k| render_default(k, size, size))
        .collect::<Result<_>>()?;
    if vision.needs_bottom() {
        for f in frames.iter().take(4) {
            vision.run(Job::Bottom(f.bottom.clone()))?;
        }
    }
    let mut times = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let started = std::time::Instant::now();
        let seen = vision.run(Job::Front {
            frame: f.front.clone(),
            stamp: Stamp {
                number: k as u32,
                ..Stamp::default()
            },
        })?;
        let took = started.elapsed().as_secs_f64();
        if k > 0 && seen.is_some() {
            times.push(took);
        }
    }
    times.sort_by(f64::total_cmp);
    Ok(EngineLatency::Drawn(times))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::BackendChoice;
    use crate::params::Params;

    #[test]
    fn a_drawn_latency_is_a_function_of_the_seed_and_the_frame() {
        let d = EngineLatency::Drawn(vec![0.01, 0.02, 0.03, 0.04]);
        assert_eq!(d.of(5, 17), d.of(5, 17));
        let picked: std::collections::BTreeSet<u64> = (0..200)
            .map(|n| (d.of(5, n) * 1e3).round() as u64)
            .collect();
        assert_eq!(picked.len(), 4, "every time is drawn");
        assert_eq!(d.median(), 0.03);
        assert_eq!(EngineLatency::Fixed(0.066).of(1, 2), 0.066);
    }

    #[test]
    fn measuring_times_every_frame_after_the_first() {
        let engine = Engine::open(&BackendChoice::Fast, Params::default()).unwrap();
        let m = Method::parse("hsv-outlier").unwrap();
        let EngineLatency::Drawn(t) = measure(engine, m, (160, 90)).unwrap() else {
            panic!("measured")
        };
        assert_eq!(t.len(), MEASURED_FRAMES as usize);
        assert!(t.windows(2).all(|w| w[0] <= w[1]) && t[0] > 0.0);
    }
}
