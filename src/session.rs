//! A session: an engine, the methods it runs and the reference they share,
//! with the per-sequence policy every caller needs (eval, calibrate,
//! `segment`, `bench`, and the live station):
//!
//! - a sequence starts with an empty reference (`start_sequence`);
//! - bottom frames feed the bottom families the methods need, keeping the
//!   last `bottom_history` (`observe_bottom`);
//! - a front frame (`front`) first seeds Ulrich's trapezoid history with
//!   itself when it is empty, is segmented by every method whose reference
//!   is there (skipped while no method's is: a bottom method waits for its
//!   first bottom frame, Ulrich's does not), and then joins the trapezoid
//!   history (the previous front frames are the next reference).
//!
//! `walk` runs a session over a dataset's frames, with one policy for the
//! frames that cannot be used.

pub mod walk;

use crate::engine::{Engine, Output, Segmentation};
use crate::error::{Error, Result};
use crate::family::Family;
use crate::floor::FloorModel;
use crate::frame::Frame;
use crate::methods::Method;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;

/// One method's result on one front frame.
#[derive(Clone, Debug)]
pub struct MethodResult {
    /// The method.
    pub method: Method,
    /// Its segmentation.
    pub segmentation: Segmentation,
    /// Milliseconds from submit to collect.
    pub ms: f64,
}

/// What became of a front frame.
#[derive(Clone, Debug)]
pub enum FrontOutcome {
    /// Not segmented yet: why (the reference is not ready).
    Skipped(String),
    /// The result of every method whose reference is there, in the
    /// session's order (the others are left out: `Session::ready`).
    Segmented(Vec<MethodResult>),
}

/// An engine, its methods and their reference.
pub struct Session {
    engine: Engine,
    methods: Vec<Method>,
    families: Vec<Family>,
    trapezoid: bool,
    reference: FloorModel,
    /// Per method (session order), its last masks of the sequence.
    masks: Vec<VecDeque<Mask>>,
}

impl Session {
    /// A session running `methods` on `engine`, with an empty reference.
    pub fn new(engine: Engine, methods: &[Method]) -> Session {
        let mut families: Vec<Family> = methods
            .iter()
            .flat_map(|m| m.families().iter().copied())
            .collect();
        families.sort();
        families.dedup();
        let reference = FloorModel::new(engine.params().bottom_history as usize);
        Session {
            trapezoid: methods.iter().any(|m| m.needs_trapezoid()),
            methods: methods.to_vec(),
            masks: vec![VecDeque::new(); methods.len()],
            families,
            reference,
            engine,
        }
    }

    /// The engine.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine, to run something the session does not (profiling).
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }

    /// Gives the engine back (to reuse its backend with other parameters).
    pub fn into_engine(self) -> Engine {
        self.engine
    }

    /// The methods, in order.
    pub fn methods(&self) -> &[Method] {
        &self.methods
    }

    /// The bottom families the methods need.
    pub fn families(&self) -> &[Family] {
        &self.families
    }

    /// Of `given` bottom frames (oldest first), the ones the reference
    /// keeps: the last `bottom_history`, and none when no method needs a
    /// bottom family (the Ulrich methods take a trapezoid instead). The
    /// others need not even be read.
    pub fn bottoms_kept(&self, given: usize) -> std::ops::Range<usize> {
        let keep = if self.families.is_empty() {
            0
        } else {
            self.engine.params().bottom_history as usize
        };
        given.saturating_sub(keep)..given
    }

    /// The reference as it stands.
    pub fn reference(&self) -> &FloorModel {
        &self.reference
    }

    /// Forgets the reference: a new sequence (or flight) starts.
    pub fn start_sequence(&mut self) {
        self.reference.clear();
        self.masks.iter_mut().for_each(VecDeque::clear);
    }

    /// Adds a bottom frame to the reference of every family the methods need.
    pub fn observe_bottom(&mut self, frame: &Frame) -> Result<()> {
        let families = self.families.clone();
        self.engine
            .observe_bottom(&mut self.reference, frame, &families)
    }

    /// Why the methods cannot run yet, if they cannot.
    pub fn not_ready(&self) -> Option<String> {
        self.families
            .iter()
            .any(|&f| self.reference.len(f) == 0)
            .then(|| "no bottom frame yet in this sequence".to_string())
    }

    /// Whether one method's reference is there (its bottom families each
    /// hold a frame; Ulrich's trapezoid is seeded by `front` itself).
    pub fn ready(&self, method: Method) -> bool {
        method.families().iter().all(|&f| self.reference.len(f) > 0)
    }

    /// Adds the bottom image files `paths` (oldest first) to the reference,
    /// reading only those it keeps (`bottoms_kept`).
    pub fn observe_bottom_files(&mut self, paths: &[PathBuf]) -> Result<()> {
        for path in &paths[self.bottoms_kept(paths.len())] {
            self.observe_bottom(&Frame::load(path)?)?;
        }
        Ok(())
    }

    /// Segments one front frame with the session's method (a session of
    /// one method, as `groundseg segment` runs): its segmentation, or an
    /// error naming `bottom` when the method cannot run yet.
    pub fn segment_one(&mut self, frame: &Frame, output: Output) -> Result<Segmentation> {
        match self.front(frame, output)? {
            // Never empty: a frame no method can segment is skipped.
            FrontOutcome::Segmented(mut results) => Ok(results.remove(0).segmentation),
            FrontOutcome::Skipped(why) => {
                let names: Vec<String> = self.methods.iter().map(Method::to_string).collect();
                let reason = format!("{} cannot run: {why}", names.join(", "));
                Err(Error::param("bottom", reason))
            }
        }
    }

    /// Runs every method on a front frame, by the policy above.
    pub fn front(&mut self, frame: &Frame, output: Output) -> Result<FrontOutcome> {
        if self.trapezoid && self.reference.front_len() == 0 {
            // The first frame of a sequence is its own trapezoid reference.
            self.engine.observe_front(&mut self.reference, frame)?;
        }
        let ready: Vec<Method> = self
            .methods
            .iter()
            .copied()
            .filter(|&m| self.ready(m))
            .collect();
        if ready.is_empty() {
            let why = self
                .not_ready()
                .unwrap_or_else(|| "no method has its reference".into());
            return Ok(FrontOutcome::Skipped(why));
        }
        let mut results = Vec::with_capacity(ready.len());
        let keep = self.engine.params().temporal_frames as usize;
        for method in ready {
            let start = Instant::now();
            let mut segmentation = self
                .engine
                .segment(frame, &self.reference, method, output)?;
            if keep > 1 {
                let slot = self
                    .methods
                    .iter()
                    .position(|m| *m == method)
                    .expect("a session method");
                let size = (segmentation.width, segmentation.height);
                let mask = std::mem::take(&mut segmentation.mask);
                segmentation.mask = vote(&mut self.masks[slot], size, mask, keep);
            }
            results.push(MethodResult {
                method,
                segmentation,
                ms: start.elapsed().as_secs_f64() * 1e3,
            });
        }
        if self.trapezoid {
            self.engine.observe_front(&mut self.reference, frame)?;
        }
        Ok(FrontOutcome::Segmented(results))
    }
}

