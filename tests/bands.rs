//! Row bands (docs/SPEC.md, "Row bands"): a frame whose plan has a buffer
//! larger than a backend holds runs in bands of whole rows with context on
//! either side, and gives what the whole frame gives, word for word: every
//! row-local method and bottom family on every backend, against the
//! oracle run whole (the learned methods' row position included); the
//! network, not row-local, refused by name; one test per backend
//! (`bands::front_frames_in_row_bands_equal_the_frame_whole::gpu`). The
//! heavy tier (`--ignored`) adds a 4096x2160 frame on the GPU, over
//! lavapipe's 128 MiB binding limit, and a 4096x4096 frame on the oracle.

use crate::support::{
    assert_segmentations_equal, gpu_engine, oracle, per_backend, random_frame, BackendKind,
};
use groundseg::engine::{Output, WHOLE_PLAN_BYTES};
use groundseg::methods::{build_plan, PlanKey, Role};
use groundseg::{Engine, Family, FloorModel, Frame, Method, Params};

/// The largest buffer of a role's plan at a size, in bytes.
fn largest(width: u32, height: u32, role: Role, params: &Params) -> u64 {
    sizes(width, height, role, params).0
}

/// The largest buffer and all the buffers of a role's plan, in bytes.
fn sizes(width: u32, height: u32, role: Role, params: &Params) -> (u64, u64) {
    let key = PlanKey {
        width,
        height,
        role,
    };
    let plan = build_plan(key, params).unwrap();
    let most = plan.buffers.iter().map(|b| 4 * b.words as u64).max();
    (most.unwrap(), plan.bytes())
}

/// Backend `kind` holding at most `limit` bytes in one buffer (None only
/// for a GPU skipped under ALLOW_NO_GPU=1).
fn limited(kind: BackendKind, params: &Params, limit: u64) -> Option<Engine> {
    crate::support::engine(kind, params).map(|e| e.with_buffer_limit(limit))
}

const BAND: u32 = 90;

/// The frame and bottom frame of the band cases: tall, so that a band of
/// `BAND` rows leaves several bands.
fn frames() -> (Frame, Frame) {
    (random_frame(31, 75, 301, 5), random_frame(32, 64, 250, 7))
}

fn band_params() -> Vec<Params> {
    vec![
        Params::default(),
        Params {
            window: 31,
            bins: 32,
            laws_window: 31,
            laws_mean_window: 31,
            ..Params::default()
        },
    ]
}

per_backend! { every
    fn bottom_frames_in_row_bands_equal_the_frame_whole(kind) {
        let (front, bottom) = frames();
        for params in band_params() {
            let mut whole = oracle(&params);
            for family in Family::BOTTOM {
                let role = Role::Bottom(family);
                let limit = largest(bottom.width, BAND, role, &params);
                let expected = whole.bottom_features(&bottom, family).unwrap();
                if let Some(mut e) = limited(kind, &params, limit) {
                    let case = format!(
                        "{} bottom {} w{}",
                        e.backend_name(),
                        family.name(),
                        params.window
                    );
                    let rows = e.band_rows(bottom.width, bottom.height, role).unwrap();
                    assert!(
                        rows.is_some_and(|r| r < bottom.height),
                        "{case}: runs in bands"
                    );
                    let got = e.bottom_features(&bottom, family).unwrap();
                    assert_eq!(expected.features, got.features, "{case}: distributions");
                    assert_eq!(
                        (
                            &expected.whole_hist,
                            expected.gradient_sum,
                            expected.edge_pixels,
                            &expected.map_sums
                        ),
                        (
                            &got.whole_hist,
                            got.gradient_sum,
                            got.edge_pixels,
                            &got.map_sums
                        ),
                        "{case}: summaries"
                    );
                }
            }
            // Ulrich's trapezoid, from the blurred channel plane in bands.
            let role = Role::Bottom(Family::Ulrich);
            let limit = largest(front.width, BAND, role, &params);
            let mut expected = FloorModel::new(3);
            whole.observe_front(&mut expected, &front).unwrap();
            if let Some(mut e) = limited(kind, &params, limit) {
                assert!(e
                    .band_rows(front.width, front.height, role)
                    .unwrap()
                    .is_some());
                let mut got = FloorModel::new(3);
                e.observe_front(&mut got, &front).unwrap();
                assert_eq!(
                    expected.trapezoids(),
                    got.trapezoids(),
                    "{}",
                    e.backend_name()
                );
            }
        }
    }
}

