//! Sampling labelled pixels from datasets for the tree trainers: per
//! labelled frame, the engine's feature vector, its bottom-relative forms
//! against the sequence's bottom frames so far, and the row position.
//!
//! Per labelled frame, up to `per_frame / 2` floor and as many obstacle
//! pixels are drawn uniformly without replacement (all of a class when it
//! has fewer), seeded by the run's seed and the frame's number, so a run
//! is reproducible and the classes are balanced within a frame. A frame
//! that cannot be loaded ends the run with an error naming its file
//! (training on a silently partial set is worse).

use crate::dataset::Dataset;
use crate::engine::Output;
use crate::error::Result;
use crate::learn::relative::relative;
use crate::learn::samples::Samples;
use crate::methods::learned::{plane_quartiles, vector_names};
use crate::session::walk::{walk, OnBadFrame, Step};
use crate::session::{FrontOutcome, Session};
use std::fmt;

fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d049bb133111eb);
    x ^ (x >> 31)
}

/// Up to `k` of `items`, uniformly without replacement, by a seeded shuffle.
fn choose(items: &mut [u32], k: usize, seed: u64) -> &[u32] {
    let k = k.min(items.len());
    let mut s = seed;
    for i in 0..k {
        s = mix(s.wrapping_add(0x9e3779b97f4a7c15));
        let j = i + (s % (items.len() - i) as u64) as usize;
        items.swap(i, j);
    }
    &items[..k]
}

/// Samples one training run may take in all (train and test sets
/// together): about 50 bytes each for the default features, so a quarter
/// of a gigabyte at most, whatever the datasets hold.
pub const MAX_SAMPLES: usize = 5_000_000;

/// Samples per frame within [`MAX_SAMPLES`] for `frames` frames when
/// `requested` are asked for: the request when it fits, else the most
/// that fit (an even count, at least 2), and whether it was cut.
pub fn per_frame_within(requested: usize, frames: usize) -> (usize, bool) {
    if frames == 0 || requested.saturating_mul(frames) <= MAX_SAMPLES {
        return (requested, false);
    }
    ((MAX_SAMPLES / frames / 2 * 2).max(2), true)
}

/// Samples the labelled frames of a dataset with `session` (whose one
/// method is `trees::feature_method`). `name` prefixes the frames' names;
/// `progress` gets (done, total) once a frame.
pub fn sample_dataset(
    session: &mut Session,
    dataset: &Dataset,
    name: &str,
    per_frame: usize,
    seed: u64,
    progress: impl FnMut(usize, usize),
) -> Result<Samples> {
    let params = session.engine().params().clone();
    let method = session.methods()[0];
    let planes = vector_names(&params).len();
    let mut out = Samples::new(2 * planes + 1);
    walk(
        session,
        dataset,
        OnBadFrame::Abort,
        progress,
        |session, step| {
            let Step {
                sequence: seq,
                frame: f,
                ..
            } = step;
            let Some(label) = &f.label else {
                return Ok(());
            };
            let results = match session.front(&f.front, Output::ALL)? {
                FrontOutcome::Segmented(r) => r,
                FrontOutcome::Skipped(_) => return Ok(()),
            };
            let features = &results[0].segmentation.features;
            let quartiles = (0..planes)
                .map(|k| plane_quartiles(session.reference(), k, &params, method.name()))
                .collect::<Result<Vec<_>>>()?;
            let frame_no = out.frames.len() as u32;
            let seed = mix(seed ^ mix(frame_no as u64 + 1));
            let h = f.front.height;
            let mut picked = Vec::new();
            for (class, value) in [(1u8, 255u8), (0, 0)] {
                let mut of: Vec<u32> = (0..label.len() as u32)
                    .filter(|&q| label[q as usize] == value)
                    .collect();
                let chosen = choose(&mut of, per_frame / 2, seed + class as u64).to_vec();
                picked.extend(chosen.into_iter().map(|q| (q, class)));
            }
            for (q, class) in picked {
                for (k, (_, plane)) in features.iter().take(planes).enumerate() {
                    let v = plane[q as usize];
                    let (a, c) = quartiles[k];
                    out.columns[k].push(v.min(i32::MAX as u32) as i32);
                    let r = relative(v, a, c).clamp(i32::MIN as i64, i32::MAX as i64);
                    out.columns[planes + k].push(r as i32);
                }
                out.columns[2 * planes].push(((q / f.front.width) * 1024 / h) as i32);
                out.labels.push(class);
                out.frame.push(frame_no);
            }
            out.frames.push(format!("{name}/{}/{}", seq.name, f.name));
            Ok(())
        },
    )?;
    Ok(out)
}

/// What sampling took from one dataset.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SetCount {
    /// The dataset's root, as given.
    pub dataset: String,
    /// Labelled frames sampled.
    pub frames: usize,
    /// Floor samples.
    pub floor: usize,
    /// Obstacle samples.
    pub obstacle: usize,
}

impl fmt::Display for SetCount {
    /// `ROOT — F frames, N floor and M obstacle pixels`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} — {} frames, {} floor and {} obstacle pixels",
            self.dataset, self.frames, self.floor, self.obstacle
        )
    }
}

