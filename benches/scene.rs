//! Render time of one front + bottom frame pair at the AR.Drone 2's
//! 640x360 streams (bottom from the 320x240 sensor), without file output.
//!
//!     cargo bench --bench scene

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use groundseg::scene::geometry::World;
use groundseg::scene::path::{poses, PathKind};
use groundseg::scene::render::render;
use groundseg::scene::room::Room;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("render pair 640x360");
    group.sample_size(20);
    group.throughput(Throughput::Elements(1));
    for (name, room) in [
        (
            "dark-carpet",
            toml::from_str::<Room>(include_str!("../fixtures/rooms/dark-carpet.toml")).unwrap(),
        ),
        ("seed 1", Room::from_seed(1)),
    ] {
        let world = World::new(&room);
        let pose = poses(&room, PathKind::Walk, 8, 0.5)[3];
        group.bench_function(name, |b| {
            b.iter(|| render(&room, &world, &pose, (640, 360), (640, 360), 1, 2))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
