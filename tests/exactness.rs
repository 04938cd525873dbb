//! Every backend equals the scalar reference, word for word: at every step
//! of every method's plan (traced, one submission a step), in the final
//! contents of every buffer after the real single-submission run (mask,
//! counts and features among them; by_hand.rs compares the unpacked
//! `Segmentation` of every backend), in every
//! bottom feature and in Ulrich's trapezoid reference. Seeded random
//! frames, odd sizes, the smallest and largest windows and bin counts,
//! black, white and saturated frames, and a 1920x1080 frame at the bound.
//! The backends come from the one harness (`support::candidates`).

use crate::support::{
    assert_buffers_equal, assert_planes_equal, assert_segmentations_equal, assert_traces_equal,
    candidates, oracle, random_frame, runs_the_steps,
};
use groundseg::engine::Output;
use groundseg::frame::pack;
use groundseg::methods::{PlanKey, Role};
use groundseg::scene::render_default;
use groundseg::{Engine, Family, Frame, Method, Params, Reference};

fn params(window: u32, bins: u32) -> Params {
    Params {
        window,
        bins,
        ..Params::default()
    }
}

/// The oracle's reference from `bottom` (every bottom family) and the
/// trapezoid of `front`, checked against the candidate's on the way.
fn references(
    case: &str,
    cpu: &mut Engine,
    other: &mut Engine,
    front: &Frame,
    bottom: &Frame,
    params: &Params,
) -> Reference {
    let mut reference = Reference::new(params.bottom_history as usize);
    for family in Family::BOTTOM {
        let c = cpu.bottom_features(bottom, family).unwrap();
        let g = other.bottom_features(bottom, family).unwrap();
        assert_eq!(c.features.len(), g.features.len());
        for (k, (a, b)) in c.features.iter().zip(&g.features).enumerate() {
            assert_planes_equal(
                &format!("{case}: bottom {} feature {k}", family.name()),
                bottom.width,
                a,
                b,
            );
        }
        assert_eq!(
            (&c.whole_hist, c.gradient_sum, c.edge_pixels, &c.map_sums),
            (&g.whole_hist, g.gradient_sum, g.edge_pixels, &g.map_sums),
            "{case}: bottom {} summaries",
            family.name()
        );
        reference.push(c);
    }
    // Ulrich's reference: the trapezoid of the front frame itself.
    let mut other_reference = reference.clone();
    cpu.observe_front(&mut reference, front).unwrap();
    other.observe_front(&mut other_reference, front).unwrap();
    assert_eq!(
        reference.trapezoids(),
        other_reference.trapezoids(),
        "{case}: trapezoid histograms (bins {})",
        params.ulrich.bins
    );
    reference
}

/// Runs every family's bottom features and every method's front plan on
/// the oracle and on every candidate and compares everything.
fn check_methods(case: &str, front: &Frame, bottom: &Frame, params: Params, methods: &[Method]) {
    for mut other in candidates(&params) {
        let mut cpu = oracle(&params);
        let case = format!("{case} [{}]", other.backend_name());
        let reference = references(&case, &mut cpu, &mut other, front, bottom, &params);
        for &method in methods {
            let case = format!("{case} {method}");
            // What every backend shares: the mask, the counts and every
            // feature plane, from the real single-submission path.
            // The counts-only run is the fast path's strip pass; the full
            // one its features pass.
            for output in [Output::COUNTS, Output::ALL] {
                let sc = cpu.segment(front, &reference, method, output).unwrap();
                let sg = other.segment(front, &reference, method, output).unwrap();
                assert_segmentations_equal(&format!("{case} {output:?}"), &sc, &sg);
            }
            if !runs_the_steps(&other) {
                continue;
            }
            // The real path first, on the plan's fresh buffers, so that no
            // traced run has left its results in them.
            let bc = cpu.all_buffers(front, &reference, method).unwrap();
            let bg = other.all_buffers(front, &reference, method).unwrap();
            let tc = cpu.trace(front, &reference, method).unwrap();
            let tg = other.trace(front, &reference, method).unwrap();
            let plan = cpu
                .plan(front.width, front.height, Role::Front(method))
                .unwrap()
                .clone();
            assert_buffers_equal(&case, &plan, &bc, &bg);
            assert_traces_equal(&case, &plan, &tc, &tg);
            // Every kernel of the plan ran and the trace saw each step.
            assert_eq!(tc.entries.len(), plan.steps.len());
        }
    }
}

