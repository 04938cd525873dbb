//! The kernel table, the single place a kernel is declared: its name (the
//! stem shared by `shaders/<name>.wgsl` and its twin `src/twin/<name>.rs`),
//! its bindings by name, its uniform type and its CPU twin. The GPU backend
//! builds bind-group layouts and pipelines from it, the scalar backend
//! dispatches through it, and the tests below check every shader against
//! it through naga's reflection: binding names and order, and the uniform
//! struct's field names, offsets and size against the Rust struct.
//!
//! Binding 0 of every kernel is its uniform; then come the read-only
//! storage inputs, then exactly one read-write output. The constants both
//! languages need (workgroup size, box-sum operations, Laws vectors and
//! pairs, blur taps) are defined in Rust and generated into the WGSL
//! prelude (`shared_constants`), so they are spelled once.

use crate::twin;
use crate::uniform::Uniform;
use std::fmt::Write;

/// Source shared by every kernel, prepended to each after the generated constants.
pub const COMMON_WGSL: &str = include_str!("../shaders/common.wgsl");

/// Threads per workgroup of every kernel (`WG` in the WGSL).
pub const WORKGROUP: u32 = 64;

/// Words of every step's uniform slot (64 bytes).
pub const UNIFORM_WORDS: usize = 16;

/// Declares the kernels: `Variant = module(inputs..) -> output;`. The module
/// names the shader, the twin and its `Params`; the twin's `run` takes the
/// uniform, the inputs in binding order and the output.
macro_rules! kernel_table {
    ($( $(#[$doc:meta])* $variant:ident = $module:ident ( $($input:ident),+ ) -> $output:ident; )+) => {
        /// Every compute kernel of the engine.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Kernel {
            $( $(#[$doc])* $variant, )+
        }

        impl Kernel {
            /// Every kernel, in table order.
            pub const ALL: &'static [Kernel] = &[$(Kernel::$variant),+];

            /// The file stem shared by the shader and its CPU twin.
            pub fn name(self) -> &'static str {
                match self { $(Kernel::$variant => stringify!($module),)+ }
            }

            /// The kernel's own WGSL (without the prelude).
            pub fn own_source(self) -> &'static str {
                match self {
                    $(Kernel::$variant => include_str!(concat!("../shaders/", stringify!($module), ".wgsl")),)+
                }
            }

            /// Names of the read-only storage inputs, in binding order (bindings 1..).
            pub fn inputs(self) -> &'static [&'static str] {
                match self { $(Kernel::$variant => &[$(stringify!($input)),+],)+ }
            }

            /// Name of the read-write output (the last binding).
            pub fn output(self) -> &'static str {
                match self { $(Kernel::$variant => stringify!($output),)+ }
            }

            /// The uniform's field names, in order.
            pub fn uniform_fields(self) -> &'static [&'static str] {
                match self { $(Kernel::$variant => <twin::$module::Params as Uniform>::FIELDS,)+ }
            }

            /// The uniform's size in bytes.
            pub fn uniform_bytes(self) -> usize {
                match self { $(Kernel::$variant => std::mem::size_of::<twin::$module::Params>(),)+ }
            }

            /// Runs the CPU twin over every thread of one dispatch: `uniform`
            /// holds the step's words, `inputs` the input buffers in binding order.
            pub fn run_twin(self, uniform: &[u32; UNIFORM_WORDS], inputs: &[&[u32]], output: &mut [u32]) {
                assert_eq!(inputs.len(), self.inputs().len(), "{} inputs", self.name());
                match self {
                    $(Kernel::$variant => {
                        let mut next = inputs.iter().copied();
                        twin::$module::run(
                            &typed::<twin::$module::Params>(uniform),
                            $( { let $input = next.next().expect("counted above"); $input }, )+
                            output,
                        )
                    })+
                }
            }
        }
    };
}

