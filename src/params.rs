//! Every tunable of the engine in one struct, with the documented defaults,
//! loadable from TOML (`--params FILE`) and checked field by field. A leaf:
//! the modules that use a tunable (`methods`, `nav`, `eval`) read it here.
//! Real-valued thresholds are turned into integers here, once, by the rules
//! in docs/SPEC.md ("Thresholds").

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `Ok` when `v` is finite and within `lo..=hi`, else the message
/// "`name` = v: lo..hi" (for the validators of parameter files).
pub fn check_range(name: &str, v: f64, lo: f64, hi: f64) -> std::result::Result<(), String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{name} = {v}: {lo}..{hi}"))
    }
}

/// Smallest and largest window side.
pub const WINDOW_RANGE: (u32, u32) = (3, 31);
/// Smallest and largest bin count.
pub const BINS_RANGE: (u32, u32) = (2, 32);
/// Largest bottom-frame history.
pub const MAX_HISTORY: u32 = 64;

/// Per-family count thresholds of the outlier methods: a pixel is an
/// obstacle when more of its features than this are outliers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaxOutliers {
    /// HSV family (3 * (bins + 3) features).
    pub hsv: u32,
    /// RGB family (3 * (bins + 3) features).
    pub rgb: u32,
    /// Edges family (1 feature).
    pub edges: u32,
    /// Laws family (the selected maps).
    pub laws: u32,
}

impl MaxOutliers {
    /// The threshold of a bottom-camera family (0 for any other).
    pub fn of(&self, family: crate::family::Family) -> u32 {
        use crate::family::Family;
        match family {
            Family::Hsv => self.hsv,
            Family::Rgb => self.rgb,
            Family::Edges => self.edges,
            Family::Laws => self.laws,
            Family::Ulrich => 0,
        }
    }

    /// Sets the threshold of a bottom-camera family.
    pub fn set(&mut self, family: crate::family::Family, value: u32) {
        use crate::family::Family;
        match family {
            Family::Hsv => self.hsv = value,
            Family::Rgb => self.rgb = value,
            Family::Edges => self.edges = value,
            Family::Laws => self.laws = value,
            Family::Ulrich => {}
        }
    }
}

impl Default for MaxOutliers {
    fn default() -> Self {
        MaxOutliers {
            hsv: 8,
            rgb: 10,
            edges: 0,
            laws: 0,
        }
    }
}

/// Thresholds of the distance methods.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Distance {
    /// L1 distance thresholds for H, S, V on the 0..2 scale.
    pub hsv: [f64; 3],
    /// L1 distance thresholds for R, G, B on the 0..2 scale.
    pub rgb: [f64; 3],
    /// Largest |front edgeness - bottom edgeness| that is floor (0..1).
    pub edges: f64,
    /// Largest relative difference |E - mean| / mean of a selected Laws map (0..16).
    pub laws: f64,
}

impl Default for Distance {
    fn default() -> Self {
        // The thesis's figure D-14 (HSV), D-12 (RGB), appendix D-2-1 (edges)
        // and table D-1 mask 2 (Laws).
        Distance {
            hsv: [1.3, 1.3, 2.0],
            rgb: [1.97, 1.97, 1.97],
            edges: 0.3,
            laws: 0.4,
        }
    }
}

/// Ulrich & Nourbakhsh's baseline (2000), and the thesis's window variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UlrichParams {
    /// Hue and intensity bins (2..=32).
    pub bins: u32,
    /// Trapezoid width at the bottom row, fraction of the image width.
    pub bottom_width: f64,
    /// Trapezoid width at its top, fraction of the image width.
    pub top_width: f64,
    /// Trapezoid height, fraction of the image height.
    pub height: f64,
    /// Previous front frames whose trapezoids form the reference (1..=64).
    pub history: u32,
    /// Obstacle when the pixel's hue bin holds less than this fraction of the
    /// (smoothed) reference hue counts.
    pub hue_threshold: f64,
    /// Likewise for the intensity bin.
    pub intensity_threshold: f64,
    /// Hue is tested only where the HSI saturation is at least this (0..1).
    pub min_saturation: f64,
    /// ... and the intensity at least this (0..1).
    pub min_intensity: f64,
    /// ulrich-window: L1 distance thresholds of the H and I window histograms (0..2);
    /// a pixel is an obstacle when both are exceeded (the thesis's setting).
    pub window_threshold: [f64; 2],
}

