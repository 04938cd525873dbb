//! The session's per-sequence policy and the engine's two-step run, on
//! every backend of the harness, one test per backend: skipped until the reference exists, the
//! reference follows every new bottom frame (its data is cached only while
//! the reference is unchanged), Ulrich's trapezoid is seeded by the first
//! front frame, capture times travel to the result, and a backend driven
//! out of order says so instead of answering.

use crate::support::per_backend;
use groundseg::frame::pack;
use groundseg::{Error, Frame, FrontOutcome, Method, Output, Params, Session};
use std::time::Instant;

fn flat(w: u32, h: u32, rgb: u32) -> Frame {
    Frame::new(w, h, vec![rgb; (w * h) as usize])
}

fn params() -> Params {
    Params {
        window: 3,
        bottom_history: 1,
        ..Params::default()
    }
}

fn floor_fraction(outcome: FrontOutcome) -> f64 {
    let FrontOutcome::Segmented(r) = outcome else {
        panic!("not segmented: {outcome:?}");
    };
    let m = &r[0].segmentation.mask;
    m.iter().filter(|&&v| v == 255).count() as f64 / m.len() as f64
}

per_backend! { every
    fn the_reference_follows_every_bottom_frame(kind) {
        let grey = flat(12, 9, pack(128, 128, 128));
        let blue = flat(12, 9, pack(20, 40, 220));
        let method = Method::parse("hsv-outlier").unwrap();
        if let Some(engine) = crate::support::engine(kind, &params()) {
            let name = engine.backend_name();
            let mut s = Session::new(engine, &[method]);
            match s.front(&grey, Output::MASK).unwrap() {
                FrontOutcome::Skipped(why) => assert!(why.contains("no bottom frame"), "{why}"),
                other => panic!("{name}: segmented without a reference: {other:?}"),
            }
            s.observe_bottom(&blue).unwrap();
            assert_eq!(
                floor_fraction(s.front(&grey, Output::MASK).unwrap()),
                0.0,
                "{name}"
            );
            // A new bottom frame (history 1) replaces the reference: the cached
            // reference data must not survive it.
            s.observe_bottom(&grey).unwrap();
            assert_eq!(
                floor_fraction(s.front(&grey, Output::MASK).unwrap()),
                1.0,
                "{name}"
            );
            s.start_sequence();
            assert!(matches!(
                s.front(&grey, Output::MASK).unwrap(),
                FrontOutcome::Skipped(_)
            ));
        }
    }
}

per_backend! { every
    fn ulrich_is_seeded_by_the_first_front_frame(kind) {
        let grey = flat(16, 12, pack(128, 128, 128));
        if let Some(engine) = crate::support::engine(kind, &params()) {
            let mut s = Session::new(engine, &[Method::parse("ulrich").unwrap()]);
            assert!(s.families().is_empty());
            // No bottom frame needed; the frame's own trapezoid is the reference.
            assert_eq!(floor_fraction(s.front(&grey, Output::MASK).unwrap()), 1.0);
            assert_eq!(s.reference().front_len(), 2, "seeded, then the frame joins");
        }
    }
}

per_backend! { every
    fn submit_and_collect_are_two_steps_and_carry_the_capture_time(kind) {
        let grey = flat(10, 6, pack(128, 128, 128));
        let method = Method::parse("edges-outlier").unwrap();
        if let Some(engine) = crate::support::engine(kind, &params()) {
            let name = engine.backend_name();
            let mut s = Session::new(engine, &[method]);
            s.observe_bottom(&grey).unwrap();
            let reference = s.reference().clone();
            let t = Instant::now();
            let frame = grey.clone().captured_at(t);
            let e = s.engine_mut();
            let pending = e.submit(&frame, &reference, method, Output::MASK).unwrap();
            // Nothing touches the plans until the run is collected: a second
            // run, a bottom frame, a plan lookup are refused.
            let again = e.submit(&frame, &reference, method, Output::MASK);
            assert!(matches!(again, Err(Error::Backend(_))), "{name}");
            let mut r2 = reference.clone();
            let b = e.observe_bottom(&mut r2, &grey, method.families());
            assert!(matches!(b, Err(Error::Backend(_))), "{name}");
            let p = e.plan(1920, 1080, groundseg::methods::Role::Front(method));
            assert!(matches!(p, Err(Error::Backend(_))), "{name}");
            let seg = e.collect(pending).unwrap();
            assert_eq!(seg.captured, Some(t), "{name}");
            assert!(
                seg.outliers.is_empty() && seg.features.is_empty(),
                "{name}: read only the mask"
            );
            let seg = e
                .segment(&frame, &reference, method, Output::COUNTS)
                .unwrap();
            assert_eq!(seg.outliers.len(), 60, "{name}");
        }
    }
}