fn check(case: &str, front: &Frame, bottom: &Frame, params: Params) {
    check_methods(case, front, bottom, params, &Method::all());
}

#[test]
fn one_by_one() {
    let f = random_frame(1, 1, 1, 1);
    let b = random_frame(2, 1, 1, 1);
    check("1x1 w3 b2", &f, &b, params(3, 2));
    check("1x1 w31 b32", &f, &b, params(31, 32));
}

#[test]
fn seven_by_five() {
    let f = random_frame(3, 7, 5, 2);
    let b = random_frame(4, 5, 7, 2);
    check("7x5 w3 b10", &f, &b, params(3, 10));
    let p = Params {
        laws_remove_mean: false,
        laws_normalise: true,
        laws_maps: vec![1, 5, 9],
        ..params(31, 32)
    };
    check("7x5 w31 b32 laws raw normalised", &f, &b, p);
}

#[test]
fn odd_641_by_359() {
    let s = render_default(3, (641, 359), (320, 240)).unwrap();
    check("641x359 scene w15 b10", &s.front, &s.bottom, params(15, 10));
    let r = random_frame(5, 641, 359, 23);
    check("641x359 random w3 b32", &r, &s.bottom, params(3, 32));
}

#[test]
fn full_hd_at_the_size_bound() {
    // 1920x1080 is the largest common size under the 2^21-pixel bound that
    // docs/SPEC.md proves the overflow rules at: the largest window and bin
    // count, on the methods whose sums grow with them.
    let key = PlanKey {
        width: 1920,
        height: 1080,
        role: Role::Front(Method::parse("hsv-outlier").unwrap()),
    };
    assert!(groundseg::methods::build_plan(key, &Params::default()).is_ok());
    let s = render_default(7, (1920, 1080), (320, 240)).unwrap();
    let p = Params {
        bottom_history: 1,
        ..params(31, 32)
    };
    let methods: Vec<Method> = ["hsv-outlier", "laws-outlier", "rgb-distance", "ulrich"]
        .iter()
        .map(|m| Method::parse(m).unwrap())
        .collect();
    check_methods("1920x1080 scene w31 b32", &s.front, &s.bottom, p, &methods);
}

#[test]
fn hd_1280_by_720() {
    let s = render_default(5, (1280, 720), (640, 360)).unwrap();
    let p = Params {
        bottom_history: 1,
        ..params(31, 32)
    };
    check("1280x720 scene w31 b32", &s.front, &s.bottom, p);
}

fn flat(width: u32, height: u32, rgb: (u8, u8, u8)) -> Frame {
    Frame::new(
        width,
        height,
        vec![pack(rgb.0, rgb.1, rgb.2); (width * height) as usize],
    )
}

#[test]
fn black_white_saturated() {
    let black = flat(64, 48, (0, 0, 0));
    let white = flat(64, 48, (255, 255, 255));
    // Saturated primaries and secondaries in vertical bands.
    let colours = [
        (255, 0, 0),
        (0, 255, 0),
        (0, 0, 255),
        (255, 255, 0),
        (0, 255, 255),
        (255, 0, 255),
        (255, 255, 255),
        (0, 0, 0),
    ];
    let pixels = (0..64 * 48).map(|i| {
        let (r, g, b) = colours[(i % 64) / 8];
        pack(r, g, b)
    });
    let saturated = Frame::new(64, 48, pixels.collect());
    check("black on white w3 b10", &black, &white, params(3, 10));
    check("white on black w31 b2", &white, &black, params(31, 2));
    check(
        "saturated on black w3 b10",
        &saturated,
        &black,
        params(3, 10),
    );
    check(
        "saturated on itself w31 b32",
        &saturated,
        &saturated,
        params(31, 32),
    );
}
