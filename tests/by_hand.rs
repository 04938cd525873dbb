//! Values worked out by hand on tiny images, checked on every backend of
//! the harness (the scalar reference and each candidate), one test per
//! backend (`by_hand::bin_boundaries::gpu`). Together with the
//! exactness tests, a change of any constant in a kernel, on either side,
//! fails a test.

use crate::support::{oracle, per_backend, BackendKind};
use groundseg::frame::pack;
use groundseg::twin::{colour, laws_combine, laws_filter, sobel};
use groundseg::{Frame, FrontOutcome, Method, Output, Params, Session};

fn grey_frame(width: u32, values: &[u8]) -> Frame {
    Frame::new(
        width,
        values.len() as u32 / width,
        values.iter().map(|&v| pack(v, v, v)).collect(),
    )
}

fn feature<'a>(seg: &'a groundseg::Segmentation, name: &str) -> &'a [u32] {
    &seg.features
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no feature `{name}`"))
        .1
}

/// The segmentation with every feature, on the scalar reference and on
/// backend `kind`; the two must agree exactly, and `kind`'s result (the
/// reference's where a GPU is skipped) is returned for the hand-worked checks.
fn inspect(
    kind: BackendKind,
    front: &Frame,
    bottom: &Frame,
    method: &str,
    params: Params,
) -> groundseg::Segmentation {
    let method = Method::parse(method).unwrap();
    let mut results = Vec::new();
    let mut engines = vec![oracle(&params)];
    if kind != BackendKind::Reference {
        engines.extend(crate::support::engine(kind, &params));
    }
    for engine in engines {
        let name = engine.backend_name();
        let mut session = Session::new(engine, &[method]);
        session.observe_bottom(bottom).unwrap();
        let FrontOutcome::Segmented(mut r) = session.front(front, Output::ALL).unwrap() else {
            panic!("{method} on {name}: not segmented");
        };
        results.push((name, r.remove(0).segmentation));
    }
    let (_, first) = &results[0];
    for (name, seg) in &results[1..] {
        assert_eq!(first.features, seg.features, "{method}: features on {name}");
        assert_eq!(first.mask, seg.mask, "{method}: mask on {name}");
    }
    results.pop().expect("the reference ran").1
}

/// The 3x3 image of the worked example in docs/SPEC.md.
const IMAGE: [u8; 9] = [10, 200, 30, 140, 50, 250, 0, 128, 127];

/// hsv-outlier's features of the worked example, at window 3 and 2 bins.
fn hsv_3x3(kind: BackendKind) -> groundseg::Segmentation {
    let f = grey_frame(3, &IMAGE);
    let params = Params {
        window: 3,
        bins: 2,
        ..Params::default()
    };
    inspect(kind, &f, &f, "hsv-outlier", params)
}

per_backend! { every
    fn window_histogram_3x3(kind) {
        let seg = hsv_3x3(kind);
        // Centre: the whole image; values below 128 in bin 0.
        assert_eq!(feature(&seg, "V bin 0")[4], 5);
        assert_eq!(feature(&seg, "V bin 1")[4], 4);
        // Corner (0,0), replicate border: (0,0) x4, (1,0) x2, (0,1) x2, (1,1) x1.
        assert_eq!(feature(&seg, "V bin 0")[0], 5); // 10 x4, 50 x1
        // 200 x2, 140 x2.
        assert_eq!(feature(&seg, "V bin 1")[0], 4);
        // Corner (2,2): 127 x4, 128 x2, 250 x2, 50 x1.
        assert_eq!(feature(&seg, "V bin 0")[8], 5);
        assert_eq!(feature(&seg, "V bin 1")[8], 4);
        // Grey pixels: H and S are 0 everywhere, all nine in bin 0.
        assert!(feature(&seg, "H bin 0").iter().all(|&c| c == 9));
        assert!(feature(&seg, "S bin 1").iter().all(|&c| c == 0));
    }
}

