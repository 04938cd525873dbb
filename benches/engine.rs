//! Throughput of the engine per front frame, and of a bottom refresh, on
//! the fast CPU path, the GPU (the best adapter, or GROUNDSEG_ADAPTER) and
//! the CPU reference, at the AR.Drone 2's 640x360. The device is built
//! once; every GPU sample waits for the queue and reads the mask back, as
//! the ground station does.
//!
//!     cargo bench --bench engine

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use groundseg::{Engine, FloorModel, Method, Output, Params};

fn engines() -> Vec<Engine> {
    let mut v = vec![Engine::fast(Params::default()).expect("default params")];
    match Engine::gpu(Params::default(), None) {
        Ok(e) => v.push(e),
        Err(e) => eprintln!("no GPU engine, benchmarking the CPU only: {e}"),
    }
    v.push(Engine::reference(Params::default()).expect("default params"));
    v
}

fn bench(c: &mut Criterion) {
    let s = groundseg::scene::render_default(2, (640, 360), (640, 360)).expect("built-in room");
    let mut group = c.benchmark_group("segment 640x360");
    group.sample_size(10);
    group.throughput(Throughput::Elements(640 * 360));
    for mut engine in engines() {
        let name = engine.backend_name();
        let short = match engine.backend_kind() {
            groundseg::backend::BackendKind::Gpu => {
                format!("gpu {}", name.split(" (").next().unwrap_or(""))
            }
            kind => format!("cpu {}", kind.name()),
        };
        for method in [
            "hsv-outlier",
            "edges-outlier",
            "laws-outlier",
            "hsv-distance",
            "learned",
        ] {
            let method = Method::parse(method).unwrap();
            let mut reference = FloorModel::new(3);
            engine
                .observe_bottom(&mut reference, &s.bottom, method.families())
                .unwrap();
            engine
                .segment(&s.front, &reference, method, Output::MASK)
                .unwrap();
            group.bench_function(format!("{method} refresh of 3 / {short}"), |b| {
                b.iter(|| {
                    let mut r = FloorModel::new(3);
                    for _ in 0..3 {
                        engine
                            .observe_bottom(&mut r, &s.bottom, method.families())
                            .unwrap();
                    }
                    let layout = engine
                        .plan(640, 360, groundseg::methods::Role::Front(method))
                        .unwrap()
                        .layout;
                    method.refdata(&r, engine.params(), &layout).unwrap()
                })
            });
            group.bench_function(format!("{method} / {short}"), |b| {
                b.iter(|| {
                    engine
                        .segment(&s.front, &reference, method, Output::MASK)
                        .unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
