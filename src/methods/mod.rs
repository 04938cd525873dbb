//! Segmentation methods as recipes. A method is a `Recipe`: it names
//! itself, says which reference it needs (the bottom families it tests
//! against, or the trapezoid of previous front frames), lays out its
//! reference data, builds its front plan from the `plan::Builder` blocks
//! and fills its reference data from a `FloorModel`. `Method` is the
//! descriptor the rest of the crate passes around (copyable, compared by
//! name); `Method::all` is the registry.
//!
//! One file per feature family holds that family's feature steps (shared
//! by its bottom and front plans) and its methods: `colour` (hsv-*,
//! rgb-*), `edges`, `laws`, `ulrich`. A new method is a new recipe (in its
//! family's file or a file of its own) and one line in `REGISTRY`.

pub mod cnn;
pub mod colour;
pub mod edges;
pub mod laws;
pub mod learned;
pub mod ulrich;

use crate::error::{Error, Result};
use crate::family::Family;
use crate::floor::FloorModel;
use crate::params::Params;
use crate::plan::{Builder, FeatureBuf, Plan, RefLayout};
use std::fmt;

/// What a method is: everything the plan builder, the reference and the
/// session need to know of it.
pub trait Recipe: Sync {
    /// The name users type, e.g. `hsv-outlier`.
    fn name(&self) -> &'static str;

    /// The bottom-camera families whose frames the reference must hold.
    fn families(&self) -> &'static [Family];

    /// Whether the reference is the trapezoid of previous front frames
    /// (Ulrich & Nourbakhsh) rather than, or besides, bottom frames.
    fn needs_trapezoid(&self) -> bool {
        false
    }

    /// The reference-data layout of its front plan.
    fn layout(&self, params: &Params) -> RefLayout;

    /// Builds the front plan's steps, from the colour stage to the mask,
    /// and returns (every feature, the tested features in fence order).
    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>);

    /// The thresholds calibration searches, and how.
    fn tunables(&self, params: &Params) -> Tunables;

    /// Fills the reference data (`data` is zeroed, `layout.len` words).
    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()>;
}

/// A method's thresholds as calibration (`eval::calibrate`) searches them.
pub enum Tunables {
    /// The IQR factor and the family's count threshold (`max_outliers`),
    /// swept exactly on the engine's per-pixel counts.
    Counts {
        /// The family whose `max_outliers` is swept.
        family: Family,
        /// Its largest meaningful value (the number of tested features).
        most: u32,
    },
    /// One threshold per distance plane, swept exactly on the planes by
    /// coordinate ascent: floor where D ≤ round(65536 t)·A for every plane
    /// (or, with `any`, for at least one).
    Distances {
        /// The feature planes holding the distances, in threshold order.
        planes: Vec<String>,
        /// The thresholds to start from.
        start: Vec<f64>,
        /// Floor when any test passes rather than all.
        any: bool,
        /// Writes the thresholds into the parameters.
        set: fn(&mut Params, &[f64]),
    },
    /// Real parameters on a grid (every combination), one engine run each.
    Grid {
        /// Per axis, the values tried.
        axes: Vec<Vec<f64>>,
        /// Writes one combination into the parameters.
        set: fn(&mut Params, &[f64]),
        /// The combination in words, for the report.
        describe: fn(&[f64]) -> String,
    },
}

impl Tunables {
    /// Nothing to search: a trained classifier's threshold is its file's
    /// (`describe` says where it comes from).
    pub fn trained(describe: fn(&[f64]) -> String) -> Tunables {
        Tunables::Grid {
            axes: vec![vec![0.0]],
            set: |_, _| {},
            describe,
        }
    }
}

/// Every method, in the order the CLI lists them.
static REGISTRY: &[&dyn Recipe] = &[
    &colour::HSV_OUTLIER,
    &colour::RGB_OUTLIER,
    &edges::EDGES_OUTLIER,
    &laws::LAWS_OUTLIER,
    &colour::HSV_DISTANCE,
    &colour::RGB_DISTANCE,
    &edges::EDGES_DISTANCE,
    &laws::LAWS_DISTANCE,
    &ulrich::ULRICH,
    &ulrich::ULRICH_WINDOW,
    &learned::LEARNED,
    &cnn::CNN,
];

/// A segmentation method: a handle on its recipe.
#[derive(Clone, Copy)]
pub struct Method(&'static dyn Recipe);

impl Method {
    /// Every method, in the order the CLI lists them.
    pub fn all() -> Vec<Method> {
        REGISTRY.iter().map(|&r| Method(r)).collect()
    }

    /// Parses a name such as `hsv-outlier`.
    pub fn parse(name: &str) -> Result<Method> {
        Method::all()
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                let known: Vec<&str> = Method::all().iter().map(|m| m.name()).collect();
                Error::UnknownMethod(name.to_string(), known.join(", "))
            })
    }

    /// A method from a recipe outside the registry (an experiment, a
    /// classifier loaded at run time). Its name must differ from every
    /// registered method's (methods are compared by name): an error if not.
    pub fn from_recipe(recipe: &'static dyn Recipe) -> Result<Method> {
        if REGISTRY.iter().any(|r| r.name() == recipe.name()) {
            return Err(Error::param(
                "method",
                format!("`{}` is a registered method's name", recipe.name()),
            ));
        }
        Ok(Method(recipe))
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        self.0.name()
    }

    /// Its recipe.
    pub fn recipe(self) -> &'static dyn Recipe {
        self.0
    }

    /// The bottom families its reference needs.
    pub fn families(self) -> &'static [Family] {
        self.0.families()
    }

    /// Whether its reference is the trapezoid of previous front frames.
    pub fn needs_trapezoid(self) -> bool {
        self.0.needs_trapezoid()
    }

    fn index(self) -> usize {
        REGISTRY
            .iter()
            .position(|r| r.name() == self.name())
            .unwrap_or(usize::MAX)
    }

    /// The reference data of its front plan for this frame.
    pub fn refdata(
        self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
    ) -> Result<Vec<u32>> {
        let mut data = vec![0u32; layout.len as usize];
        self.0.refdata(reference, params, layout, &mut data)?;
        if !self.families().is_empty() {
            // The layout's last word: the edge threshold of the held bottom
            // frames (read by plans with edgeness; 0 when none are held).
            data[layout.thr_index as usize] = reference.edge_threshold();
        }
        Ok(data)
    }
}

