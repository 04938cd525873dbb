//! Every backend equals the scalar reference, word for word: at every step
//! of every method's plan (traced, one submission a step), in the final
//! contents of every buffer after the real single-submission run (mask,
//! counts and features among them; by_hand.rs compares the unpacked
//! `Segmentation` of every backend), in every
//! bottom feature and in Ulrich's trapezoid reference. Seeded random
//! frames, odd sizes, the smallest and largest windows and bin counts,
//! black, white and saturated frames, and a 1920x1080 frame at the largest window and bins.
//! Each case is one test per backend (`support::per_backend!`:
//! `exactness::one_by_one::fast`, `...::gpu`); the HD, full-HD and
//! 641x359 cases are the heavy tier's (`--ignored`), the tier-1
//! `odd_sizes` case crosses the same tile bounds on smaller frames.

use crate::support::{
    assert_buffers_equal, assert_planes_equal, assert_segmentations_equal, assert_traces_equal,
    oracle, per_backend, random_frame, runs_the_steps, BackendKind,
};
use groundseg::engine::Output;
use groundseg::frame::pack;
use groundseg::methods::{PlanKey, Role};
use groundseg::scene::render_default;
use groundseg::{Engine, Family, FloorModel, Frame, Method, Params};

/// The window and the bins of the colour families and of ulrich-window.
fn params(window: u32, bins: u32) -> Params {
    let mut p = Params {
        window,
        bins,
        laws_window: window,
        ..Params::default()
    };
    p.ulrich.bins = bins;
    p
}

/// The oracle's reference from `bottom` (every bottom family) and the
/// trapezoid of `front`, with every candidate's bottom features and
/// trapezoid checked against it on the way.
fn references(
    case: &str,
    cpu: &mut Engine,
    others: &mut [Engine],
    front: &Frame,
    bottom: &Frame,
    params: &Params,
) -> FloorModel {
    let mut reference = FloorModel::new(params.bottom_history as usize);
    for family in Family::BOTTOM {
        let c = cpu.bottom_features(bottom, family).unwrap();
        for other in others.iter_mut() {
            let case = format!("{case} [{}]", other.backend_name());
            let g = other.bottom_features(bottom, family).unwrap();
            assert_eq!(c.features.len(), g.features.len());
            for (k, (a, b)) in c.features.iter().zip(&g.features).enumerate() {
                assert_eq!(
                    a,
                    b,
                    "{case}: bottom {} feature {k}: value distributions",
                    family.name()
                );
            }
            assert_eq!(
                (&c.whole_hist, c.gradient_sum, c.edge_pixels, &c.map_sums),
                (&g.whole_hist, g.gradient_sum, g.edge_pixels, &g.map_sums),
                "{case}: bottom {} summaries",
                family.name()
            );
        }
        reference.push(c);
    }
    // Ulrich's reference: the trapezoid of the front frame itself.
    let before = reference.clone();
    cpu.observe_front(&mut reference, front).unwrap();
    for other in others.iter_mut() {
        let mut theirs = before.clone();
        other.observe_front(&mut theirs, front).unwrap();
        assert_eq!(
            reference.trapezoids(),
            theirs.trapezoids(),
            "{case} [{}]: trapezoid histograms (bins {})",
            other.backend_name(),
            params.ulrich.bins
        );
    }
    reference
}