per_backend! { every
    fn front_frames_in_row_bands_equal_the_frame_whole(kind) {
        let (front, bottom) = frames();
        for params in band_params() {
            let mut whole = oracle(&params);
            let mut reference = FloorModel::new(params.bottom_history as usize);
            whole
                .observe_bottom(&mut reference, &bottom, &Family::BOTTOM)
                .unwrap();
            whole.observe_front(&mut reference, &front).unwrap();
            // Every method, the learned ones with random trees on position
            // features among them, except the networks (not row-local:
            // refused below).
            for method in crate::support::methods_for(&params) {
                if method.name().starts_with("cnn") {
                    continue;
                }
                let role = Role::Front(method);
                let limit = largest(front.width, BAND, role, &params);
                let expected = whole
                    .segment(&front, &reference, method, Output::ALL)
                    .unwrap();
                if let Some(mut e) = limited(kind, &params, limit) {
                    let case = format!("{} {method} w{}", e.backend_name(), params.window);
                    let rows = e.band_rows(front.width, front.height, role).unwrap();
                    assert!(
                        rows.is_some_and(|r| r < front.height),
                        "{case}: runs in bands"
                    );
                    for output in [Output::MASK, Output::COUNTS, Output::ALL] {
                        let got = e.segment(&front, &reference, method, output).unwrap();
                        let mut want = expected.clone();
                        if !output.counts {
                            want.outliers.clear();
                        }
                        if !output.features {
                            want.features.clear();
                        }
                        assert_segmentations_equal(&format!("{case} {output:?}"), &want, &got);
                    }
                    // A batch of banded frames is the frames one by one.
                    let other = random_frame(33, front.width, front.height, 3);
                    let alone = whole
                        .segment(&other, &reference, method, Output::ALL)
                        .unwrap();
                    let batch = e
                        .segment_batch(&[&front, &other], &reference, method, Output::ALL)
                        .unwrap();
                    assert_eq!(batch.len(), 2);
                    assert_segmentations_equal(&format!("{case} batch 0"), &expected, &batch[0]);
                    assert_segmentations_equal(&format!("{case} batch 1"), &alone, &batch[1]);
                }
            }
        }
    }
}

#[test]
fn plans_that_are_not_row_local_are_refused_by_name_when_too_large() {
    let params = Params::default();
    let (front, bottom) = frames();
    let mut whole = oracle(&params);
    let mut reference = FloorModel::new(params.bottom_history as usize);
    whole
        .observe_bottom(&mut reference, &bottom, &Family::BOTTOM)
        .unwrap();
    for (name, why) in [("cnn", "grid of cells")] {
        let method = Method::parse(name).unwrap();
        let limit = largest(front.width, BAND, Role::Front(method), &params);
        let mut e = oracle(&params).with_buffer_limit(limit);
        let err = e
            .segment(&front, &reference, method, Output::MASK)
            .unwrap_err()
            .to_string();
        for needle in ["75x301", "row bands", why, "bytes"] {
            assert!(err.contains(needle), "{name}: {err}");
        }
        // Where the buffers fit, it runs whole as ever.
        let mut e = oracle(&params).with_buffer_limit(u64::MAX);
        assert!(e.segment(&front, &reference, method, Output::MASK).is_ok());
    }
}

