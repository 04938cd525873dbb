//! The engine: one type over every backend. Bottom frames in (building the
//! reference), front frame and method in, mask (and, when asked, counts
//! and features) out. It owns the one plan cache: plans are built once per
//! `PlanKey` (frame size and role; the parameters are the engine's) and
//! kept, least recently used first out, while their buffers fit in
//! `PLAN_BUDGET_BYTES`; a backend frees a plan's resources when the engine
//! drops it. The engine is `Send`, so a live loop can own it on a thread
//! of its own, and a run is two steps (`submit`, `collect`).

use crate::backend::scalar::ScalarBackend;
use crate::backend::{Backend, PlanId, Trace};
use crate::cpu::common::channel_value;
use crate::cpu::hist_columns::bin_of;
use crate::error::Result;
use crate::family::Family;
use crate::frame::Frame;
use crate::gpu::{GpuBackend, GpuContext};
use crate::methods::{build_plan, Method, PlanKey, Role};
use crate::params::Params;
use crate::plan::{unpack_plane, BufId, Plan};
use crate::reference::{BottomFrame, Reference};
use std::collections::HashMap;
use std::time::Instant;

/// The plan cache's budget: plans are dropped, least recently used first,
/// while their buffers together exceed this (the plan in use always stays).
pub const PLAN_BUDGET_BYTES: u64 = 1 << 30;

/// Which backend to run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// The scalar CPU reference.
    Cpu,
    /// A GPU adapter: the best one, or the one named (see `GpuContext::open`).
    Gpu(Option<String>),
}

/// What a segmentation reads back besides the mask.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Output {
    /// The per-pixel count of failed tests.
    pub counts: bool,
    /// Every feature plane, named.
    pub features: bool,
}

impl Output {
    /// The mask only (what a live loop needs).
    pub const MASK: Output = Output {
        counts: false,
        features: false,
    };
    /// The mask and the counts (threshold sweeps).
    pub const COUNTS: Output = Output {
        counts: true,
        features: false,
    };
    /// Everything (inspection, `segment --features`).
    pub const ALL: Output = Output {
        counts: true,
        features: true,
    };
}

/// The result of segmenting one front frame.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// Width of the frame.
    pub width: u32,
    /// Height of the frame.
    pub height: u32,
    /// 255 floor, 0 obstacle, one byte a pixel (after the floor-region rule).
    pub mask: Vec<u8>,
    /// With `Output::counts`: failed tests per pixel (else empty).
    pub outliers: Vec<u32>,
    /// With `Output::features`: every feature plane, named, one value a pixel.
    pub features: Vec<(String, Vec<u32>)>,
    /// The capture time of the frame it came from.
    pub captured: Option<Instant>,
}

/// A front frame submitted and not yet collected (`Engine::collect`).
#[must_use = "a submitted run must be collected"]
pub struct Submitted {
    key: PlanKey,
    output: Output,
    captured: Option<Instant>,
}

struct Cached {
    id: PlanId,
    plan: Plan,
    last_used: u64,
}

/// Plans by key, with the eviction policy above.
#[derive(Default)]
struct PlanCache {
    plans: HashMap<PlanKey, Cached>,
    next_id: PlanId,
    clock: u64,
}

impl PlanCache {
    /// Builds the plan on first use and drops old ones over the budget,
    /// telling the backend to free them.
    fn get(&mut self, key: PlanKey, params: &Params, backend: &mut dyn Backend) -> Result<()> {
        self.clock += 1;
        if let Some(c) = self.plans.get_mut(&key) {
            c.last_used = self.clock;
            return Ok(());
        }
        let plan = build_plan(key, params)?;
        self.next_id += 1;
        self.plans.insert(
            key,
            Cached {
                id: self.next_id,
                plan,
                last_used: self.clock,
            },
        );
        loop {
            let total: u64 = self.plans.values().map(|c| c.plan.bytes()).sum();
            if total <= PLAN_BUDGET_BYTES || self.plans.len() <= 1 {
                break;
            }
            let oldest = *self
                .plans
                .iter()
                .filter(|(k, _)| **k != key)
                .min_by_key(|(_, c)| c.last_used)
                .map(|(k, _)| k)
                .expect("more than one plan");
            let dropped = self.plans.remove(&oldest).expect("present");
            backend.release(dropped.id);
        }
        Ok(())
    }
}

/// The segmentation engine.
pub struct Engine {
    backend: Box<dyn Backend>,
    params: Params,
    cache: PlanCache,
    /// Per method: the reference version and the reference data made from it.
    refdata: HashMap<Method, (u64, Vec<u32>)>,
}

impl Engine {
    /// An engine on a given backend.
    pub fn new(backend: Box<dyn Backend>, params: Params) -> Result<Engine> {
        params.validate()?;
        Ok(Engine {
            backend,
            params,
            cache: PlanCache::default(),
            refdata: HashMap::new(),
        })
    }

    /// An engine on the scalar CPU reference.
    pub fn cpu(params: Params) -> Result<Engine> {
        Engine::new(Box::new(ScalarBackend::new()), params)
    }

