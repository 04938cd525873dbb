//! Shared test helpers: opening the GPU (never a silent pass) and comparing
//! traces word for word with readable reports.

use groundseg::backend::Trace;
use groundseg::gpu::{GpuBackend, GpuContext};
use groundseg::plan::Plan;
use groundseg::{Engine, Params};

/// Set to 1 to let GPU tests skip (loudly) when no adapter exists.
pub const ALLOW_NO_GPU: &str = "GROUNDSEG_ALLOW_NO_GPU";

/// A GPU engine, or None when skipping was explicitly allowed; otherwise
/// a missing adapter fails the test.
pub fn gpu_engine(params: Params) -> Option<Engine> {
    match GpuContext::open(None).and_then(GpuBackend::new) {
        Ok(backend) => {
            let engine = Engine::new(Box::new(backend), params).expect("valid params");
            println!("GPU tests run on: {}", engine.backend_name());
            Some(engine)
        }
        Err(e) => {
            if std::env::var(ALLOW_NO_GPU).as_deref() == Ok("1") {
                println!("SKIPPED ({ALLOW_NO_GPU}=1): {e}");
                eprintln!("SKIPPED ({ALLOW_NO_GPU}=1): {e}");
                None
            } else {
                panic!(
                    "no GPU adapter for the GPU tests: {e}\n\
                     Install a Vulkan driver (Debian: apt-get install mesa-vulkan-drivers for lavapipe), \
                     or set {ALLOW_NO_GPU}=1 to skip the GPU tests explicitly."
                );
            }
        }
    }
}

/// The scalar CPU reference: the oracle every other backend must equal.
pub fn oracle(params: &Params) -> Engine {
    Engine::reference(params.clone()).expect("valid params")
}

/// The one harness: every backend the tests hold to the oracle, each
/// opened on `params`: the fast CPU path and the GPU (skipped only when
/// ALLOW_NO_GPU=1). Every exactness, by-hand and evaluation test runs on
/// each.
pub fn candidates(params: &Params) -> Vec<Engine> {
    let mut v = vec![Engine::fast(params.clone()).expect("valid params")];
    v.extend(gpu_engine(params.clone()));
    v
}

/// Whether a candidate runs the plan's steps (so that its traces and
/// intermediate buffers are its own): the GPU does; the fast CPU path runs
/// fused passes and shares only the mask, the counts and the features.
pub fn runs_the_steps(engine: &Engine) -> bool {
    engine.backend_kind().runs_the_steps()
}

/// The oracle first, then every candidate: for tests whose expected
/// values are worked out by hand.
pub fn every_backend(params: &Params) -> Vec<Engine> {
    let mut v = vec![oracle(params)];
    v.extend(candidates(params));
    v
}

pub use groundseg::backend::BackendKind;

/// The engine of backend `kind` on `params`: the scalar reference, the
/// fast CPU path or the GPU (None only for a GPU skipped under
/// ALLOW_NO_GPU=1). The per-backend tests (`per_backend!`) open theirs here.
pub fn engine(kind: BackendKind, params: &Params) -> Option<Engine> {
    let engine = match kind {
        BackendKind::Reference => oracle(params),
        BackendKind::Fast => Engine::fast(params.clone()).expect("valid params"),
        BackendKind::Gpu => return gpu_engine(params.clone()),
    };
    assert_eq!(
        engine.backend_kind(),
        kind,
        "the engine opened for {}",
        kind.name()
    );
    Some(engine)
}