/// How sampling several datasets goes, as it goes.
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// A dataset's sampling starts.
    Start(&'a Dataset),
    /// Frames of it done, of its frames in all.
    Frames(usize, usize),
    /// It is done, with what it gave.
    Done(&'a SetCount),
}

/// The samples of several datasets and what each gave.
#[derive(Clone, Debug, Default)]
pub struct Sampled {
    /// Every dataset's samples, in order (the frames named
    /// `dataset/sequence/frame`, the dataset by its folder's name).
    pub samples: Samples,
    /// Per dataset, in order, what it gave.
    pub sets: Vec<SetCount>,
}

/// Samples every dataset in turn (`sample_dataset`, each named by
/// `Dataset::name`), reporting each one's start, frames and count.
pub fn sample_datasets(
    session: &mut Session,
    sets: &[Dataset],
    per_frame: usize,
    seed: u64,
    mut progress: impl FnMut(Progress<'_>),
) -> Result<Sampled> {
    let mut all = Sampled::default();
    for ds in sets {
        progress(Progress::Start(ds));
        let s = sample_dataset(session, ds, &ds.name(), per_frame, seed, |d, t| {
            progress(Progress::Frames(d, t))
        })?;
        let count = SetCount {
            dataset: ds.root.display().to_string(),
            frames: s.frames.len(),
            floor: s.classes()[0],
            obstacle: s.classes()[1],
        };
        progress(Progress::Done(&count));
        all.sets.push(count);
        all.samples.extend(s);
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Engine;
    use crate::params::Params;
    use std::path::{Path, PathBuf};

    #[test]
    fn the_total_of_samples_is_capped() {
        assert_eq!(per_frame_within(2000, 100), (2000, false));
        assert_eq!(per_frame_within(10_000, 100_000), (50, true));
        assert_eq!(per_frame_within(10_000, 10_000_000), (2, true));
        assert_eq!(per_frame_within(2000, 0), (2000, false));
        let (k, cut) = per_frame_within(1_000_000, 65);
        assert!(cut && k * 65 <= MAX_SAMPLES && k % 2 == 0);
    }

    #[test]
    fn choose_takes_each_item_at_most_once_and_all_when_asked_for_more() {
        let mut items: Vec<u32> = (0..50).collect();
        let mut picked = choose(&mut items, 20, 7).to_vec();
        picked.sort();
        picked.dedup();
        assert_eq!(picked.len(), 20);
        let mut few = vec![3, 1, 2];
        let mut all = choose(&mut few, 10, 7).to_vec();
        all.sort();
        assert_eq!(all, [1, 2, 3]);
    }

    fn png(path: &Path, width: u32, height: u32) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbImage::from_fn(width, height, |x, y| {
            image::Rgb([(x * 7) as u8, (y * 5) as u8, (x ^ y) as u8])
        })
        .save(path)
        .unwrap();
    }

    /// A one-sequence dataset `name` of two frames, bottom frames and
    /// labels (the left half floor, the right half obstacle).
    fn labelled(base: &Path, name: &str) -> PathBuf {
        let root = base.join(name);
        let (w, h) = (64, 48);
        for f in ["a", "b"] {
            png(&root.join(format!("front/{f}.png")), w, h);
            png(&root.join(format!("bottom/{f}.png")), w, h);
            let label = image::GrayImage::from_fn(w, h, |x, _| {
                image::Luma([if x < w / 2 { 255 } else { 0 }])
            });
            std::fs::create_dir_all(root.join("label")).unwrap();
            label.save(root.join(format!("label/{f}.png"))).unwrap();
        }
        root
    }

    #[test]
    fn every_dataset_is_sampled_in_turn_with_its_count_and_progress() {
        let base = std::env::temp_dir().join(format!("groundseg-sampling-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let sets = [
            Dataset::open(&labelled(&base, "one")).unwrap(),
            Dataset::open(&labelled(&base, "two")).unwrap(),
        ];
        let params = Params::default();
        let method = crate::training::trees::feature_method(&params).unwrap();
        let mut session = Session::new(Engine::reference(params).unwrap(), &[method]);
        let mut events = Vec::new();
        let got = sample_datasets(&mut session, &sets, 10, 1, |p| {
            events.push(match p {
                Progress::Start(ds) => format!("start {}", ds.name()),
                Progress::Frames(d, t) => format!("{d}/{t}"),
                Progress::Done(c) => format!("done {}", c.frames),
            })
        })
        .unwrap();
        let want = [
            "start one",
            "1/2",
            "2/2",
            "done 2",
            "start two",
            "1/2",
            "2/2",
            "done 2",
        ];
        assert_eq!(events, want);
        assert_eq!(got.sets.len(), 2);
        assert_eq!((got.sets[1].floor, got.sets[1].obstacle), (10, 10));
        assert!(got.sets[0]
            .to_string()
            .ends_with("one — 2 frames, 10 floor and 10 obstacle pixels"));
        assert_eq!(got.samples.len(), 40);
        assert_eq!(got.samples.frames[2], "two/two/a");
        // The same run gives the same samples.
        let again = sample_datasets(&mut session, &sets, 10, 1, |_| {}).unwrap();
        assert_eq!(again.samples.columns, got.samples.columns);
        std::fs::remove_dir_all(base).unwrap();
    }
}