per_backend! { every
    fn window_statistics_3x3(kind) {
        let seg = hsv_3x3(kind);
        // Sum 935: mean16 = floor(16 * 935 / 9) = 1662.
        assert_eq!(feature(&seg, "V mean")[4], 1662);
        // Sum of squares 158113, m = 103: centred = 158113 + 9*103^2 - 2*103*935 = 60984,
        // std16 = isqrt(floor(256 * 60984 / 9)) = isqrt(1734656) = 1317.
        assert_eq!(feature(&seg, "V std")[4], 1317);
        // Counts (5, 4): (T[9] - T[5] - T[4]) / 9 = (1869698 - 760849 - 524288) / 9 = 64951.
        assert_eq!(feature(&seg, "V entropy")[4], 64951);
        // Corner (0,0): sum 40 + 400 + 280 + 50 = 770 -> mean16 1368.
        assert_eq!(feature(&seg, "V mean")[0], 1368);
        // A uniform window has no spread and no entropy.
        assert_eq!(feature(&seg, "H std")[4], 0);
        assert_eq!(feature(&seg, "H entropy")[4], 0);
    }
}

per_backend! { every
    fn bin_boundaries(kind) {
        // Hue 17 (34 degrees) is bin 0 of 10, hue 18 bin 1 (range 180);
        // value 25 is bin 0 of 10, 26 bin 1 (range 256).
        assert_eq!(colour::hsv(255, 141, 0)[0], 17);
        assert_eq!(colour::hsv(255, 149, 0)[0], 18);
        let p = Params {
            window: 3,
            bins: 10,
            ..Params::default()
        };
        let a = Frame::new(1, 1, vec![pack(255, 141, 0)]);
        let b = Frame::new(1, 1, vec![pack(255, 149, 0)]);
        assert_eq!(
            feature(&inspect(kind, &a, &a, "hsv-outlier", p.clone()), "H bin 0")[0],
            9
        );
        assert_eq!(
            feature(&inspect(kind, &b, &b, "hsv-outlier", p.clone()), "H bin 1")[0],
            9
        );
        let c = grey_frame(1, &[25]);
        let d = grey_frame(1, &[26]);
        assert_eq!(
            feature(&inspect(kind, &c, &c, "rgb-outlier", p.clone()), "R bin 0")[0],
            9
        );
        assert_eq!(feature(&inspect(kind, &d, &d, "rgb-outlier", p), "R bin 1")[0], 9);
    }
}

#[test]
fn laws_impulse_response() {
    // One bright pixel at (4,4) of a 9x9 black image: the response of kernel
    // (v, h) at (4+dx, 4+dy) is 255 * V[2-dy] * H[2-dx] (a correlation).
    let vectors: [[i32; 5]; 4] = [
        [1, 4, 6, 4, 1],
        [-1, -2, 0, 2, 1],
        [-1, 0, 2, 0, -1],
        [1, -4, 6, -4, 1],
    ];
    let mut values = [0u8; 81];
    values[40] = 255;
    let f = grey_frame(9, &values);
    let mut channels = vec![0; 162];
    colour::run(
        &colour::Params {
            n: 81,
            ..Default::default()
        },
        &f.pixels,
        &mut channels,
    );
    let mut out = vec![0; 16 * 81];
    // Runs of 4 rows: the impulse's responses span three threads' runs.
    let p = laws_filter::Params {
        n: 9 * 3,
        width: 9,
        height: 9,
        remove_mean: 0,
        mean_area: 1,
        seg_rows: 4,
        segments: 3,
        ..Default::default()
    };
    laws_filter::run(&p, &channels, &[0; 81], &mut out);
    for v in 0..4 {
        for h in 0..4 {
            for dy in -2i32..=2 {
                for dx in -2i32..=2 {
                    let expect =
                        (255 * vectors[v][(2 - dy) as usize] * vectors[h][(2 - dx) as usize])
                            .unsigned_abs();
                    let px = ((4 + dy) * 9 + 4 + dx) as usize;
                    assert_eq!(
                        out[(4 * v + h) * 81 + px],
                        expect,
                        "kernel {v}{h} at offset ({dx},{dy})"
                    );
                }
            }
        }
    }
    // Far from the impulse every response is 0.
    assert_eq!(out[(4 * 3 + 3) * 81], 0);
}

