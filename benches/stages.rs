//! Per stage, at the AR.Drone 2's 640x360: every step of a method's plan
//! as the scalar reference runs it (its CPU twin, one dispatch, on the
//! buffers a full run leaves), and the fast path's fused passes (each
//! family's bottom frame into the reference, each method's count-and-mask
//! pass). `groundseg bench --steps` times the same steps on every backend,
//! a GPU's included; this is the criterion form.
//!
//!     cargo bench --bench stages

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use groundseg::methods::Role;
use groundseg::{Engine, Family, FloorModel, Method, Output, Params};
use std::time::Duration;

const METHODS: [&str; 4] = [
    "hsv-outlier",
    "edges-outlier",
    "laws-outlier",
    "hsv-distance",
];

fn bench(c: &mut Criterion) {
    let s = groundseg::scene::render_default(2, (640, 360), (640, 360)).expect("built-in room");
    let params = Params::default();
    let mut cpu = Engine::reference(params.clone()).expect("default params");
    let mut reference = FloorModel::new(params.bottom_history as usize);
    cpu.observe_bottom(&mut reference, &s.bottom, &Family::BOTTOM)
        .expect("bottom frame");

    let mut steps = c.benchmark_group("reference steps 640x360");
    steps
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .throughput(Throughput::Elements(640 * 360));
    for name in METHODS {
        let method = Method::parse(name).unwrap();
        let buffers = cpu.all_buffers(&s.front, &reference, method).unwrap();
        let plan = cpu.plan(640, 360, Role::Front(method)).unwrap().clone();
        for (i, step) in plan.steps.iter().enumerate() {
            let inputs: Vec<&[u32]> = step
                .inputs()
                .iter()
                .map(|&b| buffers[b].as_slice())
                .collect();
            let mut out = buffers[step.output()].clone();
            steps.bench_function(format!("{name} {i:02} {}", step.label), |b| {
                b.iter(|| step.kernel.run_twin(&step.params, &inputs, &mut out))
            });
        }
    }
    steps.finish();

    let mut fused = c.benchmark_group("fused passes 640x360");
    fused
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2))
        .throughput(Throughput::Elements(640 * 360));
    let mut fast = Engine::fast(params.clone()).expect("default params");
    for family in Family::BOTTOM {
        fused.bench_function(format!("bottom frame {}", family.name()), |b| {
            b.iter(|| fast.bottom_features(&s.bottom, family).unwrap())
        });
    }
    for name in METHODS {
        let method = Method::parse(name).unwrap();
        fused.bench_function(format!("{name} count and mask"), |b| {
            b.iter(|| {
                fast.segment(&s.front, &reference, method, Output::COUNTS)
                    .unwrap()
            })
        });
    }
    fused.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