    /// An engine on a GPU adapter (errors when there is none).
    pub fn gpu(params: Params, adapter: Option<&str>) -> Result<Engine> {
        let backend = GpuBackend::new(GpuContext::open(adapter)?)?;
        Engine::new(Box::new(backend), params)
    }

    /// An engine on the chosen backend.
    pub fn open(choice: &BackendChoice, params: Params) -> Result<Engine> {
        match choice {
            BackendChoice::Cpu => Engine::cpu(params),
            BackendChoice::Gpu(a) => Engine::gpu(params, a.as_deref()),
        }
    }

    /// The same backend with other parameters (plans are rebuilt).
    pub fn with_params(self, params: Params) -> Result<Engine> {
        let mut backend = self.backend;
        for c in self.cache.plans.values() {
            backend.release(c.id);
        }
        Engine::new(backend, params)
    }

    /// What runs the engine.
    pub fn backend_name(&self) -> String {
        self.backend.name()
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The plan for a size and role, built on first use.
    pub fn plan(&mut self, width: u32, height: u32, role: Role) -> Result<&Plan> {
        let key = PlanKey {
            width,
            height,
            role,
        };
        self.cache.get(key, &self.params, self.backend.as_mut())?;
        Ok(&self.cache.plans[&key].plan)
    }

    /// Runs the plan of `key` on a frame and returns the `read` buffers.
    fn run(
        &mut self,
        frame: &Frame,
        key: PlanKey,
        refdata: Option<&[u32]>,
        read: impl Fn(&Plan) -> Vec<BufId>,
    ) -> Result<Vec<Vec<u32>>> {
        self.cache.get(key, &self.params, self.backend.as_mut())?;
        let c = &self.cache.plans[&key];
        let zeros;
        let refdata = match refdata {
            Some(r) => r,
            None => {
                zeros = vec![0; c.plan.layout.len as usize];
                &zeros
            }
        };
        self.backend
            .submit(c.id, &c.plan, &frame.pixels, refdata, &read(&c.plan))?;
        self.backend.collect()
    }

    fn key(frame: &Frame, role: Role) -> PlanKey {
        PlanKey {
            width: frame.width,
            height: frame.height,
            role,
        }
    }

    /// Computes a bottom frame's features of one family for the reference.
    pub fn bottom_features(&mut self, frame: &Frame, family: Family) -> Result<BottomFrame> {
        let key = Engine::key(frame, Role::Bottom(family));
        let pixels = frame.pixels.len() as u64;
        let mut refdata = None;
        let (mut gradient_sum, mut edge_pixels) = (0, 0);
        if family == Family::Edges {
            // The frame's own mean magnitude is the threshold of its edgeness.
            let grad = self.run(frame, key, None, |p| {
                vec![p.gradient.expect("edges plans have a gradient")]
            })?;
            gradient_sum = grad[0].iter().map(|&g| g as u64).sum::<u64>();
            let threshold = gradient_sum.div_ceil(pixels) as u32;
            edge_pixels = grad[0].iter().filter(|&&g| g >= threshold).count() as u64;
            let layout = self.cache.plans[&key].plan.layout;
            let mut r = vec![0; layout.len as usize];
            r[layout.thr_index as usize] = threshold;
            refdata = Some(r);
        }
        let mut out = self.run(frame, key, refdata.as_deref(), |p| {
            p.features
                .iter()
                .map(|f| f.buf)
                .chain([p.channels])
                .collect()
        })?;
        let channels = out.pop().expect("the channel plane is read last");
        let plan = &self.cache.plans[&key].plan;
        let mut features = Vec::new();
        for (f, data) in plan.features.iter().zip(&out) {
            for k in 0..f.planes {
                features.push(unpack_plane(f, data, k, frame.width, frame.height));
            }
        }
        // Whole-image bin counts per channel, from the engine's channel plane.
        let bins = self.params.bins;
        let whole_hist = family
            .channels()
            .iter()
            .map(|&(channel, range, _)| {
                let mut h = vec![0u64; bins as usize];
                for p in 0..frame.pixels.len() {
                    let word = channels[2 * p + (channel / 4) as usize];
                    h[bin_of(channel_value(word, channel), bins, range) as usize] += 1;
                }
                h
            })
            .collect();
        let map_sums = if family == Family::Laws {
            features
                .iter()
                .map(|p| p.iter().map(|&v| v as u64).sum())
                .collect()
        } else {
            Vec::new()
        };
        Ok(BottomFrame {
            family,
            pixels,
            features,
            whole_hist,
            gradient_sum,
            edge_pixels,
            map_sums,
        })
    }

    /// Adds a front frame's trapezoid to the reference of Ulrich's methods
    /// (the trapezoid of the previous `ulrich.history` front frames is the
    /// reference of the next).
    pub fn observe_front(&mut self, reference: &mut Reference, frame: &Frame) -> Result<()> {
        let key = Engine::key(frame, Role::Bottom(Family::Ulrich));
        let out = self.run(frame, key, None, |p| vec![p.channels])?;
        let u = &self.params.ulrich;
        let hist = crate::methods::ulrich::trapezoid_hist(&out[0], frame.width, frame.height, u);
        reference.push_front(hist, u.history as usize);
        Ok(())
    }

    /// Adds a bottom frame to the reference, for each family given.
    pub fn observe_bottom(
        &mut self,
        reference: &mut Reference,
        frame: &Frame,
        families: &[Family],
    ) -> Result<()> {
        for &f in families {
            let b = self.bottom_features(frame, f)?;
            reference.push(b);
        }
        Ok(())
    }

    /// The front plan of a method for this frame, and its reference data
    /// made again only when the reference has changed.
    fn front(&mut self, frame: &Frame, reference: &Reference, method: Method) -> Result<PlanKey> {
        let key = Engine::key(frame, Role::Front(method));
        self.cache.get(key, &self.params, self.backend.as_mut())?;
        let fresh = self
            .refdata
            .get(&method)
            .is_some_and(|(v, _)| *v == reference.version());
        if !fresh {
            let layout = self.cache.plans[&key].plan.layout;
            let data = method.refdata(reference, &self.params, &layout)?;
            self.refdata.insert(method, (reference.version(), data));
        }
        Ok(key)
    }

    /// The backend, the cached plan and the reference data of a front run.
    fn front_inputs(
        &mut self,
        key: PlanKey,
        method: Method,
    ) -> (&mut dyn Backend, &Cached, &[u32]) {
        (
            self.backend.as_mut(),
            &self.cache.plans[&key],
            &self.refdata[&method].1,
        )
    }

    /// Starts segmenting a front frame with a method against the reference;
    /// on a GPU this returns once the work is submitted. `collect` finishes it.
    pub fn submit(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
        output: Output,
    ) -> Result<Submitted> {
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let read = read_set(&c.plan, output);
        backend.submit(c.id, &c.plan, &frame.pixels, refdata, &read)?;
        Ok(Submitted {
            key,
            output,
            captured: frame.captured,
        })
    }

    /// Waits for a submitted frame and returns its segmentation.
    pub fn collect(&mut self, submitted: Submitted) -> Result<Segmentation> {
        let out = self.backend.collect()?;
        let plan = &self.cache.plans[&submitted.key].plan;
        Ok(self.segmentation(plan, submitted.output, out, submitted.captured))
    }

    fn segmentation(
        &self,
        plan: &Plan,
        output: Output,
        mut out: Vec<Vec<u32>>,
        captured: Option<Instant>,
    ) -> Segmentation {
        let (w, h) = (plan.width, plan.height);
        let n = (w * h) as usize;
        let mut rest = out.drain(..);
        let raw = bytemuck::cast_slice::<u32, u8>(&rest.next().expect("the mask"))[..n].to_vec();
        let mask = crate::nav::floor_region(raw, w as usize, h as usize, self.params.floor_region);
        let outliers = if output.counts {
            rest.next().expect("the counts")
        } else {
            Vec::new()
        };
        let mut features = Vec::new();
        if output.features {
            for (f, data) in plan.features.iter().chain(plan.tested_only()).zip(rest) {
                for k in 0..f.planes {
                    features.push((f.names[k as usize].clone(), unpack_plane(f, &data, k, w, h)));
                }
            }
        }
        Segmentation {
            width: w,
            height: h,
            mask,
            outliers,
            features,
            captured,
        }
    }

    /// Segments a front frame with a method against the reference.
    pub fn segment(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
        output: Output,
    ) -> Result<Segmentation> {
        let s = self.submit(frame, reference, method, output)?;
        self.collect(s)
    }

    /// Runs a method's front plan step by step and returns every step's
    /// output buffer (the exactness tests compare these across backends).
    pub fn trace(&mut self, frame: &Frame, reference: &Reference, method: Method) -> Result<Trace> {
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        backend.trace(c.id, &c.plan, &frame.pixels, refdata)
    }

    /// Runs a method's front plan and returns the final contents of every
    /// buffer of the plan, from the backend's real (single-submission) path.
    pub fn all_buffers(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
    ) -> Result<Vec<Vec<u32>>> {
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let all: Vec<BufId> = (0..c.plan.buffers.len()).collect();
        backend.submit(c.id, &c.plan, &frame.pixels, refdata, &all)?;
        self.backend.collect()
    }

    /// Times each step of a method's plan on this frame (profiling only).
    pub fn profile(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
    ) -> Result<Vec<(String, f64)>> {
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        backend.profile(c.id, &c.plan, &frame.pixels, refdata)
    }
}

/// The buffers a front run reads back: the mask, then as asked the counts
/// and the feature (then distance) buffers.
fn read_set(plan: &Plan, output: Output) -> Vec<BufId> {
    let mut v = vec![plan.mask.expect("front plan")];
    if output.counts {
        v.push(plan.count.expect("front plan"));
    }
    if output.features {
        v.extend(
            plan.features
                .iter()
                .chain(plan.tested_only())
                .map(|f| f.buf),
        );
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_engine_can_move_to_a_thread() {
        fn send<T: Send>() {}
        send::<Engine>();
        send::<Segmentation>();
    }
}