/// Runs every family's bottom features and every method's front plan on
/// the oracle once and on backend `kind`, and compares everything the
/// backend shares with it.
fn check_methods(
    kind: BackendKind,
    case: &str,
    front: &Frame,
    bottom: &Frame,
    params: Params,
    methods: &[Method],
) {
    let mut others: Vec<Engine> = crate::support::engine(kind, &params).into_iter().collect();
    let mut cpu = oracle(&params);
    let reference = references(case, &mut cpu, &mut others, front, bottom, &params);
    // The oracle's buffers and trace are made only for a backend that has
    // its own to compare (the fast path fuses the steps).
    let steps = others.iter().any(runs_the_steps);
    for &method in methods {
        // The counts-only run is the fast path's strip pass; the full one
        // its features pass.
        let outputs = [Output::COUNTS, Output::ALL];
        let segs: Vec<_> = outputs
            .iter()
            .map(|&o| cpu.segment(front, &reference, method, o).unwrap())
            .collect();
        let traced = steps.then(|| {
            // The real path, on the plan's fresh buffers, before any trace.
            let bc = cpu.all_buffers(front, &reference, method).unwrap();
            let tc = cpu.trace(front, &reference, method).unwrap();
            (bc, tc)
        });
        let plan = cpu
            .plan(front.width, front.height, Role::Front(method))
            .unwrap()
            .clone();
        if let Some((_, tc)) = &traced {
            // Every kernel of the plan ran and the trace saw each step.
            assert_eq!(tc.entries.len(), plan.steps.len());
        }
        for other in others.iter_mut() {
            let case = format!("{case} [{}] {method}", other.backend_name());
            // What every backend shares: the mask, the counts and every
            // feature plane, from the real single-submission path.
            for (&output, sc) in outputs.iter().zip(&segs) {
                let sg = other.segment(front, &reference, method, output).unwrap();
                assert_segmentations_equal(&format!("{case} {output:?}"), sc, &sg);
            }
            let Some((bc, tc)) = traced.as_ref().filter(|_| runs_the_steps(other)) else {
                continue;
            };
            let bg = other.all_buffers(front, &reference, method).unwrap();
            assert_buffers_equal(&case, &plan, bc, &bg);
            let tg = other.trace(front, &reference, method).unwrap();
            assert_traces_equal(&case, &plan, tc, &tg);
        }
    }
}

/// `check_methods` on every method of `support::methods_for`.
fn check(kind: BackendKind, case: &str, front: &Frame, bottom: &Frame, params: Params) {
    let methods = crate::support::methods_for(&params);
    check_methods(kind, case, front, bottom, params, &methods);
}

per_backend! { candidates
    fn one_by_one(kind) {
        let f = random_frame(1, 1, 1, 1);
        let b = random_frame(2, 1, 1, 1);
        check(kind, "1x1 w3 b2", &f, &b, params(3, 2));
        check(kind, "1x1 w31 b32", &f, &b, params(31, 32));
    }
}

per_backend! { candidates
    fn seven_by_five(kind) {
        let f = random_frame(3, 7, 5, 2);
        let b = random_frame(4, 5, 7, 2);
        check(kind, "7x5 w3 b10", &f, &b, params(3, 10));
        let p = Params {
            laws_remove_mean: false,
            laws_normalise: true,
            laws_maps: vec![1, 5, 9],
            ..params(31, 32)
        };
        check(kind, "7x5 w31 b32 laws raw normalised", &f, &b, p);
    }
}

per_backend! { candidates
    /// Odd sizes, cheaper than `odd_641_by_359` (a fifteenth of its
    /// pixels) and crossing the same bounds: odd sides over several
    /// 64-column by 32-row workgroup tiles (a partial tile at each edge)
    /// and 8-row Laws runs, every method, a scene at w15 b10 and a random
    /// frame at w3 b32.
    fn odd_sizes(kind) {
        let s = render_default(3, (161, 91), (160, 90)).unwrap();
        check(kind, "161x91 scene w15 b10", &s.front, &s.bottom, params(15, 10));
        let r = random_frame(5, 131, 67, 23);
        check(kind, "131x67 random w3 b32", &r, &s.bottom, params(3, 32));
    }
}

per_backend! { candidates
    #[ignore = "heavy: every method at 641x359 (minutes on lavapipe); tier 1 runs odd_sizes"]
    fn odd_641_by_359(kind) {
        let s = render_default(3, (641, 359), (320, 240)).unwrap();
        check(kind, "641x359 scene w15 b10", &s.front, &s.bottom, params(15, 10));
        let r = random_frame(5, 641, 359, 23);
        check(kind, "641x359 random w3 b32", &r, &s.bottom, params(3, 32));
    }
}

/// The methods the full-HD case runs: those whose sums grow with the
/// window and the bins.
const FULL_HD_METHODS: [&str; 4] = ["hsv-outlier", "laws-outlier", "rgb-distance", "ulrich"];

