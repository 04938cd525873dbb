//! The engine: one type over every backend. Bottom frames in (building the
//! reference), front frame and method in, mask (and, when asked, counts
//! and features) out. It owns the one plan cache: plans are built once per
//! `PlanKey` (frame size and role; the parameters are the engine's) and
//! kept, least recently used first out, while their buffers fit in
//! `PLAN_BUDGET_BYTES`; a backend frees a plan's resources when the engine
//! drops it. The engine is `Send`, so a live loop can own it on a thread
//! of its own, and a run is two steps (`submit`, `collect`).

use crate::backend::fast::FastBackend;
use crate::backend::scalar::ScalarBackend;
use crate::backend::{Backend, Trace};
use crate::error::{Error, Result};
use crate::floor::FloorModel;
use crate::frame::Frame;
use crate::gpu::{GpuBackend, GpuContext};
use crate::methods::{Method, PlanKey, Role};
use crate::params::Params;
use crate::plan::{unpack_plane, BufId, Plan};
use std::collections::HashMap;
use std::time::Instant;

mod bands;
mod bottom;
mod cache;
mod choice;
mod output;

pub use bands::{BAND_PLAN_BYTES, WHOLE_PLAN_BYTES};
pub use cache::PLAN_BUDGET_BYTES;
use cache::{Cached, PlanCache};
pub use choice::{choose, BackendChoice};
pub use output::{Output, Segmentation, Submitted};

/// The segmentation engine.
pub struct Engine {
    backend: Box<dyn Backend>,
    params: Params,
    cache: PlanCache,
    /// Per method: the reference version and the reference data made from it.
    refdata: HashMap<Method, (u64, Vec<u32>)>,
    /// Runs submitted and not collected (at most the backend's `depth`):
    /// while any is, nothing may build or evict a plan.
    in_flight: usize,
    /// The engine's own bound on one buffer's bytes (`with_buffer_limit`).
    buffer_limit: Option<u64>,
    /// Per frame size and role: whether its plan runs in row bands, and how.
    bands: HashMap<PlanKey, Option<bands::Bands>>,
    /// A banded front run, done at `submit`, waiting for `collect`.
    finished: Option<Vec<Vec<u32>>>,
    /// Runs submitted and collected so far: `collect` takes the runs in
    /// the order they were submitted.
    submitted: u64,
    collected: u64,
}

impl Engine {
    /// An engine on a given backend.
    pub fn new(backend: Box<dyn Backend>, params: Params) -> Result<Engine> {
        params.validate()?;
        Ok(Engine {
            backend,
            params,
            cache: PlanCache::new(PLAN_BUDGET_BYTES),
            refdata: HashMap::new(),
            in_flight: 0,
            buffer_limit: None,
            bands: HashMap::new(),
            finished: None,
            submitted: 0,
            collected: 0,
        })
    }

    /// The same engine holding at most `bytes` in one buffer: a frame whose
    /// plan has a larger one runs in row bands, as on a GPU whose binding
    /// limit it exceeds (docs/SPEC.md, "Row bands").
    pub fn with_buffer_limit(mut self, bytes: u64) -> Engine {
        self.buffer_limit = Some(bytes);
        self.bands.clear();
        self
    }

    /// An engine on the fast CPU path (`backend::fast`).
    pub fn fast(params: Params) -> Result<Engine> {
        Engine::new(Box::new(FastBackend::new()), params)
    }

    /// An engine on the scalar CPU reference.
    pub fn reference(params: Params) -> Result<Engine> {
        Engine::new(Box::new(ScalarBackend::new()), params)
    }

    /// An engine on a GPU adapter (errors when there is none).
    pub fn gpu(params: Params, adapter: Option<&str>) -> Result<Engine> {
        let backend = GpuBackend::new(GpuContext::open(adapter)?)?;
        Engine::new(Box::new(backend), params)
    }

    /// An engine on the chosen backend (`Auto` resolved by `choose`).
    pub fn open(choice: &BackendChoice, params: Params) -> Result<Engine> {
        Engine::open_explained(choice, params).map(|(engine, _)| engine)
    }

