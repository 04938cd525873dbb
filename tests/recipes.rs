//! A method added as a recipe and nothing else: `hsv-stats-outlier`, written
//! here outside the crate, tests only the nine window statistics of H, S
//! and V (the bins left out) against the bottom fences. It runs through the
//! session on every backend, which must agree with the oracle, and it
//! decides as its definition says.

use crate::support::every_backend;
use groundseg::error::Result;
use groundseg::frame::pack;
use groundseg::methods::{colour, Recipe, Tunables};
use groundseg::plan::{Builder, FeatureBuf, RefLayout};
use groundseg::{Family, FloorModel, Frame, FrontOutcome, Method, Output, Params, Session};

struct HsvStats;

impl Recipe for HsvStats {
    fn name(&self) -> &'static str {
        "hsv-stats-outlier"
    }

    fn families(&self) -> &'static [Family] {
        &[Family::Hsv]
    }

    fn layout(&self, _params: &Params) -> RefLayout {
        RefLayout::new(9, 0)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        b.colour(false);
        let f = colour::features(b, Family::Hsv, params).features;
        // Per channel: [bins, stats]; keep the stats.
        let stats: Vec<FeatureBuf> = f.iter().skip(1).step_by(2).cloned().collect();
        b.count_and_mask(&stats, 2);
        (f, stats)
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        Tunables::Counts {
            family: Family::Hsv,
            most: 9,
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        _layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let all = reference.fences(Family::Hsv, params, self.name())?;
        let per_channel = (params.bins + 3) as usize;
        let stats: Vec<[u32; 2]> = (0..3)
            .flat_map(|c| {
                all[c * per_channel + params.bins as usize..(c + 1) * per_channel].to_vec()
            })
            .collect();
        groundseg::methods::write_fences(data, &stats);
        Ok(())
    }
}

static HSV_STATS: HsvStats = HsvStats;

#[test]
fn a_recipe_is_all_a_new_method_needs() {
    let method = Method::from_recipe(&HSV_STATS).unwrap();
    struct Impostor;
    impl Recipe for Impostor {
        fn name(&self) -> &'static str {
            "hsv-outlier"
        }
        fn families(&self) -> &'static [Family] {
            HSV_STATS.families()
        }
        fn layout(&self, params: &Params) -> RefLayout {
            HSV_STATS.layout(params)
        }
        fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
            HSV_STATS.build(b, params)
        }
        fn tunables(&self, params: &Params) -> Tunables {
            HSV_STATS.tunables(params)
        }
        fn refdata(&self, r: &FloorModel, p: &Params, l: &RefLayout, d: &mut [u32]) -> Result<()> {
            HSV_STATS.refdata(r, p, l, d)
        }
    }
    static IMPOSTOR: Impostor = Impostor;
    assert!(
        Method::from_recipe(&IMPOSTOR).is_err(),
        "a registered name is refused"
    );
    let params = Params {
        window: 3,
        ..Params::default()
    };
    let (w, h) = (12, 8);
    let grey = Frame::new(w, h, vec![pack(120, 120, 120); (w * h) as usize]);
    // Left half grey like the floor, right half saturated blue.
    let front = Frame::new(
        w,
        h,
        (0..w * h)
            .map(|p| {
                if p % w < w / 2 {
                    pack(120, 120, 120)
                } else {
                    pack(20, 40, 230)
                }
            })
            .collect(),
    );
    let mut masks = Vec::new();
    for engine in every_backend(&params) {
        let name = engine.backend_name();
        let mut s = Session::new(engine, &[method]);
        s.observe_bottom(&grey).unwrap();
        let FrontOutcome::Segmented(r) = s.front(&front, Output::ALL).unwrap() else {
            panic!("{name}: not segmented");
        };
        let seg = &r[0].segmentation;
        // Far from the boundary: the grey column is floor, the blue one not.
        assert_eq!(seg.mask[0], 255, "{name}");
        assert_eq!(seg.mask[(w - 1) as usize], 0, "{name}");
        masks.push((name, seg.mask.clone(), seg.outliers.clone()));
    }
    for (name, m, c) in &masks[1..] {
        assert_eq!(
            (m, c),
            (&masks[0].1, &masks[0].2),
            "{name} differs from the oracle"
        );
    }
}
