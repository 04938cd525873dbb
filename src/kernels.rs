//! The kernel table: every compute kernel's name, WGSL source and bindings,
//! declared once. The GPU backend builds its bind-group layouts and
//! pipelines from this table; the CPU backend dispatches to the twin of the
//! same name in `cpu/`. Binding 0 of every kernel is its uniform; then come
//! the read-only storage buffers, then exactly one read-write output.

/// Source shared by every kernel, prepended to each.
pub const COMMON_WGSL: &str = include_str!("../shaders/common.wgsl");

/// Every compute kernel of the engine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    /// RGB8 to the packed channel plane.
    Colour,
    /// Windowed histograms, vertical pass.
    HistColumns,
    /// Windowed histograms, horizontal pass.
    HistRows,
    /// Box sums, vertical pass.
    BoxColumns,
    /// Box sums, horizontal pass.
    BoxRows,
    /// Window mean, deviation and entropy.
    WindowStats,
    /// Sobel gradient magnitude.
    Sobel,
    /// The 16 Laws responses.
    LawsFilter,
    /// The 9 Laws energy maps.
    LawsCombine,
    /// Window histogram distance to the bottom histogram.
    HistDistance,
    /// Per-pixel count of features outside their interval.
    OutlierCount,
    /// Outlier count to the 255/0 mask.
    Mask,
    /// Ulrich & Nourbakhsh: 5x5 Gaussian blur of RGB.
    UlrichBlur,
    /// Ulrich & Nourbakhsh: per-pixel test against the trapezoid histograms.
    UlrichClassify,
}

impl Kernel {
    /// Every kernel, in table order.
    pub const ALL: [Kernel; 14] = [
        Kernel::Colour,
        Kernel::HistColumns,
        Kernel::HistRows,
        Kernel::BoxColumns,
        Kernel::BoxRows,
        Kernel::WindowStats,
        Kernel::Sobel,
        Kernel::LawsFilter,
        Kernel::LawsCombine,
        Kernel::HistDistance,
        Kernel::OutlierCount,
        Kernel::Mask,
        Kernel::UlrichBlur,
        Kernel::UlrichClassify,
    ];

    /// The file stem shared by the shader and its CPU twin.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Colour => "colour",
            Kernel::HistColumns => "hist_columns",
            Kernel::HistRows => "hist_rows",
            Kernel::BoxColumns => "box_columns",
            Kernel::BoxRows => "box_rows",
            Kernel::WindowStats => "window_stats",
            Kernel::Sobel => "sobel",
            Kernel::LawsFilter => "laws_filter",
            Kernel::LawsCombine => "laws_combine",
            Kernel::HistDistance => "hist_distance",
            Kernel::OutlierCount => "outlier_count",
            Kernel::Mask => "mask",
            Kernel::UlrichBlur => "ulrich_blur",
            Kernel::UlrichClassify => "ulrich_classify",
        }
    }

    /// The kernel's own WGSL (without the common prelude).
    pub fn own_source(self) -> &'static str {
        match self {
            Kernel::Colour => include_str!("../shaders/colour.wgsl"),
            Kernel::HistColumns => include_str!("../shaders/hist_columns.wgsl"),
            Kernel::HistRows => include_str!("../shaders/hist_rows.wgsl"),
            Kernel::BoxColumns => include_str!("../shaders/box_columns.wgsl"),
            Kernel::BoxRows => include_str!("../shaders/box_rows.wgsl"),
            Kernel::WindowStats => include_str!("../shaders/window_stats.wgsl"),
            Kernel::Sobel => include_str!("../shaders/sobel.wgsl"),
            Kernel::LawsFilter => include_str!("../shaders/laws_filter.wgsl"),
            Kernel::LawsCombine => include_str!("../shaders/laws_combine.wgsl"),
            Kernel::HistDistance => include_str!("../shaders/hist_distance.wgsl"),
            Kernel::OutlierCount => include_str!("../shaders/outlier_count.wgsl"),
            Kernel::Mask => include_str!("../shaders/mask.wgsl"),
            Kernel::UlrichBlur => include_str!("../shaders/ulrich_blur.wgsl"),
            Kernel::UlrichClassify => include_str!("../shaders/ulrich_classify.wgsl"),
        }
    }

    /// The complete WGSL module: the common prelude, then the kernel.
    pub fn source(self) -> String {
        format!("{COMMON_WGSL}\n{}", self.own_source())
    }

    /// Number of read-only storage buffers (bindings 1..=inputs); the
    /// read-write output is binding inputs + 1.
    pub fn inputs(self) -> usize {
        match self {
            Kernel::Colour | Kernel::HistColumns | Kernel::HistRows | Kernel::BoxRows => 1,
            Kernel::Sobel | Kernel::LawsCombine | Kernel::Mask | Kernel::UlrichBlur => 1,
            Kernel::BoxColumns
            | Kernel::LawsFilter
            | Kernel::HistDistance
            | Kernel::OutlierCount => 2,
            Kernel::UlrichClassify => 2,
            Kernel::WindowStats => 3,
        }
    }
}

/// Parses and validates one kernel's complete module with naga, as wgpu
/// would, and returns a readable error naming the kernel.
pub fn validate(kernel: Kernel) -> Result<naga::Module, String> {
    let source = kernel.source();
    let module = naga::front::wgsl::parse_str(&source).map_err(|e| {
        format!(
            "shaders/{}.wgsl: {}",
            kernel.name(),
            e.emit_to_string(&source)
        )
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| {
        format!(
            "shaders/{}.wgsl: {}",
            kernel.name(),
            e.emit_to_string(&source)
        )
    })?;
    Ok(module)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shader_parses_and_validates() {
        for k in Kernel::ALL {
            if let Err(e) = validate(k) {
                panic!("{e}");
            }
        }
    }

    #[test]
    fn bindings_match_the_table() {
        // The shader declares exactly 1 uniform + inputs + 1 output bindings.
        for k in Kernel::ALL {
            let module = validate(k).unwrap();
            let bindings = module
                .global_variables
                .iter()
                .filter(|(_, v)| v.binding.is_some())
                .count();
            assert_eq!(
                bindings,
                k.inputs() + 2,
                "shaders/{}.wgsl binding count",
                k.name()
            );
        }
    }
}
