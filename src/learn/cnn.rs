//! The model file of the convolutional floor classifier (`cnn`): a small
//! integer network over the front frame's cells (int8 weights, i32
//! accumulators with a proven bound, u8 activations), as JSON, validated on
//! load with an error naming the field, and its flat form for the kernels.
//! The arithmetic and the format are in docs/SPEC.md,
//! "The convolutional classifier"; the trainer is tools/train_cnn.py.
//!
//! Geometry is checked without a frame size: every layer sits at a level
//! k (its size is ⌈G/2^k⌉ in both axes for a grid G, the input grid at
//! level 0), since ⌈⌈G/2^k⌉/2⌉ = ⌈G/2^(k+1)⌉. A layer's plain sources share
//! one level L, its upsampled sources are at L+1 (sampled at (X>>1, Y>>1)),
//! its output is at L, or L+1 with stride 2; the last layer is at level 0
//! with one channel, the logit of each cell.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` word of every network file.
pub const FORMAT: &str = "groundseg-cnn";
/// The version this build reads.
pub const VERSION: u32 = 1;
/// The input this build computes.
pub const INPUT: &str = "rgb+bottom-relative";
/// Channels of the input grid: the cell means of R, G, B, then each
/// relative to the bottom frames' value.
pub const INPUT_CHANNELS: u32 = 6;
/// Most layers.
pub const MAX_LAYERS: usize = 16;
/// Most channels of a layer's output.
pub const MAX_CHANNELS: u32 = 64;
/// Largest |bias|.
pub const MAX_BIAS: i64 = 1 << 24;
/// Largest |threshold| + 1 (the logit becomes the count 2^30 − logit).
pub const ACC_BOUND: i64 = 1 << 29;
/// Every accumulator is below this in magnitude, by the limits above:
/// |b| + 255·127·(2·64·9) = 2^24 + 37 307 520 < 2^26, so i32 holds it and
/// the rounding term 2^23 with room to spare.
pub const ACC_MAX: i64 = MAX_BIAS + 255 * 127 * 2 * MAX_CHANNELS as i64 * 9;
const _: () = assert!(ACC_MAX < 1 << 26);
/// Largest requantisation shift.
pub const MAX_SHIFT: u32 = 24;
/// Largest level (halvings of the grid).
pub const MAX_LEVEL: u32 = 8;

/// One source of a layer.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// 0: the input grid; l ≥ 1: layer l's output (an earlier layer).
    pub from: u32,
    /// Upsampled x2 (nearest) before use.
    pub up: bool,
}

/// One convolution.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Its sources, channels concatenated in this order (1 or 2).
    pub inputs: Vec<Source>,
    /// Output channels.
    pub out: u32,
    /// Kernel side, 1 or 3 (zero padding (k−1)/2).
    pub kernel: u32,
    /// 1 or 2.
    pub stride: u32,
    /// ReLU and requantisation to 0..=255 (every layer but the last).
    pub relu: bool,
    /// act = clamp((acc + 2^(shift−1)) >> shift, 0, 255) (shift 0: clamp(acc)).
    pub shift: u32,
    /// Weights, [o][c][ky][kx], each in −127..=127.
    pub w: Vec<i32>,
    /// Biases, one an output channel.
    pub b: Vec<i64>,
}

/// The network file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CnnFile {
    /// Always `groundseg-cnn`.
    pub format: String,
    /// 1.
    pub version: u32,
    /// Side of a cell in pixels at 640 pixels wide: 4 (`cell_side`).
    pub cell: u32,
    /// `rgb+bottom-relative`.
    pub input: String,
    /// A pixel is floor when its cell's logit is at least this.
    pub threshold: i64,
    /// The layers, in order.
    pub layers: Vec<Layer>,
    /// Where it came from (free form: data, frames, command).
    #[serde(default)]
    pub provenance: serde_json::Value,
}

/// A loaded, validated network.
#[derive(Clone, Debug)]
pub struct Cnn {
    /// The file.
    pub file: CnnFile,
    /// Where it was read from (names it in errors).
    pub origin: PathBuf,
    /// Per layer: its level, its input channels and where its words start.
    pub geometry: Vec<LayerGeometry>,
    /// Every layer's weights then biases, as i32 words (the kernels' buffer).
    pub flat: Vec<u32>,
}

/// Where a layer sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerGeometry {
    /// The level of its input (plain sources).
    pub in_level: u32,
    /// The level of its output.
    pub out_level: u32,
    /// Input channels (all sources).
    pub in_channels: u32,
    /// First word of its weights in `flat`; its biases follow them.
    pub base: u32,
}

