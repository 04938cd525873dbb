//! The fast CPU backend: runs a plan's fused form (`fused`) when it has
//! one and the run asks only for what the fused pass produces (the mask,
//! the counts, the channel plane and the feature buffers); every other run,
//! and every trace and profile, goes to the scalar reference's kernels.
//! Results are the reference's, word for word (the exactness suite holds
//! it to that); only the time differs.

use super::scalar::{bind, run_step, Fill, ScalarBackend};
use super::{Backend, Distributions, PlanId, Trace};
use crate::error::{Error, Result};
use crate::floor::ValueHist;
use crate::fused::colour::{self, ColourTest, FeatureOut, Prepared, Workspace};
use crate::fused::edges;
use crate::fused::laws::{self, Tested};
use crate::fused::{pack_mask, ColourFusion, EdgesFusion, FeaturePass, Fusion, LawsFusion};
use crate::kernels::Kernel;
use crate::plan::{BufId, Plan, Step};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::AtomicU32;

/// The fused CPU path, with the scalar reference for what it does not fuse.
#[derive(Default)]
pub struct FastBackend {
    reference: ScalarBackend,
    prepared: HashMap<PlanId, Prepared>,
    workspace: Workspace,
    laws: laws::Workspace,
    edges: edges::Workspace,
    mask: Vec<u8>,
    pending: Option<Vec<Vec<u32>>>,
}

impl FastBackend {
    /// A fast CPU backend on rayon's global pool.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes the fused pass keeps between frames.
    pub fn workspace_bytes(&self) -> usize {
        self.workspace.bytes() + self.laws.bytes() + self.edges.bytes() + self.mask.capacity()
    }

    fn prepared(&mut self, id: PlanId, f: &ColourFusion, refdata: &[u32]) -> &Prepared {
        let stale = self
            .prepared
            .get(&id)
            .is_none_or(|p| !p.matches(&f.spec, refdata));
        if stale {
            self.prepared.insert(id, Prepared::new(&f.spec, refdata));
        }
        &self.prepared[&id]
    }

    /// The colour family's histogram and statistics buffers, by the fused
    /// features pass (what the family's feature steps would write).
    fn colour_features(
        &mut self,
        id: PlanId,
        plan: &Plan,
        f: &ColourFusion,
        rgb: &[u32],
        refdata: &[u32],
    ) -> Vec<(BufId, Vec<u32>)> {
        let (w, h) = (plan.width as usize, plan.height as usize);
        self.prepared(id, f, refdata);
        let prepared = &self.prepared[&id];
        let (hists, stats) = (zeroed(plan, &f.hists), zeroed(plan, &f.stats));
        let out = FeatureOut {
            hists: hists.iter().map(|b| b.as_slice()).collect(),
            stats: stats.iter().map(|b| b.as_slice()).collect(),
            distances: Vec::new(),
        };
        colour::features(prepared, rgb, w, h, &mut self.workspace, out, None);
        f.hists
            .iter()
            .chain(&f.stats)
            .copied()
            .zip(hists.into_iter().chain(stats).map(colour::into_words))
            .collect()
    }