per_backend! { candidates
    #[ignore = "heavy: 1920x1080 at w31 b32 (minutes on lavapipe); tier 1 runs w31 b32 on small frames"]
    fn full_hd_at_the_largest_window_and_bins(kind) {
        // 1920x1080 at the largest window and bin count, on the methods whose
        // sums grow with them (docs/SPEC.md proves the overflow rules at
        // 4096x4096; tests/bands.rs runs 4096x2160).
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
        let methods: Vec<Method> = FULL_HD_METHODS
            .iter()
            .map(|m| Method::parse(m).unwrap())
            .collect();
        check_methods(kind, "1920x1080 scene w31 b32", &s.front, &s.bottom, p, &methods);
    }
}

per_backend! { candidates
    /// Every method but the four that `full_hd_at_the_largest_window_and_bins`
    /// runs at the same window, bins and history on a larger frame.
    #[ignore = "heavy: 1280x720 at w31 b32 (minutes on lavapipe); tier 1 runs w31 b32 on small frames"]
    fn hd_1280_by_720(kind) {
        let s = render_default(5, (1280, 720), (640, 360)).unwrap();
        let p = Params {
            bottom_history: 1,
            ..params(31, 32)
        };
        let methods: Vec<Method> = crate::support::methods_for(&p)
            .into_iter()
            .filter(|m| !FULL_HD_METHODS.contains(&m.name()))
            .collect();
        check_methods(kind, "1280x720 scene w31 b32", &s.front, &s.bottom, p, &methods);
    }
}

fn flat(width: u32, height: u32, rgb: (u8, u8, u8)) -> Frame {
    Frame::new(
        width,
        height,
        vec![pack(rgb.0, rgb.1, rgb.2); (width * height) as usize],
    )
}

per_backend! { candidates
    fn black_white_saturated(kind) {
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
        check(kind, "black on white w3 b10", &black, &white, params(3, 10));
        check(kind, "white on black w31 b2", &white, &black, params(31, 2));
        check(
            kind,
            "saturated on black w3 b10",
            &saturated,
            &black,
            params(3, 10),
        );
        check(
            kind,
            "saturated on itself w31 b32",
            &saturated,
            &saturated,
            params(31, 32),
        );
    }
}

/// Fences at the edges of their ranges: kept, all-open, empty, a single
/// value, and from the value past the largest reachable.
fn edge_fences(refdata: &mut [u32], fences: u32) {
    edge_fences_from(refdata, fences, 0);
}

/// `edge_fences` with fence i taking the rule of fence i + `shift`, so that
/// a plan of few fences meets every rule.
fn edge_fences_from(refdata: &mut [u32], fences: u32, shift: usize) {
    for i in 0..fences as usize {
        let (lo, hi) = (refdata[2 * i], refdata[2 * i + 1]);
        let [a, b] = match (i + shift) % 6 {
            1 => [0, u32::MAX],
            2 => [5, 4],
            3 => [lo, lo],
            4 => [hi.saturating_add(1), u32::MAX],
            5 => [0, 0],
            _ => [lo, hi],
        };
        refdata[2 * i] = a;
        refdata[2 * i + 1] = b;
    }
}

/// The cases of the fused colour tests: (width, height, block, window,
/// bins), random frames of odd sizes, the smallest and largest windows and
/// bin counts.
const COLOUR_CASES: [(u32, u32, u32, u32, u32); 6] = [
    (1, 1, 1, 3, 2),
    (37, 23, 1, 3, 2),
    (64, 48, 4, 15, 10),
    (101, 67, 7, 31, 32),
    (9, 130, 3, 15, 16),
    (5, 3, 1, 31, 8),
];

/// The methods with a fused colour pass (on the CPU) and a fused GPU list.
const FUSED_COLOUR_METHODS: [&str; 5] = [
    "hsv-outlier",
    "rgb-outlier",
    "hsv-distance",
    "rgb-distance",
    "ulrich-window",
];

/// Case k of `COLOUR_CASES`: its front and bottom frames and parameters.
fn colour_case(k: usize) -> (Frame, Frame, Params) {
    let (w, h, block, window, bins) = COLOUR_CASES[k];
    let front = random_frame(40 + k as u64, w, h, block);
    let bottom = random_frame(50 + k as u64, w.max(8), h.max(8), block.max(3));
    (front, bottom, params(window, bins))
}