impl Default for UlrichParams {
    fn default() -> Self {
        UlrichParams {
            bins: 32,
            bottom_width: 0.6,
            top_width: 0.3,
            height: 0.25,
            history: 3,
            hue_threshold: 0.01,
            intensity_threshold: 0.01,
            min_saturation: 0.1,
            min_intensity: 0.1,
            window_threshold: [0.19, 0.19],
        }
    }
}

/// Which floor pixels of the mask are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FloorRegion {
    /// Every pixel the method calls floor (the thesis's masks).
    All,
    /// Only the largest floor region connected to the bottom row: the floor
    /// the drone stands over reaches the image's bottom edge, so floor-like
    /// walls and ceilings that do not connect to it are obstacles.
    BottomConnected,
    /// Free space per column, then the bottom-connected region: in each
    /// column, scanning up from the bottom row, everything above the first
    /// run of obstacle pixels at least 1/40 of the image high is obstacle
    /// (obstacles stand on the floor, so a column's floor ends at the first
    /// obstacle).
    BottomColumns,
    /// The bottom-connected region of the floor below the horizon: no
    /// pixel whose centre lies above the horizon of the front camera at
    /// the frame's pitch and roll (`Frame::attitude`) can be floor. A frame
    /// with no known attitude gets the bottom-connected rule alone.
    BelowHorizon,
}

/// Navigation parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavParams {
    /// Columns the image is split into (odd keeps one straight ahead), 1..=9.
    pub columns: u32,
    /// Stop when the free region is smaller than this fraction of the image.
    pub min_region: f64,
    /// A column is blocked when its share of the label's region is under
    /// this fraction of the best column's share.
    pub blocked_fraction: f64,
}

impl Default for NavParams {
    fn default() -> Self {
        NavParams {
            columns: 3,
            min_region: 0.02,
            blocked_fraction: 0.25,
        }
    }
}

/// All parameters of the engine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Side of the feature window (odd, 3..=31).
    pub window: u32,
    /// Histogram bins per channel (2..=32).
    pub bins: u32,
    /// Bottom frames in the reference (1..=64).
    pub bottom_history: u32,
    /// IQR multiple of the outlier fences (0..=16), rounded to 1/4.
    pub iqr_factor: f64,
    /// Side of the Laws energy window (odd, 3..=31).
    pub laws_window: u32,
    /// Remove the local mean before the Laws filters.
    pub laws_remove_mean: bool,
    /// Side of the local-mean window (odd, 3..=31).
    pub laws_mean_window: u32,
    /// Divide the Laws energies by the L5L5 energy.
    pub laws_normalise: bool,
    /// Laws maps used by both Laws methods, numbered 1..=9 as in the thesis.
    pub laws_maps: Vec<u32>,
    /// Count thresholds of the outlier methods.
    pub max_outliers: MaxOutliers,
    /// Thresholds of the distance methods.
    pub distance: Distance,
    /// The Ulrich & Nourbakhsh baseline.
    pub ulrich: UlrichParams,
    /// Navigation from the mask.
    pub navigation: NavParams,
    /// Post-processing of the mask: `all`, `bottom-connected`, `bottom-columns` or `below-horizon`.
    pub floor_region: FloorRegion,
    /// Temporal smoothing: a pixel is floor when more than half of the
    /// method's last `temporal_frames` masks of the sequence (this frame's
    /// among them) say floor (odd, 1..=9; 1: off).
    pub temporal_frames: u32,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            window: 15,
            bins: 10,
            bottom_history: 3,
            iqr_factor: 1.5,
            laws_window: 15,
            laws_remove_mean: true,
            laws_mean_window: 15,
            laws_normalise: false,
            laws_maps: vec![2],
            max_outliers: MaxOutliers::default(),
            distance: Distance::default(),
            ulrich: UlrichParams::default(),
            navigation: NavParams::default(),
            floor_region: FloorRegion::All,
            temporal_frames: 1,
        }
    }
}

