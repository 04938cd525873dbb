//! `cnn`: a small integer convolutional network (`learn::cnn`) over the
//! front frame's 4x4 cells. The input grid holds each cell's mean R, G, B
//! and the same relative to the bottom frames' typical colour (the centre
//! of the quartiles of the RGB family's window means over the held bottom
//! frames), so the network compares the front image with the floor the
//! bottom camera sees, as the thesis's methods do. The front plan computes
//! the grid (`cnn_input`), runs the layers (`conv`, int8 weights, i32 sums,
//! u8 activations), expands each cell's logit to its pixels (`cnn_expand`)
//! and masks at the network's threshold. The reference data are the three
//! bottom values.
//!
//! The built-in network is `fixtures/models/cnn.json` (its card in
//! docs/MODEL.md); `--model FILE` with a `groundseg-cnn` file replaces it.

use super::{Recipe, Tunables};
use crate::error::{Error, Result};
use crate::family::Family;
use crate::floor::{quartiles_x4_of_hists, FloorModel, ValueHist};
use crate::kernels::Kernel;
use crate::learn::cnn::{cell_side, grid, level_side, Cnn, Layer, LayerGeometry};
use crate::params::Params;
use crate::plan::{Builder, FeatureBuf, RefLayout};
use crate::twin::{cnn_expand, cnn_input, conv};
use std::path::Path;
use std::sync::OnceLock;

/// The built-in network's text.
pub const DEFAULT_NETWORK: &str = include_str!("../../fixtures/models/cnn.json");

/// The `cnn` method.
pub struct CnnMethod {
    name: &'static str,
    network: OnceLock<std::result::Result<Cnn, String>>,
}

/// `cnn`, with the built-in network unless `use_network` replaced it.
pub static CNN: CnnMethod = CnnMethod {
    name: "cnn",
    network: OnceLock::new(),
};

impl CnnMethod {
    /// A method of a loaded network, named `cnn:<file stem>`; it lives as
    /// long as the process (methods are `'static` handles).
    pub fn loaded(network: Cnn) -> &'static CnnMethod {
        let stem = network
            .origin
            .file_stem()
            .map_or("network".into(), |s| s.to_string_lossy().into_owned());
        let method = CnnMethod {
            name: Box::leak(format!("cnn:{stem}").into_boxed_str()),
            network: OnceLock::new(),
        };
        method.network.set(Ok(network)).expect("a fresh cell");
        Box::leak(Box::new(method))
    }

    /// Makes `cnn` use `network` for the whole process (`--model FILE`);
    /// an error once it has used another one (the same again is fine).
    pub fn use_network(&self, network: Cnn) -> Result<()> {
        if let Some(Ok(held)) = self.network.get() {
            if held.file == network.file {
                return Ok(());
            }
        }
        let origin = network.origin.clone();
        self.network.set(Ok(network)).map_err(|_| Error::Model {
            path: origin,
            reason: "the cnn method already uses another network in this process".into(),
        })
    }

    /// Its network; an error naming the file when the built-in one is broken.
    pub fn network(&self) -> Result<&Cnn> {
        self.network
            .get_or_init(|| {
                Cnn::parse(DEFAULT_NETWORK, Path::new("built-in network"))
                    .map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|reason| Error::Model {
                path: "fixtures/models/cnn.json".into(),
                reason: reason.clone(),
            })
    }
}

/// The bottom frames' value of R, G and B: the centre of the quartiles of
/// the RGB family's window means (1/16 units), in channel units,
/// ⌊(4·Q1 + 4·Q3)/128⌋ clamped to 0..=255.
pub fn bottom_values(reference: &FloorModel, params: &Params, method: &str) -> Result<[u32; 3]> {
    let frames = reference.frames(Family::Rgb, method)?;
    let per_channel = params.bins + 3;
    let mut out = [0u32; 3];
    for (c, v) in out.iter_mut().enumerate() {
        let index = (c as u32 * per_channel + params.bins) as usize;
        let hists: Vec<&ValueHist> = frames.iter().map(|f| &f.features[index]).collect();
        let (a, b) = quartiles_x4_of_hists(&hists);
        *v = ((a + b).div_euclid(128)).clamp(0, 255) as u32;
    }
    Ok(out)
}