impl CnnFile {
    /// Checks every field; the error names the field.
    pub fn validate(&self) -> std::result::Result<Vec<LayerGeometry>, String> {
        if self.format != FORMAT {
            return Err(format!("format: `{}`, expected `{FORMAT}`", self.format));
        }
        if self.version != VERSION {
            return Err(format!(
                "version: {}, this build reads {VERSION}",
                self.version
            ));
        }
        if self.cell != 4 {
            return Err(format!("cell: {}, this build computes 4", self.cell));
        }
        if self.input != INPUT {
            return Err(format!("input: `{}`, expected `{INPUT}`", self.input));
        }
        if self.threshold.unsigned_abs() >= ACC_BOUND as u64 {
            return Err(format!(
                "threshold: {} is not below 2^29 in magnitude",
                self.threshold
            ));
        }
        if self.layers.is_empty() || self.layers.len() > MAX_LAYERS {
            return Err(format!(
                "layers: {} layers, expected 1..={MAX_LAYERS}",
                self.layers.len()
            ));
        }
        // (level, channels) of the input grid and each layer's output.
        let mut outputs = vec![(0u32, INPUT_CHANNELS)];
        let mut geometry = Vec::new();
        let mut base = 0u64;
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            let at = |field: &str| format!("layers[{i}].{field}");
            if layer.inputs.is_empty() || layer.inputs.len() > 2 {
                return Err(format!("{}: 1 or 2 sources", at("inputs")));
            }
            let mut plain = None;
            let mut channels = 0;
            for (j, s) in layer.inputs.iter().enumerate() {
                let Some(&(level, c)) = outputs.get(s.from as usize) else {
                    return Err(format!(
                        "{}: source {} is not the input or an earlier layer",
                        at(&format!("inputs[{j}].from")),
                        s.from
                    ));
                };
                channels += c;
                let wanted = if s.up {
                    level.checked_sub(1)
                } else {
                    Some(level)
                };
                match (plain, wanted) {
                    (_, None) => {
                        return Err(format!(
                            "{}: an upsampled source at the grid's own level",
                            at(&format!("inputs[{j}]"))
                        ))
                    }
                    (None, Some(l)) if !s.up => plain = Some(l),
                    _ => {}
                }
            }
            let Some(in_level) = plain else {
                return Err(format!("{}: no source without `up`", at("inputs")));
            };
            for (j, s) in layer.inputs.iter().enumerate() {
                let level = outputs[s.from as usize].0;
                let fits = if s.up {
                    level == in_level + 1
                } else {
                    level == in_level
                };
                if !fits {
                    return Err(format!(
                        "{}: level {level} does not meet the layer's input level {in_level}{}",
                        at(&format!("inputs[{j}]")),
                        if s.up {
                            " (upsampled from level input+1)"
                        } else {
                            ""
                        }
                    ));
                }
            }
            if layer.kernel != 1 && layer.kernel != 3 {
                return Err(format!(
                    "{}: {}, expected 1 or 3",
                    at("kernel"),
                    layer.kernel
                ));
            }
            if layer.stride != 1 && layer.stride != 2 {
                return Err(format!(
                    "{}: {}, expected 1 or 2",
                    at("stride"),
                    layer.stride
                ));
            }
            if layer.out == 0 || layer.out > MAX_CHANNELS {
                return Err(format!(
                    "{}: {}, expected 1..={MAX_CHANNELS}",
                    at("out"),
                    layer.out
                ));
            }
            if layer.shift > MAX_SHIFT {
                return Err(format!(
                    "{}: {}, at most {MAX_SHIFT}",
                    at("shift"),
                    layer.shift
                ));
            }
            let out_level = in_level + u32::from(layer.stride == 2);
            if out_level > MAX_LEVEL {
                return Err(format!(
                    "{}: level {out_level} is past {MAX_LEVEL}",
                    at("stride")
                ));
            }
            if i == last {
                if layer.relu || layer.out != 1 || layer.shift != 0 || out_level != 0 {
                    return Err(format!(
                        "layers[{i}]: the last layer is the logit: one channel at the grid's level, no relu, shift 0"
                    ));
                }
            } else if !layer.relu {
                return Err(format!("{}: only the last layer has no relu", at("relu")));
            }
            let taps = (channels * layer.kernel * layer.kernel) as usize;
            if layer.w.len() != layer.out as usize * taps {
                return Err(format!(
                    "{}: {} weights, expected out·channels·kernel² = {}",
                    at("w"),
                    layer.w.len(),
                    layer.out as usize * taps
                ));
            }
            if let Some(k) = layer.w.iter().position(|w| !(-127..=127).contains(w)) {
                return Err(format!(
                    "{}: {} is outside −127..=127",
                    at(&format!("w[{k}]")),
                    layer.w[k]
                ));
            }
            if layer.b.len() != layer.out as usize {
                return Err(format!(
                    "{}: {} biases, expected {}",
                    at("b"),
                    layer.b.len(),
                    layer.out
                ));
            }
            if let Some(o) = layer
                .b
                .iter()
                .position(|b| b.unsigned_abs() >= MAX_BIAS as u64)
            {
                return Err(format!(
                    "{}: {} is not below 2^24 in magnitude",
                    at(&format!("b[{o}]")),
                    layer.b[o]
                ));
            }
            geometry.push(LayerGeometry {
                in_level,
                out_level,
                in_channels: channels,
                base: base as u32,
            });
            base += (layer.w.len() + layer.b.len()) as u64;
            outputs.push((out_level, layer.out));
        }
        Ok(geometry)
    }
}