impl PartialEq for Method {
    fn eq(&self, other: &Method) -> bool {
        self.name() == other.name()
    }
}

impl Eq for Method {}

impl std::hash::Hash for Method {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.name().hash(state)
    }
}

impl PartialOrd for Method {
    fn partial_cmp(&self, other: &Method) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Method {
    fn cmp(&self, other: &Method) -> std::cmp::Ordering {
        (self.index(), self.name()).cmp(&(other.index(), other.name()))
    }
}

impl fmt::Debug for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Method({})", self.name())
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a plan computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// A front frame: features, tests and the mask of a method.
    Front(Method),
    /// A bottom frame: the features of a family, for the reference.
    Bottom(Family),
}

/// What shapes a plan, besides the engine's parameters: the frame size and the role.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PlanKey {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// What it computes.
    pub role: Role,
}

/// Makes `cnn` or `learned` (whichever runs it) use a loaded classifier
/// in place of its built-in one, for the whole process (`--model FILE`);
/// returns the method's name. An error once that method has used another
/// classifier: plans made with one must never meet another's data.
pub fn use_classifier(classifier: crate::learn::load::Classifier) -> Result<&'static str> {
    use crate::learn::load::Classifier;
    let name = classifier.method_name();
    match classifier {
        Classifier::Network(n) => cnn::CNN.use_network(n)?,
        Classifier::Trees(m) => learned::Learned::use_model(m)?,
    }
    Ok(name)
}

/// The refdata layout of a role (bottom plans read only the edge threshold).
pub fn ref_layout(role: Role, params: &Params) -> RefLayout {
    match role {
        Role::Bottom(_) => RefLayout::new(0, 0),
        Role::Front(m) => m.recipe().layout(params),
    }
}

/// The features of a family on a frame, from the colour stage on.
fn family_features(b: &mut Builder, family: Family, params: &Params) -> Vec<FeatureBuf> {
    match family {
        Family::Hsv | Family::Rgb => {
            b.colour(false);
            let cf = colour::features(b, family, params);
            let test = crate::fused::colour::ColourTest::None;
            b.fuse(colour::fusion(family, params, &cf, test, 0, Vec::new()));
            cf.features
        }
        Family::Edges => {
            b.colour(false);
            let f = edges::features(b, params);
            b.fuse(edges::fusion(params, f.buf, 0, b.layout.thr_index));
            vec![f]
        }
        Family::Laws => {
            b.colour(false);
            let f = laws::features(b, params);
            b.fuse(crate::fused::Fusion::Laws(laws::fusion(
                params, f.buf, None,
            )));
            vec![f]
        }
        Family::Ulrich => {
            b.colour(true);
            Vec::new()
        }
    }
}

/// Writes (lo, hi) fence pairs at words 0.. of the reference data.
pub fn write_fences(data: &mut [u32], fences: &[[u32; 2]]) {
    for (f, [lo, hi]) in fences.iter().enumerate() {
        data[2 * f] = *lo;
        data[2 * f + 1] = *hi;
    }
}

/// Never an outlier.
pub const OPEN: [u32; 2] = [0, u32::MAX];

/// Builds the plan for a key under `params`.
pub fn build_plan(key: PlanKey, params: &Params) -> Result<Plan> {
    params.validate()?;
    let layout = ref_layout(key.role, params);
    let mut b = Builder::new(key.width, key.height, layout)?;
    let (features, tested) = match key.role {
        Role::Bottom(family) => (family_features(&mut b, family, params), Vec::new()),
        Role::Front(method) => method.recipe().build(&mut b, params),
    };
    Ok(b.finish(features, tested))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_unique() {
        let all = Method::all();
        for m in &all {
            assert_eq!(Method::parse(m.name()).unwrap(), *m);
        }
        let mut names: Vec<&str> = all.iter().map(|m| m.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
        let e = Method::parse("hsv").unwrap_err().to_string();
        assert!(
            e.contains("hsv-outlier") && e.contains("ulrich-window"),
            "{e}"
        );
    }

    #[test]
    fn every_layout_matches_its_tested_planes() {
        let params = Params::default();
        for m in Method::all() {
            let key = PlanKey {
                width: 9,
                height: 7,
                role: Role::Front(m),
            };
            let plan = build_plan(key, &params).unwrap();
            let planes: u32 = plan.tested.iter().map(|f| f.planes).sum();
            assert_eq!(plan.layout.fences, planes, "{m}");
            assert!(plan.mask.is_some() && plan.count.is_some(), "{m}");
        }
    }
}