kernel_table! {
    /// RGB8 to the packed channel plane.
    Colour = colour(rgb) -> channels;
    /// Windowed histograms, vertical pass.
    HistColumns = hist_columns(channels) -> columns;
    /// Windowed histograms, horizontal pass.
    HistRows = hist_rows(columns) -> hist;
    /// Box sums, vertical pass.
    BoxColumns = box_columns(src, refdata) -> dst;
    /// Box sums, horizontal pass.
    BoxRows = box_rows(columns) -> dst;
    /// Window mean, deviation and entropy.
    WindowStats = window_stats(hist, sums, nlogn) -> stats;
    /// Sobel gradient magnitude.
    Sobel = sobel(channels) -> gradient;
    /// The 16 Laws responses.
    LawsFilter = laws_filter(channels, local_sum) -> responses;
    /// The 9 Laws energy maps.
    LawsCombine = laws_combine(energy) -> maps;
    /// Window histogram distance to the bottom histogram.
    HistDistance = hist_distance(hist, refdata) -> distance;
    /// Per-pixel count of features outside their interval.
    OutlierCount = outlier_count(features, refdata) -> count;
    /// The fused front test of one colour channel (count and mask runs on a GPU).
    ColourOutliers = colour_outliers(channels, refdata, nlogn) -> count;
    /// The fused front test of the Laws maps (count and mask runs on a GPU).
    LawsOutliers = laws_outliers(columns, refdata) -> count;
    /// Outlier count to the 255/0 mask.
    Mask = mask(count) -> mask;
    /// Feature planes into the per-pixel feature vector (learned classifiers).
    GatherPlanes = gather_planes(features) -> vector;
    /// A tree ensemble's score per pixel (learned classifiers).
    TreeScore = tree_score(vector, model, refdata) -> count;
    /// The convolutional classifier's input grid of 4x4 cells.
    CnnInput = cnn_input(rgb, refdata) -> grid;
    /// One layer of the convolutional classifier.
    Conv = conv(a, b, weights) -> out;
    /// The convolutional classifier's cell logits to per-pixel counts.
    CnnExpand = cnn_expand(logits) -> count;
    /// Ulrich & Nourbakhsh: 5x5 binomial blur of RGB.
    UlrichBlur = ulrich_blur(rgb) -> blurred;
    /// Ulrich & Nourbakhsh: per-pixel test against the trapezoid histograms.
    UlrichClassify = ulrich_classify(channels, refdata) -> count;
}

/// A step's uniform words as the kernel's typed struct.
pub fn typed<P: Uniform>(words: &[u32; UNIFORM_WORDS]) -> P {
    bytemuck::pod_read_unaligned(&bytemuck::cast_slice(words)[..std::mem::size_of::<P>()])
}

/// A typed uniform as a step's words (unused words zero).
pub fn words<P: Uniform>(p: &P) -> [u32; UNIFORM_WORDS] {
    let mut out = [0u32; UNIFORM_WORDS];
    let src: &[u32] = bytemuck::cast_slice(bytemuck::bytes_of(p));
    out[..src.len()].copy_from_slice(src);
    out
}

fn wgsl_array<T: std::fmt::Display>(ty: &str, values: &[T], suffix: &str) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v}{suffix}")).collect();
    format!("array<{ty}, {}>({})", values.len(), items.join(", "))
}

/// The WGSL constants generated from their Rust definitions; every kernel's
/// module starts with them.
pub fn shared_constants() -> String {
    let mut s = String::from("// Generated by src/kernels.rs from the Rust constants.\n");
    let _ = writeln!(s, "const WG: u32 = {WORKGROUP}u;");
    let tile = twin::colour_outliers::tile_words(WORKGROUP);
    let _ = writeln!(s, "const TILE_WORDS: u32 = {tile}u;");
    for (name, value) in [
        ("OP_VALUE", twin::box_columns::OP_VALUE),
        ("OP_SQUARE", twin::box_columns::OP_SQUARE),
        ("OP_AT_LEAST", twin::box_columns::OP_AT_LEAST),
    ] {
        let _ = writeln!(s, "const {name}: u32 = {value}u;");
    }
    let vectors: Vec<String> = twin::laws_filter::LAWS
        .iter()
        .map(|v| wgsl_array("i32", v, ""))
        .collect();
    let _ = writeln!(
        s,
        "const LAWS = array<array<i32, 5>, {}>({});",
        vectors.len(),
        vectors.join(", ")
    );
    let pairs: Vec<String> = twin::laws_combine::PAIRS
        .iter()
        .map(|[a, b]| format!("vec2<u32>({a}u, {b}u)"))
        .collect();
    let _ = writeln!(
        s,
        "const LAWS_PAIRS = array<vec2<u32>, {}>({});",
        pairs.len(),
        pairs.join(", ")
    );
    let _ = writeln!(
        s,
        "const BLUR_TAPS = {};",
        wgsl_array("u32", &twin::ulrich_blur::TAPS, "u")
    );
    s
}