impl Cnn {
    /// Validates a file (errors name `origin` and the field).
    pub fn new(file: CnnFile, origin: &Path) -> Result<Cnn> {
        let geometry = file.validate().map_err(|reason| Error::Model {
            path: origin.to_path_buf(),
            reason,
        })?;
        let flat = file
            .layers
            .iter()
            .flat_map(|l| {
                l.w.iter()
                    .map(|&w| w as u32)
                    .chain(l.b.iter().map(|&b| b as i32 as u32))
            })
            .collect();
        Ok(Cnn {
            file,
            origin: origin.to_path_buf(),
            geometry,
            flat,
        })
    }

    /// Parses and validates a network file's text.
    pub fn parse(text: &str, origin: &Path) -> Result<Cnn> {
        let file: CnnFile = serde_json::from_str(text).map_err(|e| Error::Model {
            path: origin.to_path_buf(),
            reason: format!("not a network file: {e}"),
        })?;
        Cnn::new(file, origin)
    }

    /// Reads a network file (a bounded regular file).
    pub fn load(path: &Path) -> Result<Cnn> {
        Cnn::parse(&crate::files::read_text(path)?, path)
    }

    /// Weights of all layers.
    pub fn parameters(&self) -> usize {
        self.file.layers.iter().map(|l| l.w.len() + l.b.len()).sum()
    }