/// The mask and counts of `method` on `front` against `bottom`'s
/// reference, on the fast path run whole.
fn fast_whole(
    front: &Frame,
    bottom: &Frame,
    method: Method,
    params: &Params,
) -> (FloorModel, groundseg::Segmentation) {
    let mut fast = Engine::fast(params.clone()).unwrap();
    let role = Role::Front(method);
    assert_eq!(
        fast.band_rows(front.width, front.height, role).unwrap(),
        None
    );
    let mut reference = FloorModel::new(params.bottom_history as usize);
    fast.observe_bottom(&mut reference, bottom, method.families())
        .unwrap();
    let seg = fast
        .segment(front, &reference, method, Output::COUNTS)
        .unwrap();
    (reference, seg)
}

#[test]
#[ignore = "heavy: a 4096x4096 frame on the scalar reference (about 55 s, 2 cores); the band cases above cover bands on every backend"]
fn a_4096_by_4096_frame_in_bands_on_the_oracle_equals_the_fast_path() {
    // The largest frame the engine takes, on the oracle in bands of 64 MiB
    // buffers (its memory bounded by them), against the fused pass whole.
    let params = Params::default();
    let front = random_frame(43, 4096, 4096, 11);
    let bottom = random_frame(44, 640, 360, 9);
    let method = Method::parse("hsv-outlier").unwrap();
    let role = Role::Front(method);
    let (reference, expected) = fast_whole(&front, &bottom, method, &params);
    let mut cpu = oracle(&params).with_buffer_limit(64 << 20);
    let rows = cpu.band_rows(front.width, front.height, role).unwrap();
    assert!(rows.is_some_and(|r| r < 4096), "{rows:?}");
    let got = cpu
        .segment(&front, &reference, method, Output::COUNTS)
        .unwrap();
    assert_segmentations_equal("4096x4096 reference in bands", &expected, &got);
    // What needs the whole frame's plan says why it cannot have it.
    let err = cpu
        .trace(&front, &reference, method)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("row bands") && err.contains("4096x4096"),
        "{err}"
    );
    // With no limit at all, the oracle still runs a plan of gigabytes in
    // bands (its memory bounded); the fused pass allocates no plan buffer.
    let (_, all) = sizes(front.width, front.height, role, &params);
    assert!(all > WHOLE_PLAN_BYTES);
    let mut plain = oracle(&params);
    assert!(plain
        .band_rows(front.width, front.height, role)
        .unwrap()
        .is_some());
    // New parameters keep the engine's limit.
    let mut cpu = cpu.with_params(params.clone()).unwrap();
    assert_eq!(cpu.buffer_limit(), Some(64 << 20));
    assert_eq!(
        cpu.band_rows(front.width, front.height, role).unwrap(),
        rows
    );
}

#[test]
#[ignore = "heavy: a 4096x2160 frame over lavapipe's binding limit (about 50 s, 2 cores); the band cases above cover bands on every backend"]
fn a_4096_by_2160_frame_on_the_gpu_equals_the_fast_path() {
    let params = Params::default();
    let Some(mut gpu) = gpu_engine(params.clone()) else {
        return;
    };
    let front = random_frame(41, 4096, 2160, 9);
    let bottom = random_frame(42, 320, 240, 9);
    // hsv-outlier's count-and-mask run is the fused list; laws-outlier's
    // the whole plan of a band.
    for name in ["hsv-outlier", "laws-outlier"] {
        let method = Method::parse(name).unwrap();
        let role = Role::Front(method);
        let (reference, expected) = fast_whole(&front, &bottom, method, &params);
        let rows = gpu.band_rows(front.width, front.height, role).unwrap();
        let limit = gpu.buffer_limit().expect("a GPU has a binding limit");
        let (most, all) = sizes(front.width, front.height, role, &params);
        assert_eq!(
            rows.is_some(),
            most > limit || all > WHOLE_PLAN_BYTES,
            "{name}: bands where a buffer is over the limit or the plan over the budget"
        );
        println!(
            "{name} 4096x2160 on {}: limit {limit} bytes, bands of {rows:?} rows",
            gpu.backend_name()
        );
        let got = gpu
            .segment(&front, &reference, method, Output::COUNTS)
            .unwrap();
        assert_segmentations_equal(&format!("4096x2160 gpu {name}"), &expected, &got);
    }
}