#[test]
fn laws_maps_combine_transposed_pairs() {
    // Energies 1, 2, 4, ... (2^k for index k): each map's value names its pair.
    let energy: Vec<u32> = (0..16).map(|k| 1 << k).collect();
    let mut maps = vec![0; 9];
    laws_combine::run(
        &laws_combine::Params {
            n: 1,
            normalise: 0,
            ..Default::default()
        },
        &energy,
        &mut maps,
    );
    // L5E5 (1) + E5L5 (4); L5R5 (3) + R5L5 (12); E5S5 (6) + S5E5 (9); S5S5 (10) x2;
    // R5R5 (15) x2; L5S5 (2) + S5L5 (8); E5E5 (5) x2; E5R5 (7) + R5E5 (13); S5R5 (11) + R5S5 (14).
    let expect = [
        2 + 16,
        8 + 4096,
        64 + 512,
        2048,
        65536,
        4 + 256,
        64,
        128 + 8192,
        2048 + 16384,
    ];
    assert_eq!(maps, expect);
    // Normalised by L5L5 (= 1) in 1/256; the zero guard treats 0 as 1.
    assert_eq!(laws_combine::ratio256(300, 100), 768);
    assert_eq!(laws_combine::ratio256(5, 0), 5 * 256);
    assert_eq!(laws_combine::ratio256(u32::MAX, 1), u32::MAX);
    // A divisor of 2^25 + 1 halves both twice: 3 * 2^25 / 2^25 -> 768.
    assert_eq!(laws_combine::ratio256(3 << 25, (1 << 25) + 1), 768);
}

#[test]
fn sobel_step_edge() {
    let row = [0u8, 0, 100, 100, 100];
    let values: Vec<u8> = (0..5).flat_map(|_| row).collect();
    let f = grey_frame(5, &values);
    let mut channels = vec![0; 50];
    colour::run(
        &colour::Params {
            n: 25,
            ..Default::default()
        },
        &f.pixels,
        &mut channels,
    );
    let mut g = vec![0; 25];
    sobel::run(
        &sobel::Params {
            n: 25,
            width: 5,
            height: 5,
            ..Default::default()
        },
        &channels,
        &mut g,
    );
    // gx = 1*100 + 2*100 + 1*100 on both sides of the step; gy = 0.
    assert_eq!(&g[10..15], &[0, 400, 400, 0, 0]);
    // A diagonal step: gx = gy = 300 at (1,1) of [[0,0,0],[0,0,100]...] -> isqrt(2 * 300^2) = 424.
    let values = [0u8, 0, 0, 0, 100, 100, 0, 100, 100];
    let f = grey_frame(3, &values);
    let mut channels = vec![0; 18];
    colour::run(
        &colour::Params {
            n: 9,
            ..Default::default()
        },
        &f.pixels,
        &mut channels,
    );
    let mut g = vec![0; 9];
    sobel::run(
        &sobel::Params {
            n: 9,
            width: 3,
            height: 3,
            ..Default::default()
        },
        &channels,
        &mut g,
    );
    assert_eq!(g[4], 424);
}

per_backend! { every
    fn outlier_fences_on_a_known_bottom(kind) {
        // Bottom: V values 0, 10, ..., 70 in a 8x1 strip; window 3. Front pixel
        // far brighter: its V mean is an outlier, a front equal to the bottom is not.
        let bottom = grey_frame(8, &[0, 10, 20, 30, 40, 50, 60, 70]);
        let p = Params {
            window: 3,
            bins: 2,
            max_outliers: groundseg::params::MaxOutliers {
                hsv: 0,
                ..Default::default()
            },
            ..Params::default()
        };
        let same = inspect(kind, &bottom, &bottom, "hsv-outlier", p.clone());
        // Interior pixels have the bottom's own features; the two ends have a
        // smaller spread than the six equal interior windows, below the fence.
        assert_eq!(&same.outliers[1..7], &[0; 6], "{:?}", same.outliers);
        assert_eq!(&same.mask[1..7], &[255; 6]);
        assert!(
            same.outliers[0] > 0 && same.outliers[7] > 0,
            "{:?}",
            same.outliers
        );
        let bright = grey_frame(1, &[250]);
        let other = inspect(kind, &bright, &bottom, "hsv-outlier", p);
        // V bin 0 (0, fence [9, 9]), V bin 1 (9, fence [0, 0]) and the V mean are outliers.
        assert!(other.outliers[0] >= 3, "{:?}", other.outliers);
        assert_eq!(other.mask, vec![0]);
    }
}