    /// An engine on the chosen backend, and a line saying what was chosen
    /// and why. `Auto` falls back to the fast CPU path, saying so, when
    /// its hardware adapter does not open.
    pub fn open_explained(choice: &BackendChoice, params: Params) -> Result<(Engine, String)> {
        let adapters = if *choice == BackendChoice::Auto {
            crate::gpu::adapter_kinds()
        } else {
            Vec::new()
        };
        let (resolved, why) = choose(choice, &adapters);
        let engine = match &resolved {
            BackendChoice::Reference => Engine::reference(params),
            BackendChoice::Fast | BackendChoice::Auto => Engine::fast(params),
            BackendChoice::Gpu(a) => Engine::gpu(params, a.as_deref()),
            BackendChoice::GpuNumber(k) => {
                let opened = GpuContext::open_nth(*k).and_then(GpuBackend::new);
                match opened {
                    Ok(backend) => Engine::new(Box::new(backend), params),
                    Err(e) if *choice == BackendChoice::Auto => {
                        let engine = Engine::fast(params)?;
                        let why = format!("auto: {e}; the fast CPU path instead");
                        return Ok((engine, why));
                    }
                    Err(e) => Err(e),
                }
            }
        }?;
        Ok((engine, why))
    }

    /// Which kind of backend runs the engine.
    pub fn backend_kind(&self) -> crate::backend::BackendKind {
        self.backend.kind()
    }

    /// The same backend with other parameters (plans are rebuilt).
    /// A run still in flight is collected and dropped first.
    pub fn with_params(self, params: Params) -> Result<Engine> {
        let mut backend = self.backend;
        if self.finished.is_none() {
            for _ in 0..self.in_flight {
                let _ = backend.collect();
            }
        }
        for c in self.cache.plans.values() {
            backend.release(c.id);
        }
        let engine = Engine::new(backend, params)?;
        Ok(match self.buffer_limit {
            Some(bytes) => engine.with_buffer_limit(bytes),
            None => engine,
        })
    }

    /// Runs the backend holds in flight at once (`submit_next`).
    pub fn depth(&self) -> usize {
        self.backend.depth()
    }