impl Recipe for CnnMethod {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        &[Family::Rgb]
    }

    /// No fences; the three bottom values.
    fn layout(&self, _params: &Params) -> RefLayout {
        RefLayout::new(0, 3)
    }

    fn build(&self, b: &mut Builder, _params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        let (width, height) = (b.width, b.height);
        let cell = cell_side(width);
        let (gw, gh) = (grid(width, cell), grid(height, cell));
        let count = b.count();
        let Ok(network) = self.network() else {
            // A broken built-in network: refdata reports the error before
            // any frame is segmented.
            b.mask_of_count(0);
            return (Vec::new(), Vec::new());
        };
        let refdata = b.refdata;
        let input = b.buffer("cnn input", (6 * gw * gh) as usize);
        let p = cnn_input::Params {
            n: gw * gh,
            width,
            height,
            grid_width: gw,
            ref_base: b.layout.q_base,
            cell,
            ..Default::default()
        };
        let rgb = b.rgb;
        b.step(Kernel::CnnInput, &p, &[rgb, refdata, input], "cnn input");
        let weights = b.static_buffer("cnn weights", network.flat.clone());
        // (buffer, level, channels) of the input and each layer's output.
        let mut outputs = vec![(input, 0u32, 6u32)];
        for (i, (layer, geo)) in network
            .file
            .layers
            .iter()
            .zip(&network.geometry)
            .enumerate()
        {
            let p = conv_params(layer, geo, (gw, gh), |k| outputs[k].2);
            let out = b.buffer(format!("cnn layer {}", i + 1), p.n as usize);
            let a = outputs[layer.inputs[0].from as usize];
            // A one-source layer binds its source twice (b has no channels).
            let bsrc = layer
                .inputs
                .get(1)
                .map_or(a.0, |s| outputs[s.from as usize].0);
            let label = format!("cnn layer {}", i + 1);
            b.step(Kernel::Conv, &p, &[a.0, bsrc, weights, out], label);
            outputs.push((out, geo.out_level, layer.out));
        }
        let logits = outputs.last().expect("at least one layer").0;
        let p = cnn_expand::Params {
            n: width * height,
            width,
            grid_width: gw,
            cell,
        };
        b.step(Kernel::CnnExpand, &p, &[logits, count], "cnn expand");
        b.mask_of_count((cnn_expand::OFFSET as i64 - network.file.threshold) as u32);
        (Vec::new(), Vec::new())
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        Tunables::trained(|_| {
            "nothing to tune here: the threshold is the network's (tools/train_cnn.py)".into()
        })
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        self.network()?;
        let values = bottom_values(reference, params, self.name())?;
        let base = layout.q_base as usize;
        data[base..base + 3].copy_from_slice(&values);
        Ok(())
    }
}

/// The `conv` step's uniform of one layer on a grid of gw x gh cells;
/// `channels(k)` is the channel count of output k (0: the input grid).
fn conv_params(
    layer: &Layer,
    geo: &LayerGeometry,
    (gw, gh): (u32, u32),
    channels: impl Fn(usize) -> u32,
) -> conv::Params {
    let side = |level: u32| (level_side(gw, level), level_side(gh, level));
    let ((iw, ih), (ow, oh)) = (side(geo.in_level), side(geo.out_level));
    let second = layer.inputs.get(1);
    conv::Params {
        n: layer.out * ow * oh,
        out_width: ow,
        out_height: oh,
        in_width: iw,
        in_height: ih,
        stride: layer.stride,
        kernel: layer.kernel,
        relu: u32::from(layer.relu),
        shift: layer.shift,
        out_channels: layer.out,
        a_channels: channels(layer.inputs[0].from as usize),
        a_up: u32::from(layer.inputs[0].up),
        b_channels: second.map_or(0, |s| channels(s.from as usize)),
        b_up: second.map_or(0, |s| u32::from(s.up)),
        base: geo.base,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::conv_params;
    use crate::learn::cnn::{grid, Cnn};

    /// Every layer of random networks on random inputs of odd sizes, fast
    /// form against the twin, word for word.
    #[test]
    fn every_layer_equals_the_twin() {
        for (seed, (w, h)) in [
            (1u64, (1u32, 1u32)),
            (2, (7, 5)),
            (3, (37, 23)),
            (4, (64, 9)),
        ] {
            let cnn = Cnn::random(seed);
            let (gw, gh) = (grid(w * 4 - 1, 4), grid(h * 4 - 2, 4));
            let mut s = seed;
            let mut acts: Vec<Vec<u32>> = vec![(0..6 * gw * gh)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (s >> 56) as u32
                })
                .collect()];
            for (layer, geo) in cnn.file.layers.iter().zip(&cnn.geometry) {
                let first = layer.inputs[0].from as usize;
                let second = layer.inputs.get(1);
                let ch = |from: usize| {
                    if from == 0 {
                        6
                    } else {
                        cnn.file.layers[from - 1].out
                    }
                };
                let p = conv_params(layer, geo, (gw, gh), ch);
                let bsrc = second.map_or(first, |s| s.from as usize);
                let (sa, sb) = (&acts[first], &acts[bsrc]);
                let mut want = vec![0u32; p.n as usize];
                crate::twin::conv::run(&p, sa, sb, &cnn.flat, &mut want);
                for simd in [false, true] {
                    let mut got = vec![0u32; p.n as usize];
                    crate::fused::cnn::run_build(&p, sa, sb, &cnn.flat, &mut got, simd);
                    assert_eq!(got, want, "seed {seed} {w}x{h} simd {simd} layer {geo:?}");
                }
                acts.push(want);
            }
        }
    }
}
