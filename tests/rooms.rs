//! Version 2 rooms with the flight's start (`flight::start_pose`) and the
//! renderer: every layout has a clear start, a corridor's in its corridor,
//! and each layout renders floor and more.

use groundseg::flight::start_pose;
use groundseg::scene::geometry::World;
use groundseg::scene::room::Room;
use groundseg::scene::rooms::{plan_of, stream, Layout};

const SEEDS: u64 = 150;

fn v2_rooms() -> impl Iterator<Item = (u64, Layout, Room)> {
    [Layout::Room, Layout::Suite, Layout::Corridor]
        .into_iter()
        .flat_map(|l| (0..SEEDS).map(move |s| (s, l, Room::generate(s, l))))
}

#[test]
fn every_layout_has_a_clear_start_and_a_corridor_starts_in_its_corridor() {
    for (seed, layout, room) in v2_rooms() {
        let start = start_pose(&room).unwrap_or_else(|| panic!("{layout:?} seed {seed}: no start"));
        if layout == Layout::Corridor {
            let plan = plan_of(&mut stream(seed, layout), layout);
            assert!(
                plan.spaces[0].rect.contains([start.x, start.y]),
                "seed {seed}: start {start:?} outside {:?}",
                plan.spaces[0].rect
            );
        }
    }
}

#[test]
fn version_2_rooms_render() {
    for layout in [Layout::Room, Layout::Suite, Layout::Corridor] {
        for seed in 0..3 {
            let room = Room::generate(seed, layout);
            let world = World::new(&room);
            let start = start_pose(&room).unwrap();
            let (frame, label) =
                groundseg::scene::render::render_front(&room, &world, &start, (80, 45), seed, 1);
            let floor = label.iter().filter(|&&l| l == 255).count();
            assert!(
                floor > 0 && floor < label.len(),
                "{layout:?} {seed}: {floor}"
            );
            let distinct: std::collections::HashSet<u32> = frame.pixels.iter().copied().collect();
            assert!(distinct.len() > 50, "{layout:?} {seed}");
        }
    }
}