/// A kept mask: its frame size and its bytes.
type Mask = ((u32, u32), Vec<u8>);

/// Adds `mask` of a frame of `size` to a method's recent masks (at most
/// `keep`; a mask of another size starts them again) and returns the vote:
/// floor (255) where more than half of them say floor, obstacle on a tie.
fn vote(recent: &mut VecDeque<Mask>, size: (u32, u32), mask: Vec<u8>, keep: usize) -> Vec<u8> {
    if recent.front().is_some_and(|(s, _)| *s != size) {
        recent.clear();
    }
    recent.push_back((size, mask));
    while recent.len() > keep {
        recent.pop_front();
    }
    let n = recent.len();
    (0..recent[0].1.len())
        .map(|q| {
            let floor = recent.iter().filter(|(_, m)| m[q] == 255).count();
            if 2 * floor > n {
                255
            } else {
                0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{Engine, Frame, Method, Output, Session};

    #[test]
    fn one_method_segments_once_its_bottom_frames_are_in_and_says_why_not_before() {
        let dir = std::env::temp_dir().join(format!("groundseg-session-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let img = image::RgbImage::from_fn(48, 32, |x, y| image::Rgb([x as u8, y as u8, 60]));
        let files: Vec<_> = (0..3).map(|i| dir.join(format!("b{i}.png"))).collect();
        for f in &files {
            img.save(f).unwrap();
        }
        let front = Frame::load(&files[0]).unwrap();
        let engine = Engine::reference(crate::params::Params::default()).unwrap();
        let mut s = Session::new(engine, &[Method::parse("hsv-outlier").unwrap()]);
        let e = s.segment_one(&front, Output::MASK).unwrap_err().to_string();
        assert!(
            e.contains("bottom") && e.contains("hsv-outlier cannot run: no bottom frame yet"),
            "{e}"
        );
        // A file the reference would not keep is not even read.
        let mut given = vec![dir.join("absent.png")];
        given.extend(files.iter().cloned());
        assert_eq!(s.engine().params().bottom_history, 3);
        s.observe_bottom_files(&given).unwrap();
        let seg = s.segment_one(&front, Output::MASK).unwrap();
        assert_eq!(seg.mask.len(), 48 * 32);
        assert!(s.observe_bottom_files(&[dir.join("absent.png")]).is_err());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn only_the_bottom_frames_the_reference_keeps_are_taken() {
        let engine = || Engine::reference(crate::params::Params::default()).unwrap();
        let hsv = Session::new(engine(), &[Method::parse("hsv-outlier").unwrap()]);
        let k = crate::params::Params::default().bottom_history as usize;
        assert_eq!(hsv.bottoms_kept(k + 4), 4..k + 4);
        assert_eq!(hsv.bottoms_kept(1), 0..1);
        let ulrich = Session::new(engine(), &[Method::parse("ulrich").unwrap()]);
        assert_eq!(ulrich.bottoms_kept(5), 5..5);
    }

    use super::vote;
    use std::collections::VecDeque;

    #[test]
    fn the_vote_is_a_majority_of_the_last_masks_and_ties_are_obstacle() {
        let mut recent = VecDeque::new();
        let s = (3, 1);
        assert_eq!(
            vote(&mut recent, s, vec![255, 0, 255], 3),
            vec![255, 0, 255]
        );
        // Two masks: floor only where both say so.
        assert_eq!(vote(&mut recent, s, vec![255, 255, 0], 3), vec![255, 0, 0]);
        assert_eq!(vote(&mut recent, s, vec![0, 255, 0], 3), vec![255, 255, 0]);
        // The first mask has left: [255,255,0], [0,255,0], [0,0,255].
        assert_eq!(vote(&mut recent, s, vec![0, 0, 255], 3), vec![0, 255, 0]);
        // Another size starts again, also one of the same area.
        assert_eq!(
            vote(&mut recent, (1, 3), vec![0, 255, 0], 3),
            vec![0, 255, 0]
        );
        assert_eq!(recent.len(), 1);
        assert_eq!(vote(&mut recent, (2, 1), vec![0, 255], 3), vec![0, 255]);
        assert_eq!(recent.len(), 1);
    }
}