impl Kernel {
    /// The complete WGSL module: generated constants, the common prelude, the kernel.
    pub fn source(self) -> String {
        format!(
            "{}\n{COMMON_WGSL}\n{}",
            shared_constants(),
            self.own_source()
        )
    }
}

/// Parses and validates one kernel's complete module with naga, as wgpu
/// would, and returns a readable error naming the kernel.
pub fn validate(kernel: Kernel) -> Result<naga::Module, String> {
    let source = kernel.source();
    let named = |e: String| format!("shaders/{}.wgsl: {e}", kernel.name());
    let module =
        naga::front::wgsl::parse_str(&source).map_err(|e| named(e.emit_to_string(&source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| named(e.emit_to_string(&source)))?;
    Ok(module)
}

/// Every integer division and remainder by a run-time divisor in each
/// kernel's module (its own source and the common prelude), counted in
/// naga's IR: divisions by a positive literal and by `max(x, positive literal)` are not
/// counted. The GPU builds its pipelines without wgpu's zero-divisor
/// guards (`gpu::pipelines`), so each of these divisors was checked to be
/// non-zero (docs/SPEC.md, "Shader run-time checks"); a test holds the
/// counts, so that a new division fails it until it is checked and counted
/// here. Where no comment says otherwise, the divisors are a frame's width,
/// height, pairs (ceil(width / 2)), segments or their products: at least 1
/// for every frame `check_size` accepts.
pub const AUDITED_DIVISIONS: &[(Kernel, usize)] = &[
    // v > 0 and d > 0 (each under its `if`).
    (Kernel::Colour, 2),
    // range (180 or 256), pairs, segments and their product (≥ 1 for a frame ≥ 1x1).
    (Kernel::HistColumns, 5),
    // segments, height and their product.
    (Kernel::HistRows, 4),
    (Kernel::BoxColumns, 4),
    (Kernel::BoxRows, 4),
    // width; area (a window's, ≥ 9) four times.
    (Kernel::WindowStats, 6),
    (Kernel::Sobel, 2),
    // mean_area (≥ 9); width.
    (Kernel::LawsFilter, 3),
    // l ≥ 1 (max(l, 1), then halved only while ≥ 2^24).
    (Kernel::LawsCombine, 3),
    (Kernel::HistDistance, 2),
    (Kernel::OutlierCount, 2),
    // tiles (≥ 1), stride (≥ WG), area (≥ 9) four times.
    (Kernel::ColourOutliers, 8),
    // segments twice; l ≥ 1 in ratio256 (as in laws_combine).
    (Kernel::LawsOutliers, 5),
    (Kernel::Mask, 0),
    (Kernel::GatherPlanes, 2),
    (Kernel::TreeScore, 1),
    // grid_width; a cell's pixel count (a thread's cell has x0 < width, y0 < height).
    (Kernel::CnnInput, 3),
    // cells, out_width (≥ 1).
    (Kernel::Conv, 4),
    // width, cell (≥ 1).
    (Kernel::CnnExpand, 4),
    (Kernel::UlrichBlur, 2),
    // r + g + b > 0 (under its `if`).
    (Kernel::UlrichClassify, 1),
];

/// The divisions and remainders of a module whose divisor is neither a
/// positive literal nor `max(_, positive literal)`.
/// Counts only what the entry point uses (the module compacted first).
pub fn runtime_divisions(module: &naga::Module) -> usize {
    use naga::{BinaryOperator, Expression, Literal, MathFunction};
    let mut module = module.clone();
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    // Positive only: max(x, −1) can be 0, and i32::MIN / −1 overflows.
    let nonzero_literal = |e: &Expression| match e {
        Expression::Literal(l) => match *l {
            Literal::U32(v) => v > 0,
            Literal::I32(v) => v > 0,
            Literal::AbstractInt(v) => v > 0,
            _ => false,
        },
        _ => false,
    };
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|e| &e.function));
    let mut count = 0;
    for f in functions {
        for (_, e) in f.expressions.iter() {
            let Expression::Binary { op, right, .. } = e else {
                continue;
            };
            if !matches!(op, BinaryOperator::Divide | BinaryOperator::Modulo) {
                continue;
            }
            let divisor = &f.expressions[*right];
            let safe = nonzero_literal(divisor)
                || match divisor {
                    Expression::Math {
                        fun: MathFunction::Max,
                        arg1: Some(b),
                        ..
                    } => nonzero_literal(&f.expressions[*b]),
                    _ => false,
                };
            count += usize::from(!safe);
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_runtime_division_is_audited() {
        let mut found = Vec::new();
        for &k in Kernel::ALL {
            found.push((k, runtime_divisions(&validate(k).unwrap())));
        }
        assert_eq!(
            found, AUDITED_DIVISIONS,
            "a kernel's run-time divisions changed: check each new divisor is never 0, then update AUDITED_DIVISIONS and the spec's list"
        );
    }

    #[test]
    fn every_shader_parses_and_validates() {
        for &k in Kernel::ALL {
            if let Err(e) = validate(k) {
                panic!("{e}");
            }
        }
    }

    /// The shader's bindings, by (binding, name), sorted.
    fn bindings(module: &naga::Module) -> Vec<(u32, String)> {
        let mut b: Vec<(u32, String)> = module
            .global_variables
            .iter()
            .filter_map(|(_, v)| {
                let r = v.binding.as_ref()?;
                assert_eq!(r.group, 0);
                Some((r.binding, v.name.clone().unwrap_or_default()))
            })
            .collect();
        b.sort();
        b
    }

    #[test]
    fn bindings_match_the_table() {
        for &k in Kernel::ALL {
            let module = validate(k).unwrap();
            let mut want = vec!["params"];
            want.extend(k.inputs());
            want.push(k.output());
            let want: Vec<(u32, String)> = want
                .iter()
                .enumerate()
                .map(|(i, n)| (i as u32, n.to_string()))
                .collect();
            assert_eq!(
                bindings(&module),
                want,
                "shaders/{}.wgsl bindings",
                k.name()
            );
        }
    }

    #[test]
    fn uniform_structs_match_their_rust_twins() {
        for &k in Kernel::ALL {
            let module = validate(k).unwrap();
            let (_, params) = module
                .global_variables
                .iter()
                .find(|(_, v)| v.binding.as_ref().is_some_and(|b| b.binding == 0))
                .expect("binding 0");
            assert_eq!(params.space, naga::AddressSpace::Uniform, "{}", k.name());
            let naga::TypeInner::Struct { members, span } = &module.types[params.ty].inner else {
                panic!("shaders/{}.wgsl: binding 0 is not a struct", k.name());
            };
            let names: Vec<&str> = members.iter().map(|m| m.name.as_deref().unwrap()).collect();
            assert_eq!(
                names,
                k.uniform_fields(),
                "shaders/{}.wgsl Params fields",
                k.name()
            );
            for (i, m) in members.iter().enumerate() {
                assert_eq!(m.offset, 4 * i as u32, "{}: field {:?}", k.name(), m.name);
                assert_eq!(
                    module.types[m.ty].inner,
                    naga::TypeInner::Scalar(naga::Scalar::U32),
                    "{}: field {:?} is not u32",
                    k.name(),
                    m.name
                );
            }
            assert_eq!(
                *span as usize,
                k.uniform_bytes(),
                "{}: uniform size",
                k.name()
            );
            assert!(k.uniform_bytes() <= 4 * UNIFORM_WORDS, "{}", k.name());
        }
    }

    #[test]
    fn every_kernel_uses_the_shared_workgroup_size() {
        for &k in Kernel::ALL {
            let module = validate(k).unwrap();
            assert_eq!(module.entry_points.len(), 1, "{}", k.name());
            assert_eq!(
                module.entry_points[0].workgroup_size,
                [WORKGROUP, 1, 1],
                "{}",
                k.name()
            );
            assert!(
                k.own_source().contains("@workgroup_size(WG)"),
                "shaders/{}.wgsl spells its workgroup size by hand",
                k.name()
            );
        }
    }
}