fn odd_window(field: &str, w: u32) -> Result<()> {
    if w < WINDOW_RANGE.0 || w > WINDOW_RANGE.1 || w.is_multiple_of(2) {
        return Err(Error::param(
            field,
            format!("{w} is not an odd window side in 3..=31"),
        ));
    }
    Ok(())
}

fn unit_range(field: &str, v: f64, hi: f64) -> Result<()> {
    if !(v.is_finite() && (0.0..=hi).contains(&v)) {
        return Err(Error::param(field, format!("{v} is outside 0..={hi}")));
    }
    Ok(())
}

impl Params {
    /// Reads and checks a TOML parameter file; absent fields keep their defaults.
    pub fn load(path: &Path) -> Result<Params> {
        let text = crate::files::read_text(path).map_err(|e| Error::ParamFile {
            path: path.to_path_buf(),
            reason: e.reason(),
        })?;
        Params::parse(&text).map_err(|e| match e {
            Error::ParamFile { reason, .. } => Error::ParamFile {
                path: path.to_path_buf(),
                reason,
            },
            other => other,
        })
    }

    /// Parses and checks the text of a parameter file (the error's path is
    /// empty: `load` names the file).
    pub fn parse(text: &str) -> Result<Params> {
        let params: Params = toml::from_str(text).map_err(|e| Error::ParamFile {
            path: Default::default(),
            reason: e.to_string().trim().replace('\n', " "),
        })?;
        params.validate()?;
        Ok(params)
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<()> {
        odd_window("window", self.window)?;
        odd_window("laws_window", self.laws_window)?;
        odd_window("laws_mean_window", self.laws_mean_window)?;
        if self.bins < BINS_RANGE.0 || self.bins > BINS_RANGE.1 {
            return Err(Error::param(
                "bins",
                format!("{} is outside 2..=32", self.bins),
            ));
        }
        if self.bottom_history == 0 || self.bottom_history > MAX_HISTORY {
            return Err(Error::param(
                "bottom_history",
                format!("{} is outside 1..=64", self.bottom_history),
            ));
        }
        unit_range("iqr_factor", self.iqr_factor, 16.0)?;
        if !(1..=9).contains(&self.temporal_frames) || self.temporal_frames.is_multiple_of(2) {
            return Err(Error::param(
                "temporal_frames",
                format!("{} is not odd in 1..=9", self.temporal_frames),
            ));
        }
        if self.laws_maps.is_empty() {
            return Err(Error::param(
                "laws_maps",
                "needs at least one map number in 1..=9",
            ));
        }
        for &m in &self.laws_maps {
            if !(1..=9).contains(&m) {
                return Err(Error::param(
                    "laws_maps",
                    format!("{m} is not a map number in 1..=9"),
                ));
            }
        }
        for (i, &t) in self.distance.hsv.iter().enumerate() {
            unit_range(&format!("distance.hsv[{i}]"), t, 2.0)?;
        }
        for (i, &t) in self.distance.rgb.iter().enumerate() {
            unit_range(&format!("distance.rgb[{i}]"), t, 2.0)?;
        }
        unit_range("distance.edges", self.distance.edges, 1.0)?;
        unit_range("distance.laws", self.distance.laws, 16.0)?;
        let u = &self.ulrich;
        if u.bins < BINS_RANGE.0 || u.bins > BINS_RANGE.1 {
            return Err(Error::param(
                "ulrich.bins",
                format!("{} is outside 2..=32", u.bins),
            ));
        }
        if u.history == 0 || u.history > MAX_HISTORY {
            return Err(Error::param(
                "ulrich.history",
                format!("{} is outside 1..=64", u.history),
            ));
        }
        for (field, v) in [
            ("ulrich.bottom_width", u.bottom_width),
            ("ulrich.top_width", u.top_width),
            ("ulrich.height", u.height),
            ("ulrich.hue_threshold", u.hue_threshold),
            ("ulrich.intensity_threshold", u.intensity_threshold),
            ("ulrich.min_saturation", u.min_saturation),
            ("ulrich.min_intensity", u.min_intensity),
            ("navigation.min_region", self.navigation.min_region),
            (
                "navigation.blocked_fraction",
                self.navigation.blocked_fraction,
            ),
        ] {
            unit_range(field, v, 1.0)?;
        }
        if u.height <= 0.0 || u.bottom_width <= 0.0 {
            return Err(Error::param(
                "ulrich.height",
                "the trapezoid needs a height and a bottom width above 0",
            ));
        }
        for (i, &t) in u.window_threshold.iter().enumerate() {
            unit_range(&format!("ulrich.window_threshold[{i}]"), t, 2.0)?;
        }
        if !(1..=9).contains(&self.navigation.columns) {
            return Err(Error::param(
                "navigation.columns",
                format!("{} is outside 1..=9", self.navigation.columns),
            ));
        }
        let features = 3 * (self.bins + 3);
        for (field, v, most) in [
            ("max_outliers.hsv", self.max_outliers.hsv, features),
            ("max_outliers.rgb", self.max_outliers.rgb, features),
            ("max_outliers.edges", self.max_outliers.edges, 1),
            ("max_outliers.laws", self.max_outliers.laws, 9),
        ] {
            if v > most {
                return Err(Error::param(
                    field,
                    format!("{v} is more than the family's {most} features"),
                ));
            }
        }
        Ok(())
    }

    /// The IQR factor in quarters: round(iqr_factor * 4).
    pub fn iqr_quarters(&self) -> i64 {
        (self.iqr_factor * 4.0).round() as i64
    }

    /// Whether Laws map `k` (0-based) is selected.
    pub fn laws_selected(&self, k: usize) -> bool {
        self.laws_maps.contains(&(k as u32 + 1))
    }
}

/// A real threshold t as an integer number of 1/65536: round(t * 65536).
pub fn to_q16(t: f64) -> u64 {
    (t * 65536.0).round() as u64
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_readme_parameter_file_parses_and_shows_the_defaults() {
        let readme = include_str!("../README.md");
        let start = readme
            .find("```toml\nwindow = 15")
            .expect("the README's parameter block")
            + 8;
        let block = &readme[start..start + readme[start..].find("```").expect("its end")];
        assert_eq!(Params::parse(block).unwrap(), Params::default());
    }

    use super::*;

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
        assert_eq!(Params::default().iqr_quarters(), 6);
    }

    #[test]
    fn bad_fields_are_named() {
        let p = Params {
            window: 16,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("`window`"));
        let p = Params {
            bins: 33,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("`bins`"));
        let mut p = Params::default();
        p.distance.hsv[1] = 2.5;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("distance.hsv[1]"));
        let p = Params {
            laws_maps: vec![10],
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("laws_maps"));
    }

    #[test]
    fn toml_round_trip_and_unknown_field() {
        let p: Params =
            toml::from_str("window = 31\nbins = 32\n[max_outliers]\nhsv = 4\n").unwrap();
        assert_eq!(
            (p.window, p.bins, p.max_outliers.hsv, p.max_outliers.rgb),
            (31, 32, 4, 10)
        );
        assert!(toml::from_str::<Params>("windw = 3").is_err());
    }
}