    /// A random valid network, for tests (the trainer's shape for odd
    /// seeds, another for even ones): weights
    /// from a seeded generator, shifts that keep activations in range.
    pub fn random(seed: u64) -> Cnn {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        // (sources (from, up), out, kernel, stride) of each layer.
        type Shape = (&'static [(u32, bool)], u32, u32, u32);
        let trainer: &[Shape] = &[
            (&[(0, false)], 16, 3, 1),
            (&[(1, false)], 24, 3, 2),
            (&[(2, false)], 32, 3, 2),
            (&[(3, false)], 32, 3, 1),
            (&[(4, true), (2, false)], 16, 3, 1),
            (&[(5, true), (1, false)], 16, 3, 1),
            (&[(6, false)], 1, 1, 1),
        ];
        // Odd seeds: the trainer's shape. Even seeds: one that tries what
        // it does not (a 1x1 kernel at stride 2, an upsampled second
        // source, at stride 2 and at the logit).
        let other: &[Shape] = &[
            (&[(0, false)], 8, 3, 2),
            (&[(1, false)], 8, 1, 2),
            (&[(1, false), (2, true)], 8, 3, 2),
            (&[(1, false), (3, true)], 8, 3, 1),
            (&[(0, false), (4, true)], 1, 1, 1),
        ];
        let shape = if seed % 2 == 1 { trainer } else { other };
        let mut channels = vec![INPUT_CHANNELS];
        let mut layers = Vec::new();
        for (i, &(inputs, out, kernel, stride)) in shape.iter().enumerate() {
            let cin: u32 = inputs.iter().map(|&(f, _)| channels[f as usize]).sum();
            let n = (out * cin * kernel * kernel) as usize;
            let last = i == shape.len() - 1;
            layers.push(Layer {
                inputs: inputs
                    .iter()
                    .map(|&(from, up)| Source { from, up })
                    .collect(),
                out,
                kernel,
                stride,
                relu: !last,
                shift: if last { 0 } else { 9 },
                w: (0..n).map(|_| (next() % 255) as i32 - 127).collect(),
                b: (0..out).map(|_| (next() % 20001) as i64 - 10000).collect(),
            });
            channels.push(out);
        }
        let file = CnnFile {
            format: FORMAT.into(),
            version: VERSION,
            cell: 4,
            input: INPUT.into(),
            threshold: 0,
            layers,
            provenance: serde_json::Value::Null,
        };
        Cnn::new(file, Path::new("random network")).expect("a valid random network")
    }
}

/// The side of a cell at a frame width: 4 pixels at 640, in proportion
/// elsewhere, ⌊W/160⌋ and at least 1, so that the network sees the same
/// field of view per cell (and about the same grid) at every stream size.
pub fn cell_side(width: u32) -> u32 {
    (width / 160).max(1)
}

/// Cells along a side of n pixels: ⌈n/cell⌉.
pub fn grid(n: u32, cell: u32) -> u32 {
    n.div_ceil(cell)
}

/// The side of level k of a grid side g: ⌈g/2^k⌉.
pub fn level_side(g: u32, k: u32) -> u32 {
    g.div_ceil(1 << k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(file: &CnnFile) -> String {
        file.validate().unwrap_err()
    }

    #[test]
    fn a_random_network_is_valid_and_round_trips() {
        let c = Cnn::random(3);
        let text = serde_json::to_string(&c.file).unwrap();
        let back = Cnn::parse(&text, Path::new("x.json")).unwrap();
        assert_eq!(back.flat, c.flat);
        assert_eq!(back.geometry[4].in_channels, 32 + 24);
        assert_eq!(back.geometry[2].out_level, 2);
    }

    #[test]
    fn every_bad_field_is_named() {
        let good = Cnn::random(5).file;
        type Edit = Box<dyn Fn(&mut CnnFile)>;
        let cases: Vec<(Edit, &str)> = vec![
            (Box::new(|f| f.format = "x".into()), "format"),
            (Box::new(|f| f.version = 2), "version"),
            (Box::new(|f| f.cell = 8), "cell"),
            (Box::new(|f| f.input = "rgb".into()), "input"),
            (Box::new(|f| f.threshold = 1 << 29), "threshold"),
            (Box::new(|f| f.layers.clear()), "layers"),
            (
                Box::new(|f| f.layers[1].inputs[0].from = 2),
                "layers[1].inputs[0].from",
            ),
            (
                Box::new(|f| f.layers[0].inputs[0].up = true),
                "layers[0].inputs[0]",
            ),
            (
                Box::new(|f| f.layers[4].inputs[0].up = false),
                "layers[4].inputs[1]",
            ),
            (
                Box::new(|f| f.layers[4].inputs.truncate(1)),
                "layers[4].inputs",
            ),
            (Box::new(|f| f.layers[0].kernel = 5), "layers[0].kernel"),
            (Box::new(|f| f.layers[0].stride = 3), "layers[0].stride"),
            (Box::new(|f| f.layers[0].out = 0), "layers[0].out"),
            (Box::new(|f| f.layers[0].shift = 25), "layers[0].shift"),
            (Box::new(|f| f.layers[0].relu = false), "layers[0].relu"),
            (Box::new(|f| f.layers[6].relu = true), "layers[6]"),
            (Box::new(|f| f.layers[6].stride = 2), "layers[6]"),
            (
                Box::new(|f| f.layers[0].w.pop().map_or((), |_| ())),
                "layers[0].w",
            ),
            (Box::new(|f| f.layers[0].w[7] = 128), "layers[0].w[7]"),
            (Box::new(|f| f.layers[0].b.push(0)), "layers[0].b"),
            (Box::new(|f| f.layers[0].b[1] = 1 << 24), "layers[0].b[1]"),
            (Box::new(|f| f.layers[0].b[2] = i64::MIN), "layers[0].b[2]"),
            (Box::new(|f| f.threshold = i64::MIN), "threshold"),
        ];
        for (edit, field) in cases {
            let mut f = good.clone();
            edit(&mut f);
            let r = reason(&f);
            assert!(r.starts_with(field), "{field}: {r}");
        }
        let err = Cnn::parse("{", Path::new("m.json"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("m.json") && err.contains("not a network file"),
            "{err}"
        );
    }
}
