//! The engine's side of the station: a session with one method that turns
//! front frames into navigation decisions and bottom frames into the
//! reference.

use super::pilot::FrontResult;
use super::{Job, Stamp};
use crate::engine::{Engine, Output};
use crate::error::Result;
use crate::frame::Frame;
use crate::methods::Method;
use crate::nav::{navigate, Decision};
use crate::params::NavParams;
use crate::session::{FrontOutcome, Session};

/// What a front frame gave, with the mask for the view.
#[derive(Clone, Debug)]
pub struct Seen {
    /// For the pilot.
    pub result: FrontResult,
    /// The frame.
    pub frame: Frame,
    /// Its mask (255 floor).
    pub mask: Vec<u8>,
    /// Milliseconds the engine took.
    pub ms: f64,
}

/// A session and the navigation rule.
pub struct Vision {
    session: Session,
    nav: NavParams,
}

/// The floor share of the bottom eighth of a mask's rows.
pub fn near_floor(mask: &[u8], width: u32, height: u32) -> f64 {
    let rows = (height / 8).max(1) as usize;
    let start = (height as usize - rows) * width as usize;
    let near = &mask[start.min(mask.len())..];
    if near.is_empty() {
        return 0.0;
    }
    near.iter().filter(|&&v| v == 255).count() as f64 / near.len() as f64
}

impl Vision {
    /// Runs `method` on `engine`.
    pub fn new(engine: Engine, method: Method) -> Vision {
        let nav = engine.params().navigation.clone();
        Vision {
            session: Session::new(engine, &[method]),
            nav,
        }
    }

    /// Whether the method needs bottom frames.
    pub fn needs_bottom(&self) -> bool {
        !self.session.families().is_empty()
    }

    /// Columns of the navigation rule.
    pub fn columns(&self) -> u32 {
        self.nav.columns
    }

    /// Does one job: a bottom frame joins the reference (None); a front
    /// frame is segmented (None while the reference is not ready).
    pub fn run(&mut self, job: Job) -> Result<Option<Seen>> {
        match job {
            Job::Bottom(frame) => {
                self.session.observe_bottom(&frame)?;
                Ok(None)
            }
            Job::Front { frame, stamp } => match self.session.front(&frame, Output::MASK)? {
                FrontOutcome::Skipped(_) => Ok(None),
                FrontOutcome::Segmented(mut results) => {
                    let r = results.remove(0);
                    Ok(Some(seen(
                        frame,
                        r.segmentation.mask,
                        stamp,
                        r.ms,
                        &self.nav,
                    )))
                }
            },
        }
    }
}

/// What a front frame gave: `mask` (255 floor) judged by the navigation
/// rule `nav`; `stamp` says where the frame came from.
/// The engine's result and the simulation's oracle (the renderer's own
/// label) both pass through here, so they reach the pilot alike.
pub fn seen(frame: Frame, mask: Vec<u8>, stamp: Stamp, ms: f64, nav: &NavParams) -> Seen {
    let (w, h) = (frame.width, frame.height);
    let n = navigate(&mask, w, h, nav);
    let result = FrontResult {
        arrival: stamp.arrival,
        captured: stamp.captured,
        frame: stamp.number,
        concealed: stamp.concealed,
        decision: n.decision,
        near_floor: near_floor(&mask, w, h),
        region: n.region as f64 / (w as f64 * h as f64),
        profile: crate::avoid::FloorProfile::of_region(&n.region_mask, w, h),
    };
    Seen {
        result,
        frame,
        mask,
        ms,
    }
}

/// The decision's name for a log line.
pub fn decision_name(d: Option<Decision>, columns: u32) -> String {
    d.map_or_else(|| "-".into(), |d| d.name(columns))
}