    /// Runs the fused colour pass for `read`, or None when `read` asks for
    /// a buffer the pass does not produce.
    fn colour(
        &mut self,
        id: PlanId,
        plan: &Plan,
        f: &ColourFusion,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Option<Vec<Vec<u32>>> {
        let (w, h) = (plan.width as usize, plan.height as usize);
        let n = w * h;
        let features =
            |b: &BufId| f.hists.contains(b) || f.stats.contains(b) || f.distances.contains(b);
        let tail = |b: &BufId| Some(*b) == plan.mask || Some(*b) == plan.count;
        if !read
            .iter()
            .all(|b| tail(b) || features(b) || *b == plan.channels)
        {
            return None;
        }
        let max = f.max_outliers;
        self.prepared(id, f, refdata);
        let prepared = &self.prepared[&id];
        let mut buffers: HashMap<BufId, Vec<u32>> = HashMap::new();
        let mut counts = counts_buffer(plan, read);
        self.mask.clear();
        self.mask.resize(n, 0);
        if read.iter().any(features) || plan.mask.is_none() {
            let (hists, stats, distances) = (
                zeroed(plan, &f.hists),
                zeroed(plan, &f.stats),
                zeroed(plan, &f.distances),
            );
            fn slices(v: &[Vec<AtomicU32>]) -> Vec<&[AtomicU32]> {
                v.iter().map(|b| b.as_slice()).collect()
            }
            let out = FeatureOut {
                hists: slices(&hists),
                stats: slices(&stats),
                distances: slices(&distances),
            };
            counts.resize(n, 0);
            let tested = plan
                .mask
                .map(|_| (self.mask.as_mut_slice(), counts.as_mut_slice(), max));
            colour::features(prepared, rgb, w, h, &mut self.workspace, out, tested);
            for (ids, planes) in [
                (&f.hists, hists),
                (&f.stats, stats),
                (&f.distances, distances),
            ] {
                buffers.extend(
                    ids.iter()
                        .copied()
                        .zip(planes.into_iter().map(colour::into_words)),
                );
            }
        } else {
            let c = (!counts.is_empty()).then_some(counts.as_mut_slice());
            colour::run(
                prepared,
                rgb,
                w,
                h,
                max,
                &mut self.workspace,
                &mut self.mask,
                c,
            );
        }
        if let Some(m) = plan.mask {
            buffers.insert(m, pack_mask(&self.mask));
        }
        if let Some(c) = plan.count {
            buffers.insert(c, counts);
        }
        let source = self.workspace.source(&f.spec, rgb);
        Some(read_out(plan, source, read, buffers))
    }

    /// Runs the fused edges pass for `read`, or None when `read` asks for a
    /// buffer the pass does not produce.
    fn edges(
        &mut self,
        plan: &Plan,
        f: &EdgesFusion,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Option<Vec<Vec<u32>>> {
        plan.mask?; // a bottom plan has none: its distributions are made whole
        let (w, h) = (plan.width as usize, plan.height as usize);
        let tail = |b: &BufId| Some(*b) == plan.mask || Some(*b) == plan.count;
        let made = |b: &BufId| *b == f.edgeness || *b == plan.channels || tail(b);
        if !read.iter().all(made) {
            return None;
        }
        let mut buffers: HashMap<BufId, Vec<u32>> = HashMap::new();
        let mut edgeness = read.contains(&f.edgeness).then(|| vec![0u32; w * h]);
        let mut counts = counts_buffer(plan, read);
        self.mask.clear();
        self.mask.resize(w * h, 0);
        let tested = edges::Tested {
            fence: [refdata[0], refdata[1]],
            max_outliers: f.max_outliers,
            mask: &mut self.mask,
            counts: (!counts.is_empty()).then_some(counts.as_mut_slice()),
        };
        let threshold = refdata[f.thr_index as usize];
        let out = edgeness.as_deref_mut();
        edges::run(
            &f.spec,
            rgb,
            w,
            h,
            threshold,
            &mut self.edges,
            out,
            Some(tested),
        );
        if let Some(e) = edgeness {
            buffers.insert(f.edgeness, e);
        }
        if let Some(m) = plan.mask {
            buffers.insert(m, pack_mask(&self.mask));
        }
        if let (Some(c), false) = (plan.count, counts.is_empty()) {
            buffers.insert(c, counts);
        }
        Some(read_out(plan, rgb, read, buffers))
    }

    /// The Laws maps by the fused Laws pass (what the family's steps write).
    fn laws_maps(&mut self, plan: &Plan, f: &LawsFusion, rgb: &[u32]) -> Vec<u32> {
        let (w, h) = (plan.width as usize, plan.height as usize);
        let maps = colour::zeroed(plan.buffers[f.maps].words);
        laws::run(&f.spec, rgb, w, h, &mut self.laws, Some(&maps), None, false);
        colour::into_words(maps)
    }

    /// Runs the fused Laws pass for `read`, or None when `read` asks for a
    /// buffer the pass does not produce.
    fn laws(
        &mut self,
        plan: &Plan,
        f: &LawsFusion,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Option<Vec<Vec<u32>>> {
        let (w, h) = (plan.width as usize, plan.height as usize);
        let n = w * h;
        let tail = |b: &BufId| Some(*b) == plan.mask || Some(*b) == plan.count;
        let made = |b: &BufId| *b == f.maps || *b == plan.channels || tail(b);
        if !read.iter().all(made) || (f.max_outliers.is_none() && read.iter().any(tail)) {
            return None;
        }
        let mut buffers: HashMap<BufId, Vec<u32>> = HashMap::new();
        let maps = read
            .contains(&f.maps)
            .then(|| colour::zeroed(plan.buffers[f.maps].words));
        let mut counts = counts_buffer(plan, read);
        self.mask.clear();
        self.mask.resize(n, 0);
        let tested = f.max_outliers.map(|max| Tested {
            fences: laws::fences(refdata),
            max_outliers: max,
            mask: &mut self.mask,
            counts: (!counts.is_empty()).then_some(counts.as_mut_slice()),
        });
        laws::run(
            &f.spec,
            rgb,
            w,
            h,
            &mut self.laws,
            maps.as_deref(),
            tested,
            false,
        );
        if let Some(maps) = maps {
            buffers.insert(f.maps, colour::into_words(maps));
        }
        if let (Some(m), Some(_)) = (plan.mask, f.max_outliers) {
            buffers.insert(m, pack_mask(&self.mask));
        }
        if let (Some(c), false) = (plan.count, counts.is_empty()) {
            buffers.insert(c, counts);
        }
        Some(read_out(plan, rgb, read, buffers))
    }
}

/// The buffers `read` asks for, in its order, from those a fused pass made
/// (the channel plane computed here when asked): a buffer read twice is
/// cloned, the others are moved out.
fn read_out(
    plan: &Plan,
    rgb: &[u32],
    read: &[BufId],
    mut buffers: HashMap<BufId, Vec<u32>>,
) -> Vec<Vec<u32>> {
    if read.contains(&plan.channels) {
        let mut ch = vec![0u32; 2 * rgb.len()];
        for (d, &px) in ch.chunks_exact_mut(2).zip(rgb) {
            d.copy_from_slice(&crate::twin::colour::channel_words(px));
        }
        buffers.insert(plan.channels, ch);
    }
    read.iter()
        .enumerate()
        .map(|(i, b)| {
            if read[i + 1..].contains(b) {
                buffers[b].clone()
            } else {
                buffers.remove(b).expect("made by the pass")
            }
        })
        .collect()
}

/// Whether a fused pass inside a longer plan writes every buffer of `read`
/// that the steps it replaces write.
fn fills_read(plan: &Plan, pass: &crate::fused::FusedFeatures, read: &[BufId]) -> bool {
    let made: Vec<BufId> = match &pass.pass {
        FeaturePass::Colour(c) => c.hists.iter().chain(&c.stats).copied().collect(),
        FeaturePass::Laws(l) => vec![l.maps],
    };
    plan.steps[pass.steps.clone()]
        .iter()
        .map(|s| s.output())
        .all(|b| made.contains(&b) || !read.contains(&b))
}

/// The counts a fused pass fills: one a pixel when `read` asks for the
/// plan's counts, else none.
fn counts_buffer(plan: &Plan, read: &[BufId]) -> Vec<u32> {
    let asked = read.iter().any(|b| Some(*b) == plan.count);
    vec![
        0u32;
        if asked {
            (plan.width * plan.height) as usize
        } else {
            0
        }
    ]
}

/// Zeroed buffers, the sizes of the plan's buffers `ids`, for a features run.
fn zeroed(plan: &Plan, ids: &[BufId]) -> Vec<Vec<AtomicU32>> {
    ids.iter()
        .map(|&b| colour::zeroed(plan.buffers[b].words))
        .collect()
}

/// One step of a plan without a fused form: the learned classifiers'
/// gathering and scoring in their fast forms (`fused::trees`), the
/// network's kernels (`fused::cnn`), the per-pixel kernels in parallel
/// (`fused::pixels`), every other kernel by its twin.
fn fast_step(step: &Step, buffers: &mut [Vec<u32>]) {
    match step.kernel {
        Kernel::TreeScore => bind(step, buffers, |i, out| {
            crate::fused::trees::score(&step.typed(), i[0], i[1], i[2], out)
        }),
        Kernel::GatherPlanes => bind(step, buffers, |i, out| {
            crate::fused::trees::gather(&step.typed(), i[0], out)
        }),
        Kernel::Conv => bind(step, buffers, |i, out| {
            crate::fused::cnn::run(&step.typed(), i[0], i[1], i[2], out)
        }),
        Kernel::CnnInput => bind(step, buffers, |i, out| {
            crate::fused::cnn::input(&step.typed(), i[0], i[1], out)
        }),
        Kernel::CnnExpand => bind(step, buffers, |i, out| {
            crate::fused::cnn::expand(&step.typed(), i[0], out)
        }),
        Kernel::Colour => bind(step, buffers, |i, out| {
            crate::fused::pixels::colour(&step.typed(), i[0], out)
        }),
        Kernel::UlrichBlur => bind(step, buffers, |i, out| {
            crate::fused::pixels::ulrich_blur(&step.typed(), i[0], out)
        }),
        Kernel::UlrichClassify => bind(step, buffers, |i, out| {
            crate::fused::pixels::ulrich_classify(&step.typed(), i[0], i[1], out)
        }),
        _ => run_step(step, buffers),
    }
}

impl Backend for FastBackend {
    fn kind(&self) -> crate::backend::BackendKind {
        crate::backend::BackendKind::Fast
    }

    fn name(&self) -> String {
        format!(
            "cpu (fused fast path, {} threads)",
            rayon::current_num_threads()
        )
    }

    fn allocates(&self, plan: &Plan) -> bool {
        !matches!(
            plan.fusion,
            Some(Fusion::Colour(_) | Fusion::Laws(_) | Fusion::Edges(_))
        )
    }

    fn distributions(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
    ) -> Result<Option<Distributions>> {
        if plan.mask.is_some() {
            return Ok(None); // a front plan
        }
        let (w, h) = (plan.width as usize, plan.height as usize);
        let none = Distributions {
            features: Vec::new(),
            whole_hist: Vec::new(),
            gradient_sum: 0,
            edge_pixels: 0,
            map_sums: Vec::new(),
        };
        Ok(match &plan.fusion {
            Some(Fusion::Colour(f)) if f.spec.test == ColourTest::None => {
                self.prepared(id, f, &[]);
                let d = colour::distributions(&self.prepared[&id], rgb, w, h, &mut self.workspace);
                Some(Distributions {
                    features: d
                        .features
                        .iter()
                        .map(|c| ValueHist::from_dense(c))
                        .collect(),
                    whole_hist: d.whole,
                    ..none
                })
            }
            Some(Fusion::Edges(f)) => {
                // The frame's own threshold, then its edgeness (as the
                // engine does from the plan's gradient and edgeness planes).
                let gradient_sum = edges::gradient_sum(rgb, w, h, &mut self.edges);
                let threshold = gradient_sum.div_ceil((w * h) as u64) as u32;
                let mut edgeness = vec![0u32; w * h];
                edges::run(
                    &f.spec,
                    rgb,
                    w,
                    h,
                    threshold,
                    &mut self.edges,
                    Some(&mut edgeness),
                    None,
                );
                Some(Distributions {
                    features: vec![ValueHist::of(&edgeness)],
                    gradient_sum,
                    edge_pixels: self.edges.edge_count(),
                    ..none
                })
            }
            Some(Fusion::Laws(f)) if f.max_outliers.is_none() => {
                let maps = self.laws_maps(plan, f, rgb);
                let (features, map_sums) = maps
                    .par_chunks(w * h)
                    .take(plan.features.iter().map(|f| f.planes as usize).sum())
                    .map(|m| (ValueHist::of(m), m.iter().map(|&v| v as u64).sum::<u64>()))
                    .unzip();
                Some(Distributions {
                    features,
                    map_sums,
                    ..none
                })
            }
            _ => None,
        })
    }

    fn submit(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<()> {
        super::idle_for_submit(&self.pending)?;
        let (fused, fills) = match &plan.fusion {
            Some(Fusion::Colour(f)) => (self.colour(id, plan, f, rgb, refdata, read), Vec::new()),
            Some(Fusion::Laws(f)) => (self.laws(plan, f, rgb, refdata, read), Vec::new()),
            Some(Fusion::Edges(f)) => (self.edges(plan, f, rgb, refdata, read), Vec::new()),
            // Fills only when `read` asks for nothing a fill leaves unwritten
            // (the scratch buffers of the steps it replaces).
            Some(Fusion::Features(passes)) if passes.iter().all(|p| fills_read(plan, p, read)) => {
                let fills = passes
                    .iter()
                    .map(|p| Fill {
                        steps: p.steps.clone(),
                        buffers: match &p.pass {
                            FeaturePass::Colour(c) => {
                                self.colour_features(id, plan, c, rgb, refdata)
                            }
                            FeaturePass::Laws(l) => vec![(l.maps, self.laws_maps(plan, l, rgb))],
                        },
                    })
                    .collect();
                (None, fills)
            }
            Some(Fusion::Features(_)) | None => (None, Vec::new()),
        };
        self.pending = Some(match fused {
            Some(out) => out,
            None => {
                self.reference
                    .submit_with(id, plan, rgb, refdata, read, fast_step, fills)?;
                self.reference.collect()?
            }
        });
        Ok(())
    }

    fn collect(&mut self) -> Result<Vec<Vec<u32>>> {
        self.pending
            .take()
            .ok_or_else(|| Error::Backend("collect: nothing was submitted".into()))
    }

    fn trace(&mut self, id: PlanId, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Trace> {
        self.reference.trace(id, plan, rgb, refdata)
    }

    fn profile(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
    ) -> Result<Vec<(String, f64)>> {
        self.reference.profile(id, plan, rgb, refdata)
    }

    fn release(&mut self, id: PlanId) {
        self.prepared.remove(&id);
        self.reference.release(id);
    }
}
