//! The one walk over a dataset's frames with a session, which evaluation,
//! calibration, sampling for training and the `cnn` method's training
//! data share: per sequence the reference starts empty, per frame (in
//! order) the frame is loaded, its bottom frame (if any) joins the
//! reference, the caller's step runs on it, and progress is reported once.
//!
//! A frame that cannot be used (its front, bottom or label does not load,
//! or the engine refuses its size) is a bad frame; the walk's policy says
//! whether it is left out and named (`OnBadFrame::Skip`) or ends the walk
//! with its error, which names the file (`OnBadFrame::Abort`). Any other
//! error ends the walk under either policy.

use super::Session;
use crate::dataset::{Dataset, LoadedFrame, Sequence};
use crate::error::{Error, Result};
use std::fmt;

/// What a walk does with a frame that cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnBadFrame {
    /// Leave the frame out, name it with the reason (`BadFrame`), go on.
    Skip,
    /// End the walk with the frame's error.
    Abort,
}

/// A frame a walk left out under `OnBadFrame::Skip`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadFrame {
    /// The frame's position in the walk (0 for the dataset's first frame).
    pub index: usize,
    /// `sequence/frame`.
    pub what: String,
    /// Why it could not be used (the error, naming the file).
    pub reason: String,
}

impl fmt::Display for BadFrame {
    /// `sequence/frame: reason`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.what, self.reason)
    }
}

/// One frame as the walk hands it to the caller's step, its bottom frame
/// already in the session's reference.
pub struct Step<'a> {
    /// The frame's sequence.
    pub sequence: &'a Sequence,
    /// The frame's position in the walk (0 for the dataset's first frame).
    pub index: usize,
    /// The loaded frame.
    pub frame: LoadedFrame,
}

/// Whether an error is about one frame's data (a bad frame) rather than
/// about the run (a device lost, an output that cannot be written).
pub fn is_bad_frame(e: &Error) -> bool {
    matches!(
        e,
        Error::Image { .. } | Error::Dataset { .. } | Error::FrameSize { .. }
    )
}

/// Walks every frame of `dataset` with `session`, by the policy above:
/// `step` runs on each frame that loads (a bad-frame error it returns is
/// handled by `on_bad` too), `progress` gets (frames done, frames in all)
/// once after each frame, the bad ones included. Returns the frames left
/// out, in order (none under `Abort`).
pub fn walk(
    session: &mut Session,
    dataset: &Dataset,
    on_bad: OnBadFrame,
    mut progress: impl FnMut(usize, usize),
    mut step: impl FnMut(&mut Session, Step<'_>) -> Result<()>,
) -> Result<Vec<BadFrame>> {
    let total = dataset.frame_count();
    let mut bad = Vec::new();
    let mut index = 0;
    for sequence in &dataset.sequences {
        session.start_sequence();
        for i in 0..sequence.frames.len() {
            let outcome = sequence.load(i).and_then(|frame| {
                if let Some(b) = &frame.bottom {
                    session.observe_bottom(b)?;
                }
                step(
                    session,
                    Step {
                        sequence,
                        index,
                        frame,
                    },
                )
            });
            match outcome {
                Ok(()) => {}
                Err(e) if on_bad == OnBadFrame::Skip && is_bad_frame(&e) => bad.push(BadFrame {
                    index,
                    what: format!("{}/{}", sequence.name, sequence.frames[i].name),
                    reason: e.to_string(),
                }),
                Err(e) => return Err(e),
            }
            index += 1;
            progress(index, total);
        }
    }
    Ok(bad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Engine;
    use crate::methods::Method;
    use crate::params::Params;
    use std::path::{Path, PathBuf};

    fn png(path: &Path, width: u32, height: u32) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbImage::from_fn(width, height, |x, y| image::Rgb([x as u8, y as u8, 90]))
            .save(path)
            .unwrap();
    }

    /// A dataset of one sequence, frames a..d: b's front is not an image,
    /// c has a bottom frame; every frame has a front.
    fn tiny(name: &str) -> PathBuf {
        let root =
            std::env::temp_dir().join(format!("groundseg-walk-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for f in ["a", "c", "d"] {
            png(&root.join(format!("front/{f}.png")), 32, 24);
        }
        png(&root.join("bottom/c.png"), 32, 24);
        std::fs::write(root.join("front/b.png"), b"not a png").unwrap();
        root
    }

    fn session() -> Session {
        let engine = Engine::reference(Params::default()).unwrap();
        Session::new(engine, &[Method::parse("hsv-outlier").unwrap()])
    }

    #[test]
    fn skip_names_the_bad_frame_and_goes_on_with_one_progress_call_a_frame() {
        let root = tiny("skip");
        let data = Dataset::open(&root).unwrap();
        let mut s = session();
        let (mut calls, mut seen) = (Vec::new(), Vec::new());
        let bad = walk(
            &mut s,
            &data,
            OnBadFrame::Skip,
            |d, t| calls.push((d, t)),
            |session, step| {
                // The bottom frame is in the reference when the step runs.
                let ready = session.not_ready().is_none();
                seen.push((step.index, step.frame.name, ready));
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(calls, vec![(1, 4), (2, 4), (3, 4), (4, 4)]);
        let want = [(0, "a", false), (2, "c", true), (3, "d", true)];
        let want: Vec<_> = want
            .iter()
            .map(|&(i, n, r)| (i, n.to_string(), r))
            .collect();
        assert_eq!(seen, want);
        assert_eq!(bad.len(), 1);
        assert_eq!(
            (bad[0].index, bad[0].what.as_str()),
            (1, format!("{}/b", data.sequences[0].name).as_str())
        );
        assert!(bad[0].reason.contains("b.png"), "{}", bad[0]);
        assert!(bad[0].to_string().ends_with(&bad[0].reason));
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn abort_ends_the_walk_at_the_bad_frame_with_its_error() {
        let root = tiny("abort");
        let data = Dataset::open(&root).unwrap();
        let mut s = session();
        let mut calls = 0;
        let mut steps = 0;
        let e = walk(
            &mut s,
            &data,
            OnBadFrame::Abort,
            |_, _| calls += 1,
            |_, _| {
                steps += 1;
                Ok(())
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("b.png"), "{e}");
        assert_eq!((steps, calls), (1, 1), "only frame a was walked");
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn a_step_error_is_a_bad_frame_only_when_it_is_about_the_frame() {
        let root = tiny("step");
        let data = Dataset::open(&root).unwrap();
        let mut s = session();
        let bad = walk(
            &mut s,
            &data,
            OnBadFrame::Skip,
            |_, _| {},
            |_, step| match step.frame.name.as_str() {
                "d" => Err(Error::param("out", "not about the frame")),
                _ => Ok(()),
            },
        );
        assert!(bad.unwrap_err().to_string().contains("not about the frame"));
        let bad = walk(
            &mut s,
            &data,
            OnBadFrame::Skip,
            |_, _| {},
            |_, step| match step.frame.name.as_str() {
                "d" => Err(Error::Dataset {
                    path: step.sequence.dir.join("label/d.png"),
                    reason: "a bad label".into(),
                }),
                _ => Ok(()),
            },
        )
        .unwrap();
        let named: Vec<usize> = bad.iter().map(|b| b.index).collect();
        assert_eq!(named, vec![1, 3]);
        std::fs::remove_dir_all(root).unwrap();
    }
}