per_backend! { every
    fn histogram_distance_extremes(kind) {
        let p = Params {
            window: 3,
            bins: 10,
            ..Params::default()
        };
        let a = grey_frame(1, &[40]);
        let b = grey_frame(1, &[200]);
        let same = inspect(kind, &a, &a, "hsv-distance", p.clone());
        assert_eq!(feature(&same, "V distance")[0], 0);
        assert_eq!(same.mask, vec![255]);
        // Disjoint histograms: the L1 distance is 2, i.e. 2 * 65536 * 9.
        let far = inspect(kind, &a, &b, "hsv-distance", p.clone());
        assert_eq!(feature(&far, "V distance")[0], 2 * 65536 * 9);
        // The default V threshold is 2 (always passes), H and S pass (grey): floor.
        assert_eq!(far.mask, vec![255]);
        let strict = Params {
            distance: groundseg::params::Distance {
                hsv: [2.0, 2.0, 1.99],
                ..Default::default()
            },
            ..p
        };
        assert_eq!(inspect(kind, &a, &b, "hsv-distance", strict).mask, vec![0]);
    }
}

#[test]
fn ulrich_pieces_by_hand() {
    use groundseg::methods::ulrich::{in_trapezoid, smooth_bins};
    use groundseg::params::UlrichParams;
    use groundseg::twin::{ulrich_blur, ulrich_classify};
    // A 5x5 blur of one 255 pixel: the centre keeps 36/256 of it, rounded.
    let mut px = vec![0u32; 49];
    px[24] = 255 | (255 << 8) | (255 << 16);
    let mut out = vec![0; 49];
    ulrich_blur::run(
        &ulrich_blur::Params {
            n: 49,
            width: 7,
            height: 7,
            ..Default::default()
        },
        &px,
        &mut out,
    );
    assert_eq!(out[24] & 255, (36 * 255 + 128) >> 8);
    assert_eq!(out[24 + 1] & 255, (24 * 255 + 128) >> 8);
    assert_eq!(out[24 + 2 * 7 + 2] & 255, (255 + 128) >> 8);
    assert_eq!(out[0], 0);
    // HSI saturation: 255 * (1 - 3 min / sum).
    assert_eq!(
        ulrich_classify::hsi_saturation(100 | (50 << 8) | (30 << 16)),
        255 * (180 - 90) / 180
    );
    assert_eq!(ulrich_classify::hsi_saturation(0), 0);
    // Bin smoothing (1 2 1): circular for hue, replicate for intensity.
    assert_eq!(smooth_bins(&[4, 0, 0, 1], true), vec![9, 4, 1, 6]);
    assert_eq!(smooth_bins(&[4, 0, 0, 1], false), vec![12, 4, 1, 3]);
    // The trapezoid of a 10x8 frame, height 0.5 (4 rows), 0.6 -> 0.2 of the width.
    let u = UlrichParams {
        bottom_width: 0.6,
        top_width: 0.2,
        height: 0.5,
        ..UlrichParams::default()
    };
    let row = |y: u32| {
        (0..10)
            .filter(|&x| in_trapezoid(x, y, 10, 8, &u))
            .collect::<Vec<_>>()
    };
    assert_eq!(row(7), vec![2, 3, 4, 5, 6, 7]); // half width 3: |x + 0.5 - 5| <= 3
    assert_eq!(row(4), vec![4, 5]); // half width 1
    assert!(row(3).is_empty());
}
