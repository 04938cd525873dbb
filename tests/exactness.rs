//! The GPU equals the CPU reference, word for word, at every step of every
//! method's plan and in every bottom feature: seeded random frames, odd
//! sizes, the smallest and largest windows and bin counts, black, white and
//! saturated frames.

use crate::support::{assert_planes_equal, assert_traces_equal, gpu_engine, random_frame};
use groundseg::backend::Trace;
use groundseg::frame::pack;
use groundseg::method::Family;
use groundseg::plan::{self, Role};
use groundseg::scene::render_default;
use groundseg::{Engine, Frame, Method, Params, Reference};

fn params(window: u32, bins: u32) -> Params {
    Params {
        window,
        bins,
        ..Params::default()
    }
}

/// Runs every family's bottom features and every method's front plan on
/// both backends and compares everything.
fn check(case: &str, front: &Frame, bottom: &Frame, params: Params) {
    let Some(mut gpu) = gpu_engine(params.clone()) else {
        return;
    };
    let mut cpu = Engine::cpu(params.clone()).unwrap();
    let mut reference = Reference::new(params.bottom_history as usize);
    for family in Family::BOTTOM {
        let c = cpu.bottom_features(bottom, family).unwrap();
        let g = gpu.bottom_features(bottom, family).unwrap();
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
            (
                c.whole_hist.clone(),
                c.gradient_sum,
                c.edge_pixels,
                c.map_sums.clone()
            ),
            (
                g.whole_hist.clone(),
                g.gradient_sum,
                g.edge_pixels,
                g.map_sums.clone()
            ),
            "{case}: bottom {} summaries",
            family.name()
        );
        reference.push(c);
    }
    // Ulrich's reference: the trapezoid of the front frame itself.
    let mut gpu_reference = reference.clone();
    cpu.observe_front(&mut reference, front).unwrap();
    gpu.observe_front(&mut gpu_reference, front).unwrap();
    let u = &params.ulrich;
    let cpu_ref = reference
        .refdata(
            Method::parse("ulrich").unwrap(),
            &params,
            &plan::ref_layout(Role::Front(Method::parse("ulrich").unwrap()), &params),
            9,
        )
        .unwrap();
    let gpu_ref = gpu_reference
        .refdata(
            Method::parse("ulrich").unwrap(),
            &params,
            &plan::ref_layout(Role::Front(Method::parse("ulrich").unwrap()), &params),
            9,
        )
        .unwrap();
    assert_eq!(
        cpu_ref, gpu_ref,
        "{case}: trapezoid histograms (bins {})",
        u.bins
    );
    for method in Method::all() {
        let (mut tc, mut tg) = (Trace::default(), Trace::default());
        let sc = cpu
            .segment(front, &reference, method, false, Some(&mut tc))
            .unwrap();
        let sg = gpu
            .segment(front, &reference, method, false, Some(&mut tg))
            .unwrap();
        let plan = plan::build(front.width, front.height, Role::Front(method), &params).unwrap();
        assert_traces_equal(&format!("{case} {method}"), &plan, &tc, &tg);
        assert_eq!(sc.mask, sg.mask, "{case} {method}: masks");
        // Every kernel of the plan ran and the trace saw each step.
        assert_eq!(tc.entries.len(), plan.steps.len());
    }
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