/// A front plan of `method` with three sets of reference data: the bottom
/// frame's fences (and, for Ulrich's methods, its trapezoid), and the same
/// at the edges of their ranges, in two rotations of the edge rules.
fn fenced_plan(
    engine: &mut Engine,
    method: Method,
    bottom: &Frame,
    (w, h): (u32, u32),
) -> (groundseg::plan::Plan, [(&'static str, Vec<u32>); 3]) {
    let mut reference = FloorModel::new(3);
    engine
        .observe_bottom(&mut reference, bottom, method.families())
        .unwrap();
    if method.needs_trapezoid() {
        engine.observe_front(&mut reference, bottom).unwrap();
    }
    let plan = engine.plan(w, h, Role::Front(method)).unwrap().clone();
    let base = method
        .refdata(&reference, engine.params(), &plan.layout)
        .unwrap();
    let mut edges = base.clone();
    edge_fences(&mut edges, plan.layout.fences);
    let mut shifted = base.clone();
    edge_fences_from(&mut shifted, plan.layout.fences, 2);
    (
        plan,
        [
            ("bottom fences", base),
            ("edge fences", edges),
            ("edge fences, shifted", shifted),
        ],
    )
}

/// The fused colour pass, on its portable build and (where the CPU has it)
/// its SIMD build, in its strip pass and its features pass, against the
/// scalar reference run on the same reference data: random frames, odd
/// sizes, the smallest and largest windows and bin counts, fences as the
/// bottom frames give them and at the edges of their ranges.
#[test]
fn fused_colour_pass_portable_and_simd_equal_the_reference() {
    use groundseg::backend::fast::FastBackend;
    use groundseg::backend::scalar::ScalarBackend;
    use groundseg::backend::Backend;
    use groundseg::fused::colour::{self as fc, FeatureOut, Prepared, Workspace};
    use groundseg::fused::Fusion;
    for (k, &(w, h, _, window, bins)) in COLOUR_CASES.iter().enumerate() {
        let (front, bottom, params) = colour_case(k);
        let mut engine = oracle(&params);
        for name in FUSED_COLOUR_METHODS {
            let method = Method::parse(name).unwrap();
            let (plan, fences) = fenced_plan(&mut engine, method, &bottom, (w, h));
            let Some(Fusion::Colour(f)) = plan.fusion.clone() else {
                panic!("{name} has no fused form");
            };
            for (which, refdata) in &fences {
                let mut scalar = ScalarBackend::new();
                let mut read = vec![plan.count.unwrap(), plan.mask.unwrap()];
                read.extend(f.hists.iter().chain(&f.stats).chain(&f.distances));
                // Last, the channel plane (for ulrich-window, the blurred
                // frame's), which only the backends' runs give.
                read.push(plan.channels);
                scalar
                    .submit(0, &plan, &front.pixels, refdata, &read)
                    .unwrap();
                let want = scalar.collect().unwrap();
                // The fast backend's run of the plan: every buffer read.
                let mut fast = FastBackend::new();
                fast.submit(0, &plan, &front.pixels, refdata, &read)
                    .unwrap();
                let got_fast = fast.collect().unwrap();
                for (i, (a, b)) in want.iter().zip(&got_fast).enumerate() {
                    let what = &plan.buffers[read[i]].name;
                    assert_eq!(
                        a, b,
                        "{w}x{h} w{window} b{bins} {name} {which}: fast backend {what}"
                    );
                }
                let simd = Prepared::new(&f.spec, refdata);
                let builds = [
                    ("simd", simd),
                    ("portable", Prepared::new(&f.spec, refdata).portable()),
                ];
                for (build, p) in builds {
                    let case = format!("{w}x{h} w{window} b{bins} {name} {which} {build}");
                    let n = (w * h) as usize;
                    let (mut mask, mut counts) = (vec![0u8; n], vec![0u32; n]);
                    let mut ws = Workspace::default();
                    let max = f.max_outliers;
                    fc::run(
                        &p,
                        &front.pixels,
                        w as usize,
                        h as usize,
                        max,
                        &mut ws,
                        &mut mask,
                        Some(&mut counts),
                    );
                    assert_planes_equal(&format!("{case}: counts"), w, &want[0], &counts);
                    assert_eq!(groundseg::fused::pack_mask(&mask), want[1], "{case}: mask");
                    let bufs = |ids: &[usize]| -> Vec<_> {
                        ids.iter()
                            .map(|&b| fc::zeroed(plan.buffers[b].words))
                            .collect()
                    };
                    let (hs, ss, ds) = (bufs(&f.hists), bufs(&f.stats), bufs(&f.distances));
                    let out = FeatureOut {
                        hists: hs.iter().map(|b| b.as_slice()).collect(),
                        stats: ss.iter().map(|b| b.as_slice()).collect(),
                        distances: ds.iter().map(|b| b.as_slice()).collect(),
                    };
                    let (mut mask2, mut counts2) = (vec![0u8; n], vec![0u32; n]);
                    let tested = Some((mask2.as_mut_slice(), counts2.as_mut_slice(), max));
                    fc::features(
                        &p,
                        &front.pixels,
                        w as usize,
                        h as usize,
                        &mut ws,
                        out,
                        tested,
                    );
                    assert_eq!(counts2, counts, "{case}: features pass counts");
                    assert_eq!(mask2, mask, "{case}: features pass mask");
                    let got: Vec<Vec<u32>> = hs
                        .into_iter()
                        .chain(ss)
                        .chain(ds)
                        .map(fc::into_words)
                        .collect();
                    for (i, (a, b)) in want[2..].iter().zip(&got).enumerate() {
                        assert_eq!(
                            a,
                            b,
                            "{case}: feature buffer {}",
                            plan.buffers[read[2 + i]].name
                        );
                    }
                }
            }
        }
        // The bottom pass: the distributions it counts are the reference's.
        for family in [Family::Hsv, Family::Rgb] {
            let want = engine.bottom_features(&bottom, family).unwrap();
            let plan = engine
                .plan(bottom.width, bottom.height, Role::Bottom(family))
                .unwrap()
                .clone();
            let Some(Fusion::Colour(f)) = plan.fusion.clone() else {
                panic!("{} bottom plan has no fused form", family.name());
            };
            let builds = [
                ("simd", Prepared::new(&f.spec, &[])),
                ("portable", Prepared::new(&f.spec, &[]).portable()),
            ];
            for (build, p) in builds {
                let case = format!("{w}x{h} w{window} b{bins} {} bottom {build}", family.name());
                let (bw, bh) = (bottom.width as usize, bottom.height as usize);
                let d = fc::distributions(&p, &bottom.pixels, bw, bh, &mut Workspace::default());
                assert_eq!(d.whole, want.whole_hist, "{case}: whole-frame bins");
                assert_eq!(d.features.len(), want.features.len(), "{case}: features");
                for (k, (dense, hist)) in d.features.iter().zip(&want.features).enumerate() {
                    let got = groundseg::floor::ValueHist::from_dense(dense);
                    assert_eq!(&got, hist, "{case}: feature {k}'s distribution");
                }
            }
        }
    }
}

/// The methods whose plans have a fused GPU list (`Plan::mask_steps`).
const FUSED_GPU_METHODS: [&str; 7] = [
    "hsv-outlier",
    "rgb-outlier",
    "hsv-distance",
    "rgb-distance",
    "ulrich-window",
    "laws-outlier",
    "laws-distance",
];

/// The shorter list a GPU runs for count-and-mask runs (`Plan::mask_steps`:
/// the fused `colour_outliers` kernels of a colour plan, the fused
/// `laws_outliers` of a Laws plan), on the kernels' CPU twins, writes the
/// count and the mask the full list writes: random frames, odd sizes, the
/// smallest and largest windows and bin counts (the Laws energy window
/// takes the case's window, its maps raw and normalised to L5L5), fences from the bottom frames and at the edges of their ranges.
/// (The GPU's own run of it is held to the reference by every case above.)
#[test]
fn fused_gpu_list_on_the_twins_equals_the_full_plan() {
    use groundseg::backend::scalar::run_step;
    for (k, &(w, h, _, window, bins)) in COLOUR_CASES.iter().enumerate() {
        for normalise in [false, true] {
            let (front, bottom, mut params) = colour_case(k);
            params.laws_normalise = normalise;
            let mut engine = oracle(&params);
            for name in FUSED_GPU_METHODS {
                if normalise && !name.starts_with("laws") {
                    continue; // the colour methods ignore the Laws parameters
                }
                let method = Method::parse(name).unwrap();
                let (plan, fences) = fenced_plan(&mut engine, method, &bottom, (w, h));
                let short = plan
                    .mask_steps
                    .clone()
                    .expect("the plan has a fused GPU list");
                for (which, refdata) in &fences {
                    let run = |steps: &[groundseg::plan::Step]| {
                        let mut buffers: Vec<Vec<u32>> =
                            plan.buffers.iter().map(|b| vec![0; b.words]).collect();
                        for (id, data) in &plan.statics {
                            buffers[*id] = data.clone();
                        }
                        buffers[plan.rgb] = front.pixels.clone();
                        buffers[plan.refdata] = refdata.clone();
                        for step in steps {
                            run_step(step, &mut buffers);
                        }
                        let (c, m) = (plan.count.unwrap(), plan.mask.unwrap());
                        (buffers[c].clone(), buffers[m].clone())
                    };
                    let case = format!(
                        "{w}x{h} w{window} b{bins} normalise {} {name} {which}",
                        params.laws_normalise
                    );
                    let (want_counts, want_mask) = run(&plan.steps);
                    let (counts, mask) = run(&short);
                    assert_planes_equal(&format!("{case}: counts"), w, &want_counts, &counts);
                    assert_eq!(mask, want_mask, "{case}: mask");
                }
            }
        }
    }
}

/// The methods the multi-frame tests (batches, streams) run, each with
/// the reference of `bottom` made on the engine under test.
fn multi_frame_cases(engine: &mut Engine, bottom: &Frame) -> Vec<(Method, FloorModel)> {
    ["hsv-outlier", "laws-outlier", "learned"]
        .iter()
        .map(|name| {
            let method = Method::parse(name).unwrap();
            let mut reference = FloorModel::new(3);
            engine
                .observe_bottom(&mut reference, bottom, method.families())
                .unwrap();
            (method, reference)
        })
        .collect()
}

per_backend! { every
    /// A batch (`Engine::segment_batch`: on a GPU, every frame in one
    /// submission) segments each frame as `segment` does one by one, on every
    /// backend, for the fused count-and-mask runs and the full ones; frames of
    /// two sizes in one batch are refused with an error.
    fn a_batch_equals_its_frames_one_by_one(kind) {
        let (w, h) = (67, 45);
        let frames: Vec<Frame> = (0..3).map(|k| random_frame(80 + k, w, h, 3)).collect();
        let bottom = random_frame(90, w, h, 5);
        let Some(mut engine) = crate::support::engine(kind, &Params::default()) else {
            return;
        };
        let name = engine.backend_name();
        for (method, reference) in multi_frame_cases(&mut engine, &bottom) {
            for output in [Output::MASK, Output::COUNTS, Output::ALL] {
                let case = format!("[{name}] {method} {output:?}");
                let group: Vec<&Frame> = frames.iter().collect();
                // Twice: the second batch reuses the first one's buffers.
                engine
                    .segment_batch(&group, &reference, method, output)
                    .unwrap();
                let batch = engine
                    .segment_batch(&group, &reference, method, output)
                    .unwrap();
                assert_eq!(batch.len(), frames.len(), "{case}: results");
                for (k, (b, f)) in batch.iter().zip(&frames).enumerate() {
                    let one = engine.segment(f, &reference, method, output).unwrap();
                    assert_segmentations_equal(&format!("{case} frame {k}"), &one, b);
                }
            }
        }
        let odd = random_frame(91, w + 1, h, 3);
        let err = engine
            .segment_batch(
                &[&frames[0], &odd],
                &FloorModel::new(3),
                Method::parse("hsv-outlier").unwrap(),
                Output::MASK,
            )
            .unwrap_err();
        assert!(
            err.to_string().contains("share one size"),
            "[{name}]: {err}"
        );
    }
}

per_backend! { every
    fn a_stream_with_runs_in_flight_equals_its_frames_one_by_one(kind) {
        // On a GPU two runs are in flight (frame N+1 uploaded and queued
        // behind frame N, read back into its own slot); the CPU backends hold
        // one. Either way the masks come back in order, each its frame's own.
        let (w, h) = (67, 45);
        let frames: Vec<Frame> = (0..5).map(|k| random_frame(70 + k, w, h, 3)).collect();
        let bottom = random_frame(79, w, h, 5);
        let Some(mut engine) = crate::support::engine(kind, &Params::default()) else {
            return;
        };
        let name = engine.backend_name();
        for (method, reference) in multi_frame_cases(&mut engine, &bottom) {
            for output in [Output::MASK, Output::COUNTS, Output::ALL] {
                let case = format!("[{name}] {method} {output:?}");
                let group: Vec<&Frame> = frames.iter().collect();
                let stream = engine
                    .segment_stream(&group, &reference, method, output)
                    .unwrap();
                assert_eq!(stream.len(), frames.len(), "{case}: results");
                for (k, (s, f)) in stream.iter().zip(&frames).enumerate() {
                    let one = engine.segment(f, &reference, method, output).unwrap();
                    assert_segmentations_equal(&format!("{case} frame {k}"), &one, s);
                }
            }
            // One run more than the backend holds is refused, and so is a
            // run behind another that would need a plan not yet made.
            let depth = engine.depth();
            let mut queued = Vec::new();
            for f in frames.iter().take(depth) {
                queued.push(
                    engine
                        .submit_next(f, &reference, method, Output::MASK)
                        .unwrap(),
                );
            }
            let err = engine
                .submit_next(&frames[0], &reference, method, Output::MASK)
                .unwrap_err()
                .to_string();
            assert!(err.contains("in flight"), "[{name}]: {err}");
            for s in queued {
                engine.collect(s).unwrap();
            }
            if depth > 1 {
                // A later run collected first is its own frame's, and
                // drops the one before it, whose token is then refused.
                let a = engine
                    .submit_next(&frames[0], &reference, method, Output::MASK)
                    .unwrap();
                let b = engine
                    .submit_next(&frames[1], &reference, method, Output::MASK)
                    .unwrap();
                let got = engine.collect(b).unwrap();
                let err = engine.collect(a).unwrap_err().to_string();
                assert!(err.contains("dropped already"), "[{name}]: {err}");
                let want = engine
                    .segment(&frames[1], &reference, method, Output::MASK)
                    .unwrap();
                assert_eq!(got.mask, want.mask, "[{name}]: the later run's own mask");
                let first = engine
                    .submit_next(&frames[0], &reference, method, Output::MASK)
                    .unwrap();
                let odd = random_frame(78, w + 3, h, 3);
                let err = engine
                    .submit_next(&odd, &reference, method, Output::MASK)
                    .unwrap_err()
                    .to_string();
                assert!(err.contains("plan already made"), "[{name}]: {err}");
                engine.collect(first).unwrap();
            }
        }
    }
}

per_backend! { every
    fn a_stream_of_frames_in_row_bands_equals_its_frames_one_by_one(kind) {
        // A banded frame runs whole at `submit`, so a stream of them on a GPU
        // waits for each before the next.
        let params = Params::default();
        let (w, h) = (67, 45);
        let frames: Vec<Frame> = (0..3).map(|k| random_frame(60 + k, w, h, 3)).collect();
        let bottom = random_frame(69, w, h, 5);
        let method = Method::parse("hsv-outlier").unwrap();
        let mut cpu = oracle(&params);
        let mut reference = FloorModel::new(3);
        cpu.observe_bottom(&mut reference, &bottom, method.families())
            .unwrap();
        let alone: Vec<_> = frames
            .iter()
            .map(|f| cpu.segment(f, &reference, method, Output::COUNTS).unwrap())
            .collect();
        let key = PlanKey {
            width: w,
            height: 20,
            role: Role::Front(method),
        };
        let plan = groundseg::methods::build_plan(key, &params).unwrap();
        let limit = plan
            .buffers
            .iter()
            .map(|b| 4 * b.words as u64)
            .max()
            .unwrap();
        let Some(engine) = crate::support::engine(kind, &params) else {
            return;
        };
        let mut engine = engine.with_buffer_limit(limit);
        let name = engine.backend_name();
        assert!(engine
            .band_rows(w, h, Role::Front(method))
            .unwrap()
            .is_some());
        let group: Vec<&Frame> = frames.iter().collect();
        let stream = engine
            .segment_stream(&group, &reference, method, Output::COUNTS)
            .unwrap();
        assert_eq!(stream.len(), frames.len());
        for (k, (s, a)) in stream.iter().zip(&alone).enumerate() {
            assert_segmentations_equal(&format!("[{name}] banded stream frame {k}"), a, s);
        }
    }
}