    /// What runs the engine.
    pub fn backend_name(&self) -> String {
        self.backend.name()
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// An error while a submitted run waits to be collected: until then
    /// nothing may build, evict or run a plan.
    fn idle(&self) -> Result<()> {
        if self.in_flight > 0 {
            return Err(crate::error::Error::Backend(
                "a run is in flight; collect it first".into(),
            ));
        }
        Ok(())
    }

    /// The plan for a size and role, built on first use (an error where
    /// frames of that size run in row bands on this backend: no plan of
    /// the whole frame is made).
    pub fn plan(&mut self, width: u32, height: u32, role: Role) -> Result<&Plan> {
        self.idle()?;
        let key = PlanKey {
            width,
            height,
            role,
        };
        self.whole(key, "its plan")?;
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
        self.idle()?;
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

    /// The front plan of a method for this frame, and its reference data
    /// made again only when the reference has changed.
    fn front(&mut self, frame: &Frame, reference: &FloorModel, method: Method) -> Result<PlanKey> {
        self.front_plan(Engine::key(frame, Role::Front(method)), reference, method)
    }

    /// `front` for a plan key (a whole frame's or a band's).
    fn front_plan(
        &mut self,
        key: PlanKey,
        reference: &FloorModel,
        method: Method,
    ) -> Result<PlanKey> {
        self.idle()?;
        self.cache.get(key, &self.params, self.backend.as_mut())?;
        self.fresh_refdata(key, reference, method)?;
        Ok(key)
    }

    /// Remakes the method's reference data for the cached plan of `key`
    /// when the reference has changed since it was made.
    fn fresh_refdata(
        &mut self,
        key: PlanKey,
        reference: &FloorModel,
        method: Method,
    ) -> Result<()> {
        let fresh = self
            .refdata
            .get(&method)
            .is_some_and(|(v, _)| *v == reference.version());
        if !fresh {
            let layout = self.cache.plans[&key].plan.layout;
            let data = method.refdata(reference, &self.params, &layout)?;
            self.refdata.insert(method, (reference.version(), data));
        }
        Ok(())
    }

    /// The backend, the cached plan and the reference data of a front run
    /// on a whole frame (the rows' words, where the layout has them, say
    /// rows 0.. of a frame of the plan's height).
    fn front_inputs(
        &mut self,
        key: PlanKey,
        method: Method,
    ) -> (&mut dyn Backend, &Cached, std::borrow::Cow<'_, [u32]>) {
        let c = &self.cache.plans[&key];
        let refdata = c
            .plan
            .layout
            .placed(&self.refdata[&method].1, 0, c.plan.height);
        (self.backend.as_mut(), c, refdata)
    }

    /// Starts segmenting a front frame with a method against the reference;
    /// on a GPU this returns once the work is submitted. `collect` finishes it.
    pub fn submit(
        &mut self,
        frame: &Frame,
        reference: &FloorModel,
        method: Method,
        output: Output,
    ) -> Result<Submitted> {
        let whole = Engine::key(frame, Role::Front(method));
        if let Some(bands) = self.bands(whole)? {
            // Too large for the backend's buffers: every band runs now, and
            // `collect` returns the stitched result.
            let key = PlanKey {
                height: bands.rows,
                ..whole
            };
            self.front_plan(key, reference, method)?;
            let refdata = self.refdata[&method].1.clone();
            let (out, _) = self.run_rows(frame, whole, Some(&refdata), |p| read_set(p, output))?;
            self.finished = Some(out);
            self.in_flight = 1;
            return Ok(self.token(key, frame, output));
        }
        let key = self.front_plan(whole, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let read = read_set(&c.plan, output);
        backend.submit(c.id, &c.plan, &frame.pixels, &refdata, &read)?;
        self.in_flight = 1;
        Ok(self.token(key, frame, output))
    }

    /// The token of the run just submitted, numbered in order.
    fn token(&mut self, key: PlanKey, frame: &Frame, output: Output) -> Submitted {
        self.submitted += 1;
        Submitted {
            key,
            seq: self.submitted - 1,
            height: frame.height,
            output,
            captured: frame.captured,
            attitude: frame.attitude,
        }
    }

    /// Whether `submit_next` can take a run now (the backend has room, and
    /// no banded run, done whole at `submit`, waits to be collected).
    pub fn can_submit_next(&self) -> bool {
        self.in_flight == 0 || (self.finished.is_none() && self.in_flight < self.backend.depth())
    }

    /// `submit` while runs are in flight, on a backend that holds more
    /// than one (`Backend::depth`; a GPU queues frame N+1's upload and
    /// dispatches behind frame N): only with a plan already made, so that
    /// nothing is built or evicted; the reference data is remade when the
    /// reference has changed. `collect` returns the runs in order.
    pub fn submit_next(
        &mut self,
        frame: &Frame,
        reference: &FloorModel,
        method: Method,
        output: Output,
    ) -> Result<Submitted> {
        if self.in_flight == 0 {
            return self.submit(frame, reference, method, output);
        }
        let key = Engine::key(frame, Role::Front(method));
        let busy = |why: &str| Err(Error::Backend(format!("{why}; collect a run first")));
        if self.finished.is_some() || self.in_flight >= self.backend.depth() {
            return busy(&format!(
                "{} holds {} run(s) in flight",
                self.backend.name(),
                self.backend.depth()
            ));
        }
        if !self.cache.plans.contains_key(&key) {
            return busy("a run behind another needs a plan already made");
        }
        self.fresh_refdata(key, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let read = read_set(&c.plan, output);
        backend.submit(c.id, &c.plan, &frame.pixels, &refdata, &read)?;
        self.in_flight += 1;
        Ok(self.token(key, frame, output))
    }

    /// Segments a stream of front frames with up to the backend's `depth`
    /// runs in flight (on a GPU, frame N+1 is uploaded and queued while
    /// frame N computes), as `segment` would one by one.
    pub fn segment_stream(
        &mut self,
        frames: &[&Frame],
        reference: &FloorModel,
        method: Method,
        output: Output,
    ) -> Result<Vec<Segmentation>> {
        let mut out = Vec::with_capacity(frames.len());
        let mut queued = std::collections::VecDeque::new();
        let mut next = frames.iter();
        let result = loop {
            let f = next.next();
            // Collect while the engine has no room (or the frames are done).
            let mut failed = None;
            while !queued.is_empty() && (f.is_none() || !self.can_submit_next()) {
                match self.collect(queued.pop_front().expect("one queued")) {
                    Ok(seg) => out.push(seg),
                    Err(e) => {
                        failed = Some(e);
                        break;
                    }
                }
            }
            if let Some(e) = failed {
                break Err(e);
            }
            let Some(f) = f else { break Ok(()) };
            match self.submit_next(f, reference, method, output) {
                Ok(s) => queued.push_back(s),
                Err(e) => break Err(e),
            }
        };
        if let Err(e) = result {
            // Nothing is left in flight behind an error.
            for s in queued {
                let _ = self.collect(s);
            }
            return Err(e);
        }
        Ok(out)
    }

    /// Waits for a submitted frame and returns its segmentation. Runs come
    /// back in the order they were submitted: collecting a later run first
    /// drops the runs before it (their tokens then give an error).
    pub fn collect(&mut self, submitted: Submitted) -> Result<Segmentation> {
        if submitted.seq < self.collected {
            return Err(Error::Backend(format!(
                "run {} was collected or dropped already (runs come back in the order they were submitted)",
                submitted.seq
            )));
        }
        // A later run collected first drops the runs before it, so that
        // every result is its own token's and nothing is left behind.
        while self.collected < submitted.seq {
            self.collected += 1;
            self.in_flight = self.in_flight.saturating_sub(1);
            if self.finished.take().is_none() {
                let _ = self.backend.collect();
            }
        }
        self.collected += 1;
        self.in_flight = self.in_flight.saturating_sub(1);
        let out = match self.finished.take() {
            Some(out) => out,
            None => self.backend.collect()?,
        };
        let plan = &self.cache.plans[&submitted.key].plan;
        Ok(self.segmentation(
            plan,
            submitted.height,
            submitted.output,
            out,
            (submitted.captured, submitted.attitude),
        ))
    }

    /// The segmentation of a run's buffers, laid out for a frame of the
    /// plan's width and `h` rows (the plan's own height, or the whole
    /// frame's when the plan is a band's), for a frame captured and taken
    /// as the pair says (its capture time and attitude).
    fn segmentation(
        &self,
        plan: &Plan,
        h: u32,
        output: Output,
        mut out: Vec<Vec<u32>>,
        (captured, attitude): (Option<Instant>, Option<crate::camera::Attitude>),
    ) -> Segmentation {
        let w = plan.width;
        let n = (w * h) as usize;
        let mut rest = out.drain(..);
        let raw = bytemuck::cast_slice::<u32, u8>(&rest.next().expect("the mask"))[..n].to_vec();
        let rule = self.params.floor_region;
        let mask = crate::nav::floor_region(raw, w as usize, h as usize, rule, attitude);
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
        reference: &FloorModel,
        method: Method,
        output: Output,
    ) -> Result<Segmentation> {
        let s = self.submit(frame, reference, method, output)?;
        self.collect(s)
    }

    /// Segments several front frames of one size with a method against the
    /// reference in one run of the backend (on a GPU, one submission), as
    /// `segment` would one by one.
    pub fn segment_batch(
        &mut self,
        frames: &[&Frame],
        reference: &FloorModel,
        method: Method,
        output: Output,
    ) -> Result<Vec<Segmentation>> {
        let Some(first) = frames.first() else {
            return Ok(Vec::new());
        };
        if let Some(f) = frames
            .iter()
            .find(|f| (f.width, f.height) != (first.width, first.height))
        {
            return Err(Error::FrameSize {
                width: f.width,
                height: f.height,
                reason: format!(
                    "a batch's frames share one size, and its first is {}x{}",
                    first.width, first.height
                ),
            });
        }
        if self
            .bands(Engine::key(first, Role::Front(method)))?
            .is_some()
        {
            return frames
                .iter()
                .map(|f| self.segment(f, reference, method, output))
                .collect();
        }
        let key = self.front(first, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let read = read_set(&c.plan, output);
        let rgbs: Vec<&[u32]> = frames.iter().map(|f| f.pixels.as_slice()).collect();
        let outs = backend.run_batch(c.id, &c.plan, &rgbs, &refdata, &read)?;
        let plan = &self.cache.plans[&key].plan;
        Ok(outs
            .into_iter()
            .zip(frames)
            .map(|(out, f)| {
                self.segmentation(plan, f.height, output, out, (f.captured, f.attitude))
            })
            .collect())
    }

    /// Runs a method's front plan step by step and returns every step's
    /// output buffer (the exactness tests compare these across backends).
    pub fn trace(
        &mut self,
        frame: &Frame,
        reference: &FloorModel,
        method: Method,
    ) -> Result<Trace> {
        self.whole(Engine::key(frame, Role::Front(method)), "a trace")?;
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        backend.trace(c.id, &c.plan, &frame.pixels, &refdata)
    }

    /// Runs a method's front plan and returns the final contents of every
    /// buffer of the plan, from the backend's real (single-submission) path.
    pub fn all_buffers(
        &mut self,
        frame: &Frame,
        reference: &FloorModel,
        method: Method,
    ) -> Result<Vec<Vec<u32>>> {
        self.whole(Engine::key(frame, Role::Front(method)), "every buffer")?;
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        let all: Vec<BufId> = (0..c.plan.buffers.len()).collect();
        backend.submit(c.id, &c.plan, &frame.pixels, &refdata, &all)?;
        self.backend.collect()
    }

    /// Times each step of a method's plan on this frame (profiling only).
    pub fn profile(
        &mut self,
        frame: &Frame,
        reference: &FloorModel,
        method: Method,
    ) -> Result<Vec<(String, f64)>> {
        self.whole(Engine::key(frame, Role::Front(method)), "a profile")?;
        let key = self.front(frame, reference, method)?;
        let (backend, c, refdata) = self.front_inputs(key, method);
        backend.profile(c.id, &c.plan, &frame.pixels, &refdata)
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
