//! The reference side of the engine: a bottom frame's features of one
//! family (with the whole-frame summaries the recipes need: bin counts,
//! the gradient sum and edge count, the Laws map sums), and the trapezoid
//! of a front frame for Ulrich's methods.

use super::Engine;
use crate::backend::Distributions;
use crate::error::Result;
use crate::family::Family;
use crate::floor::{BottomFrame, FloorModel, ValueHist};
use crate::frame::Frame;
use crate::methods::{PlanKey, Role};
use crate::plan::unpack_plane;
use crate::twin::common::channel_value;
use crate::twin::hist_columns::bin_of;
use rayon::prelude::*;

impl Engine {
    /// Computes a bottom frame's features of one family for the reference.
    pub fn bottom_features(&mut self, frame: &Frame, family: Family) -> Result<BottomFrame> {
        let key = Engine::key(frame, Role::Bottom(family));
        let pixels = frame.pixels.len() as u64;
        if let Some(d) = self.distributions(frame, key)? {
            return Ok(BottomFrame {
                family,
                pixels,
                features: d.features,
                whole_hist: d.whole_hist,
                gradient_sum: d.gradient_sum,
                edge_pixels: d.edge_pixels,
                map_sums: d.map_sums,
            });
        }
        let mut refdata = None;
        let (mut gradient_sum, mut edge_pixels) = (0, 0);
        if family == Family::Edges {
            // The frame's own mean magnitude is the threshold of its edgeness.
            let (grad, _) = self.run_rows(frame, key, None, |p| {
                vec![p.gradient.expect("edges plans have a gradient")]
            })?;
            gradient_sum = grad[0].iter().map(|&g| g as u64).sum::<u64>();
            let threshold = gradient_sum.div_ceil(pixels) as u32;
            edge_pixels = grad[0].iter().filter(|&&g| g >= threshold).count() as u64;
            let layout = crate::methods::ref_layout(key.role, &self.params);
            let mut r = vec![0; layout.len as usize];
            r[layout.thr_index as usize] = threshold;
            refdata = Some(r);
        }
        // The channel plane only for the families with whole-frame bins.
        let binned = !family.channels().is_empty();
        let (mut out, ran) = self.run_rows(frame, key, refdata.as_deref(), |p| {
            p.features
                .iter()
                .map(|f| f.buf)
                .chain(binned.then_some(p.channels))
                .collect()
        })?;
        let channels = if binned {
            out.pop().expect("the channel plane is read last")
        } else {
            Vec::new()
        };
        let plan = &self.cache.plans[&ran].plan;
        let planes: Vec<(&crate::plan::FeatureBuf, &Vec<u32>, u32)> = plan
            .features
            .iter()
            .zip(&out)
            .flat_map(|(f, data)| (0..f.planes).map(move |k| (f, data, k)))
            .collect();
        let (w, h) = (frame.width, frame.height);
        let (features, map_sums): (Vec<ValueHist>, Vec<u64>) = planes
            .par_iter()
            .map(|&(f, data, k)| {
                let plane = unpack_plane(f, data, k, w, h);
                (
                    ValueHist::of(&plane),
                    plane.iter().map(|&v| v as u64).sum::<u64>(),
                )
            })
            .unzip();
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
            map_sums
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

    /// The backend's distributions of a bottom plan's features, where it
    /// makes them without the planes.
    fn distributions(&mut self, frame: &Frame, key: PlanKey) -> Result<Option<Distributions>> {
        self.idle()?;
        if self.bands(key)?.is_some() {
            return Ok(None); // the whole frame's plan is not made at all
        }
        self.cache.get(key, &self.params, self.backend.as_mut())?;
        let c = &self.cache.plans[&key];
        self.backend.distributions(c.id, &c.plan, &frame.pixels)
    }

    /// Adds a front frame's trapezoid to the reference of Ulrich's methods
    /// (the trapezoid of the previous `ulrich.history` front frames is the
    /// reference of the next).
    pub fn observe_front(&mut self, reference: &mut FloorModel, frame: &Frame) -> Result<()> {
        let key = Engine::key(frame, Role::Bottom(Family::Ulrich));
        let (out, _) = self.run_rows(frame, key, None, |p| vec![p.channels])?;
        let u = &self.params.ulrich;
        let hist = crate::methods::ulrich::trapezoid_hist(&out[0], frame.width, frame.height, u);
        reference.push_front(hist, u.history as usize);
        Ok(())
    }

    /// Adds a bottom frame to the reference, for each family given.
    pub fn observe_bottom(
        &mut self,
        reference: &mut FloorModel,
        frame: &Frame,
        families: &[Family],
    ) -> Result<()> {
        for &f in families {
            let b = self.bottom_features(frame, f)?;
            reference.push(b);
        }
        Ok(())
    }
}
