//! Render time of one front + bottom frame pair at the AR.Drone 2's
//! 640x360 streams (bottom from the 320x240 sensor), without file output;
//! and of the front frame alone at the simulator's 320x180 and at 640x360,
//! once by itself and twice side by side in the rayon pool (as when the
//! simulator flies two rooms at once: each render runs inside a busy pool).
//! The pool's size is rayon's: `RAYON_NUM_THREADS=1` for one thread.
//!
//! With `GROUNDSEG_BENCH_CPU=1` (Linux) the front cases report the CPU
//! time of all the process's threads (spinning included) instead of wall
//! time: a figure that holds on a shared machine.
//!
//!     cargo bench --bench scene
//!     RAYON_NUM_THREADS=1 GROUNDSEG_BENCH_CPU=1 cargo bench --bench scene -- front

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use groundseg::scene::geometry::World;
use groundseg::scene::path::{poses, PathKind};
use groundseg::scene::render::{render, render_front};
use groundseg::scene::room::Room;
use std::time::{Duration, Instant};

/// CPU time so far of all this process's threads, from
/// /proc/self/task/*/schedstat (nanoseconds on the CPU, first field).
fn cpu_time() -> Duration {
    let mut ns = 0u64;
    for t in std::fs::read_dir("/proc/self/task").expect("Linux /proc") {
        let p = t.expect("task entry").path().join("schedstat");
        if let Ok(s) = std::fs::read_to_string(p) {
            ns += s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse().ok())
                .unwrap_or(0);
        }
    }
    Duration::from_nanos(ns)
}

/// Times `iters` runs of `f`: CPU time with GROUNDSEG_BENCH_CPU=1, else wall time.
fn timed<R>(iters: u64, mut f: impl FnMut() -> R) -> Duration {
    let cpu = std::env::var_os("GROUNDSEG_BENCH_CPU").is_some_and(|v| v == "1");
    let (c0, w0) = (cpu.then(cpu_time), Instant::now());
    for _ in 0..iters {
        criterion::black_box(f());
    }
    match c0 {
        Some(c0) => cpu_time() - c0,
        None => w0.elapsed(),
    }
}

fn rooms() -> Vec<(&'static str, Room)> {
    vec![
        (
            "dark-carpet",
            toml::from_str::<Room>(include_str!("../fixtures/rooms/dark-carpet.toml")).unwrap(),
        ),
        ("seed 1", Room::from_seed(1)),
    ]
}

fn pair(c: &mut Criterion) {
    let mut group = c.benchmark_group("render pair 640x360");
    group.sample_size(20);
    group.throughput(Throughput::Elements(1));
    for (name, room) in rooms() {
        let world = World::new(&room);
        let pose = poses(&room, PathKind::Walk, 8, 0.5)[3];
        group.bench_function(name, |b| {
            b.iter(|| render(&room, &world, &pose, (640, 360), (640, 360), 1, 2))
        });
    }
    group.finish();
}

fn front(c: &mut Criterion) {
    let threads = rayon::current_num_threads();
    for size in [(320u32, 180u32), (640, 360)] {
        let mut group =
            c.benchmark_group(format!("front {}x{} ({threads} threads)", size.0, size.1));
        group.sample_size(20);
        group.warm_up_time(Duration::from_secs(1));
        group.measurement_time(Duration::from_secs(3));
        group.throughput(Throughput::Elements(1));
        for (name, room) in rooms() {
            let world = World::new(&room);
            let walk = poses(&room, PathKind::Walk, 8, 0.5);
            group.bench_function(name, |b| {
                b.iter_custom(|n| timed(n, || render_front(&room, &world, &walk[3], size, 1, 2)))
            });
            // Two frames at once, each render inside the (busy) pool;
            // the figure is for the two.
            group.bench_function(format!("{name}, two at once"), |b| {
                b.iter_custom(|n| {
                    timed(n, || {
                        rayon::join(
                            || render_front(&room, &world, &walk[3], size, 1, 2),
                            || render_front(&room, &world, &walk[5], size, 1, 3),
                        )
                    })
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, pair, front);
criterion_main!(benches);
