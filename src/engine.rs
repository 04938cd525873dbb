//! The engine: one type over every backend. Bottom frames in (building the
//! reference), front frame and method in, mask and features out. Plans are
//! built once per frame size, role and parameters, and reused.

use crate::backend::{Backend, Trace};
use crate::cpu::common::channel_value;
use crate::cpu::hist_columns::bin_of;
use crate::cpu::CpuBackend;
use crate::error::Result;
use crate::frame::Frame;
use crate::gpu::{GpuBackend, GpuContext};
use crate::method::{Family, Method};
use crate::params::Params;
use crate::plan::{self, unpack_plane, Plan, Role};
use crate::reference::{BottomFrame, Reference};
use std::collections::HashMap;

/// Which backend to run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// The scalar CPU reference.
    Cpu,
    /// A GPU adapter: the best one, or the one named (see `GpuContext::open`).
    Gpu(Option<String>),
}

/// The result of segmenting one front frame.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// Width of the frame.
    pub width: u32,
    /// Height of the frame.
    pub height: u32,
    /// 255 floor, 0 obstacle, one byte a pixel.
    pub mask: Vec<u8>,
    /// Outliers (or failed tests) per pixel.
    pub outliers: Vec<u32>,
    /// With `inspect`: every feature plane, named, one value a pixel.
    pub features: Vec<(String, Vec<u32>)>,
}

/// The segmentation engine.
pub struct Engine {
    backend: Box<dyn Backend>,
    params: Params,
    plans: HashMap<(u32, u32, Role), Plan>,
}

impl Engine {
    /// An engine on a given backend.
    pub fn new(backend: Box<dyn Backend>, params: Params) -> Result<Engine> {
        params.validate()?;
        Ok(Engine {
            backend,
            params,
            plans: HashMap::new(),
        })
    }

    /// An engine on the CPU reference.
    pub fn cpu(params: Params) -> Result<Engine> {
        Engine::new(Box::new(CpuBackend::new()), params)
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
    pub fn new_like(engine: Engine, params: Params) -> Result<Engine> {
        Engine::new(engine.backend, params)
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
        let key = (width, height, role);
        if !self.plans.contains_key(&key) {
            let p = plan::build(width, height, role, &self.params)?;
            self.plans.insert(key, p);
        }
        Ok(&self.plans[&key])
    }

    fn run(
        &mut self,
        frame: &Frame,
        role: Role,
        refdata: Option<Vec<u32>>,
        read: ReadSet,
        trace: Option<&mut Trace>,
    ) -> Result<(Plan, Vec<Vec<u32>>)> {
        let plan = self.plan(frame.width, frame.height, role)?.clone();
        let refdata = refdata.unwrap_or_else(|| vec![0; plan.layout.len as usize]);
        let ids = read.ids(&plan);
        let out = self
            .backend
            .execute(&plan, &frame.pixels, &refdata, &ids, trace)?;
        Ok((plan, out))
    }

    /// Computes a bottom frame's features of one family for the reference.
    pub fn bottom_features(&mut self, frame: &Frame, family: Family) -> Result<BottomFrame> {
        let role = Role::Bottom(family);
        let pixels = frame.pixels.len() as u64;
        let mut refdata = None;
        let (mut gradient_sum, mut edge_pixels) = (0, 0);
        if family == Family::Edges {
            // The frame's own mean magnitude is the threshold of its edgeness.
            let (plan, out) = self.run(frame, role, None, ReadSet::Gradient, None)?;
            gradient_sum = out[0].iter().map(|&g| g as u64).sum::<u64>();
            let threshold = gradient_sum.div_ceil(pixels) as u32;
            edge_pixels = out[0].iter().filter(|&&g| g >= threshold).count() as u64;
            let mut r = vec![0; plan.layout.len as usize];
            r[plan.layout.thr_index as usize] = threshold;
            refdata = Some(r);
        }
        let (plan, mut out) = self.run(frame, role, refdata, ReadSet::FeaturesAndChannels, None)?;
        let channels = out.pop().expect("the channel plane is read last");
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
        let (plan, out) = self.run(
            frame,
            Role::Bottom(Family::Ulrich),
            None,
            ReadSet::Channels,
            None,
        )?;
        let hist =
            crate::reference::trapezoid_hist(&out[0], plan.width, plan.height, &self.params.ulrich);
        reference.push_front(hist, self.params.ulrich.history as usize);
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

    /// Times each step of a method's plan on this frame (profiling only).
    pub fn profile(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
    ) -> Result<Vec<(String, f64)>> {
        let role = Role::Front(method);
        let plan = self.plan(frame.width, frame.height, role)?.clone();
        let area = self.params.window * self.params.window;
        let refdata = reference.refdata(method, &self.params, &plan.layout, area)?;
        self.backend.profile(&plan, &frame.pixels, &refdata)
    }

    /// Segments a front frame with a method against the reference. With
    /// `inspect`, every feature plane comes back too; with a trace, the
    /// output of every step.
    pub fn segment(
        &mut self,
        frame: &Frame,
        reference: &Reference,
        method: Method,
        inspect: bool,
        trace: Option<&mut Trace>,
    ) -> Result<Segmentation> {
        let role = Role::Front(method);
        let plan = self.plan(frame.width, frame.height, role)?.clone();
        let area = self.params.window * self.params.window;
        let refdata = reference.refdata(method, &self.params, &plan.layout, area)?;
        let read = if inspect {
            ReadSet::MaskAndFeatures
        } else {
            ReadSet::Mask
        };
        let (plan, out) = self.run(frame, role, Some(refdata), read, trace)?;
        let n = frame.pixels.len();
        let raw: Vec<u8> = bytemuck::cast_slice::<u32, u8>(&out[0])[..n].to_vec();
        let mask = crate::nav::floor_region(
            raw,
            frame.width as usize,
            frame.height as usize,
            self.params.floor_region,
        );
        let outliers = out[1].clone();
        let mut features = Vec::new();
        if inspect {
            let bufs = plan.features.iter().chain(
                plan.tested
                    .iter()
                    .filter(|t| !plan.features.iter().any(|f| f.buf == t.buf)),
            );
            for (f, data) in bufs.zip(&out[2..]) {
                for k in 0..f.planes {
                    features.push((
                        f.names[k as usize].clone(),
                        unpack_plane(f, data, k, frame.width, frame.height),
                    ));
                }
            }
        }
        Ok(Segmentation {
            width: frame.width,
            height: frame.height,
            mask,
            outliers,
            features,
        })
    }
}

/// Which buffers a run reads back.
#[derive(Clone, Copy)]
enum ReadSet {
    Channels,
    Gradient,
    FeaturesAndChannels,
    Mask,
    MaskAndFeatures,
}

impl ReadSet {
    fn ids(self, plan: &Plan) -> Vec<usize> {
        let features = plan.features.iter().map(|f| f.buf);
        match self {
            ReadSet::Channels => vec![plan.channels],
            ReadSet::Gradient => vec![plan.gradient.expect("edges plans have a gradient")],
            ReadSet::FeaturesAndChannels => features.chain([plan.channels]).collect(),
            ReadSet::Mask => vec![
                plan.mask.expect("front plan"),
                plan.count.expect("front plan"),
            ],
            ReadSet::MaskAndFeatures => {
                let mut v = vec![
                    plan.mask.expect("front plan"),
                    plan.count.expect("front plan"),
                ];
                v.extend(features);
                v.extend(
                    plan.tested
                        .iter()
                        .map(|t| t.buf)
                        .filter(|b| !plan.features.iter().any(|f| f.buf == *b)),
                );
                v
            }
        }
    }
}