/// One `#[test]` per backend, named after it, as cubecl's per-backend
/// tests are: `per_backend! { candidates fn name(kind) { body } }` makes
/// module `name` with tests `name::fast` and `name::gpu` (`every` adds
/// `name::reference`, for values worked out by hand), each running `body`
/// with `kind: BackendKind`, so that a failure's name says which backend
/// failed. Attributes before `fn` (docs, `#[ignore = "heavy: ..."]`) go on
/// every generated test. The body sees the enclosing module's items.
macro_rules! per_backend {
    (candidates $(#[$meta:meta])* fn $name:ident($kind:ident) $body:block) => {
        $crate::support::per_backend!(@module [fast Fast, gpu Gpu] $(#[$meta])* fn $name($kind) $body);
    };
    (every $(#[$meta:meta])* fn $name:ident($kind:ident) $body:block) => {
        $crate::support::per_backend!(@module [reference Reference, fast Fast, gpu Gpu] $(#[$meta])* fn $name($kind) $body);
    };
    (@module [$($test:ident $variant:ident),*] $(#[$meta:meta])* fn $name:ident($kind:ident) $body:block) => {
        #[allow(unused_imports)]
        mod $name {
            use super::*;
            use $crate::support::BackendKind;
            fn run($kind: BackendKind) $body
            $crate::support::per_backend!(@tests [$(#[$meta])*] $($test $variant),*);
        }
    };
    (@tests [$($attrs:tt)*]) => {};
    (@tests [$($attrs:tt)*] $test:ident $variant:ident $(, $more:ident $kinds:ident)*) => {
        $($attrs)*
        #[test]
        fn $test() {
            run(BackendKind::$variant)
        }
        $crate::support::per_backend!(@tests [$($attrs)*] $($more $kinds),*);
    };
}
pub(crate) use per_backend;

/// Where word `i` of a buffer sits, in words a reader can check.
fn locate(plan: &Plan, buffer: &str, i: usize) -> String {
    let (w, h) = (plan.width as usize, plan.height as usize);
    let n = w * h;
    let pairs = w.div_ceil(2);
    if buffer.ends_with("hist") || buffer == "hist columns" {
        let plane = i / (h * pairs);
        let rem = i % (h * pairs);
        return format!(
            "bin {plane}, y {}, x {}..{}",
            rem / pairs,
            2 * (rem % pairs),
            2 * (rem % pairs) + 1
        );
    }
    if buffer == "channels" {
        let p = i / 2;
        return format!("x {}, y {}, word {}", p % w, p / w, i % 2);
    }
    if buffer == "mask" {
        let p = 4 * i;
        return format!("pixels {p}..{} (x {}, y {})", p + 3, p % w, p / w);
    }
    if buffer == "refdata" || buffer == "nlogn" {
        return format!("word {i}");
    }
    format!("plane {}, x {}, y {}", i / n, (i % n) % w, (i % n) / w)
}

/// Panics when two words of buffer `buffer` differ, naming `what`, the
/// count and the first eight differing words with their places and both values.
fn assert_words_equal(what: &str, plan: &Plan, buffer: &str, oracle: &[u32], other: &[u32]) {
    assert_eq!(oracle.len(), other.len(), "{what}: sizes differ");
    if oracle == other {
        return;
    }
    let diffs: Vec<usize> = (0..oracle.len())
        .filter(|&i| oracle[i] != other[i])
        .collect();
    let mut msg = format!(
        "{what}: {} of {} words differ; first:\n",
        diffs.len(),
        oracle.len()
    );
    for &i in diffs.iter().take(8) {
        msg += &format!(
            "  word {i} ({}): oracle {:#010x} other {:#010x}\n",
            locate(plan, buffer, i),
            oracle[i],
            other[i]
        );
    }
    panic!("{msg}");
}

/// Asserts two traces are equal step by step; a mismatch names the step,
/// the buffer and the first differing words with their positions and both values.
pub fn assert_traces_equal(case: &str, plan: &Plan, oracle: &Trace, other: &Trace) {
    assert!(!oracle.entries.is_empty(), "{case}: empty trace");
    assert_eq!(
        oracle.entries.len(),
        other.entries.len(),
        "{case}: step counts differ"
    );
    for (c, g) in oracle.entries.iter().zip(&other.entries) {
        assert_eq!(c.label, g.label);
        let what = format!(
            "{case}: step {} `{}` (buffer `{}`)",
            c.step, c.label, c.buffer
        );
        assert_words_equal(&what, plan, &c.buffer, &c.data, &g.data);
    }
}

/// Asserts the final contents of every buffer of a plan are equal; a
/// mismatch names the buffer and the first differing words.
pub fn assert_buffers_equal(case: &str, plan: &Plan, oracle: &[Vec<u32>], other: &[Vec<u32>]) {
    assert_eq!(oracle.len(), plan.buffers.len(), "{case}: buffer count");
    assert_eq!(oracle.len(), other.len(), "{case}: buffer counts differ");
    for (k, (a, b)) in oracle.iter().zip(other).enumerate() {
        let name = &plan.buffers[k].name;
        let what = format!("{case}: buffer `{name}` after the single-submission run");
        assert_words_equal(&what, plan, name, a, b);
    }
}

/// Asserts two planes are equal, naming the first differing pixels.
pub fn assert_planes_equal(what: &str, width: u32, a: &[u32], b: &[u32]) {
    assert_eq!(a.len(), b.len(), "{what}: sizes differ");
    if a == b {
        return;
    }
    let diffs: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
    let mut msg = format!(
        "{what}: {} of {} values differ; first:\n",
        diffs.len(),
        a.len()
    );
    for &i in diffs.iter().take(8) {
        msg += &format!(
            "  x {}, y {}: oracle {} other {}\n",
            i as u32 % width,
            i as u32 / width,
            a[i],
            b[i]
        );
    }
    panic!("{msg}");
}

/// Asserts two segmentations are equal: the mask, the counts and every
/// feature plane by name.
pub fn assert_segmentations_equal(
    case: &str,
    a: &groundseg::Segmentation,
    b: &groundseg::Segmentation,
) {
    let w = a.width;
    assert_eq!((a.width, a.height), (b.width, b.height), "{case}: size");
    let widen = |m: &[u8]| m.iter().map(|&v| v as u32).collect::<Vec<u32>>();
    assert_planes_equal(
        &format!("{case}: mask"),
        w,
        &widen(&a.mask),
        &widen(&b.mask),
    );
    assert_planes_equal(&format!("{case}: counts"), w, &a.outliers, &b.outliers);
    let names =
        |s: &groundseg::Segmentation| s.features.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b), "{case}: feature planes");
    for ((name, pa), (_, pb)) in a.features.iter().zip(&b.features) {
        assert_planes_equal(&format!("{case}: {name}"), w, pa, pb);
    }
}

/// Seeded random frame: blocks of random colour with per-pixel noise, so
/// that windows see both uniform and mixed content.
pub fn random_frame(seed: u64, width: u32, height: u32, block: u32) -> groundseg::Frame {
    use groundseg::scene::noise::hash3;
    let pixels = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let base = hash3(seed, (x / block) as i64, (y / block) as i64, 0);
            let c = |i: u32| -> u8 {
                let b = ((base >> (8 * i)) & 255) as i64;
                let n = (hash3(seed ^ 0x55, x as i64, y as i64, 1) >> (8 * i)) as i64 & 31;
                (b + n - 16).clamp(0, 255) as u8
            };
            groundseg::frame::pack(c(0), c(1), c(2))
        })
        .collect();
    groundseg::Frame::new(width, height, pixels)
}

/// Every method the tests hold to the oracle under `params`: the
/// registered ones (the built-in `learned` where its model's features are
/// these parameters' features) and a random tree ensemble on these
/// parameters' features (`learned:random-…`), whose nodes test raw,
/// relative and position features with thresholds at the ends of their
/// ranges; and a network of random int8 weights (`cnn:random-…`), whose
/// activations saturate at both ends.
pub fn methods_for(params: &Params) -> Vec<groundseg::Method> {
    use groundseg::learn::model::testing::random_file;
    use groundseg::learn::model::{FeatureSpec, Model};
    use groundseg::methods::learned::{vector_names, Learned, LEARNED};
    let names = vector_names(params);
    let mut methods: Vec<groundseg::Method> = groundseg::Method::all()
        .into_iter()
        .filter(|m| {
            m.name() != "learned"
                || LEARNED
                    .model()
                    .is_ok_and(|model| model.file.features.mismatch(params, &names).is_none())
        })
        .collect();
    let file = random_file(
        FeatureSpec::of(params, names),
        12,
        params.window as u64 * 64 + params.bins as u64,
    );
    let origin = format!(
        "random-w{}-b{}-{}.json",
        params.window, params.bins, params.laws_remove_mean
    );
    let model = Model::new(file, std::path::Path::new(&origin)).expect("a random model is valid");
    methods.push(groundseg::Method::from_recipe(Learned::loaded(model)).expect("a fresh name"));
    // And a network of random weights (saturating activations, large sums).
    let seed = params.window as u64 * 64 + params.bins as u64 + params.laws_remove_mean as u64;
    let mut network = groundseg::learn::cnn::Cnn::random(seed);
    network.origin = format!("random-{}", origin).into();
    let cnn = groundseg::methods::cnn::CnnMethod::loaded(network);
    methods.push(groundseg::Method::from_recipe(cnn).expect("a fresh name"));
    methods
}
