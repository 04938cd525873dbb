//! The generator's promises: version 1 unchanged, version 2 rooms valid
//! and round-tripping through TOML, doorways that are gaps one can fly
//! straight through, corridors 1.5 to 3 m wide, a clear start, contacts
//! named by kind, walkers that move.

use super::*;
use crate::scene::geometry::{Body, Contact, ContactKind, Surface, World};

const SEEDS: u64 = 150;

/// FNV-1a 64 of a text.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn version_1_rooms_are_the_ones_from_before_version_2() {
    // FNV-1a of `toml::to_string(&Room::from_seed(s))`, read from the
    // room.toml that `groundseg scene --seed s` wrote before version 2.
    let pinned: [(u64, u64, usize); 5] = [
        (1, 0x8262_5574_8861_7b0a, 2088),
        (2, 0x9fd9_8dc1_682e_a502, 1928),
        (3, 0xa67a_4da1_df4f_c78f, 2317),
        (4, 0x2fd7_02e0_c1d3_977e, 2087),
        (5, 0xd4de_5631_dddc_3219, 2325),
    ];
    for (seed, hash, len) in pinned {
        let room = Room::from_seed(seed);
        let text = toml::to_string(&room).unwrap();
        assert_eq!((fnv(&text), text.len()), (hash, len), "seed {seed}");
        assert_eq!(Room::generate(seed, Layout::Classic), room);
    }
    assert_eq!(Room::from_seed(1).size[0], 4.567444185240282);
}

fn v2_rooms() -> impl Iterator<Item = (u64, Layout, Room)> {
    [Layout::Room, Layout::Suite, Layout::Corridor]
        .into_iter()
        .flat_map(|l| (0..SEEDS).map(move |s| (s, l, Room::generate(s, l))))
}

#[test]
fn version_2_rooms_validate_and_round_trip_through_toml() {
    let (mut kinds, mut furnished) = (std::collections::HashSet::new(), 0);
    for (seed, layout, room) in v2_rooms() {
        assert_eq!(room.validate(), Ok(()), "{layout:?} seed {seed}");
        let text = toml::to_string(&room).unwrap();
        assert_eq!(
            Room::parse(&text),
            Ok(room.clone()),
            "{layout:?} seed {seed}"
        );
        assert_eq!(room, Room::generate(seed, layout), "deterministic");
        kinds.extend(room.obstacles.iter().map(|o| o.kind));
        if layout == Layout::Room {
            furnished += room.obstacles.len();
            assert!(room.obstacles.len() >= 2, "seed {seed}");
        }
    }
    // One room holds 6 things or more on average; every kind turns up.
    assert!(furnished >= 6 * SEEDS as usize, "{furnished}");
    assert_eq!(kinds.len(), 13, "{kinds:?}");
    assert_ne!(
        Room::generate(3, Layout::Suite),
        Room::generate(3, Layout::Corridor)
    );
}

fn body(c: [f64; 3], yaw: f64) -> Body {
    Body {
        centre: c,
        yaw_deg: yaw,
        half_side: 0.2585,
        half_height: 0.06,
    }
}

#[test]
fn doorways_are_gaps_in_partitions_that_a_straight_flight_passes() {
    let (mut suites_with, mut doorways) = (0, 0);
    for (seed, layout, room) in v2_rooms() {
        let world = World::new(&room);
        let mut any = false;
        for (i, o) in room.obstacles.iter().enumerate() {
            if o.kind != ObstacleKind::Doorway {
                continue;
            }
            any = true;
            doorways += 1;
            // The passage runs across the wall: along x when the opening is thin in x.
            let along_x = o.size[0] < o.size[1];
            let width = if along_x { o.size[1] } else { o.size[0] };
            assert!(
                width >= 0.9,
                "{layout:?} seed {seed}: doorway {i} {width} m"
            );
            let (dir, yaw, side) = if along_x {
                ([1.0, 0.0], 90.0, [0.0, 1.0])
            } else {
                ([0.0, 1.0], 0.0, [1.0, 0.0])
            };
            let at = |s: f64, q: f64, z: f64| {
                [
                    o.at[0] + s * dir[0] + q * side[0],
                    o.at[1] + s * dir[1] + q * side[1],
                    z,
                ]
            };
            for k in 0..=40 {
                let s = -1.0 + k as f64 * 0.05;
                for z in [0.5, 1.0, 1.5] {
                    assert_eq!(
                        world.contact(&body(at(s, 0.0, z), yaw)),
                        None,
                        "{layout:?} seed {seed}: doorway {i} at {s} m, {z} m high"
                    );
                }
            }
            // Beside the opening is a partition; above it its lintel.
            for q in [-1.0, 1.0] {
                let probe = Body {
                    half_side: 0.1,
                    ..body(at(0.0, q * (width / 2.0 + 0.3), 1.0), yaw)
                };
                let beside = world.contact_kind(&probe);
                assert_eq!(
                    beside,
                    Some(ContactKind::Obstacle(ObstacleKind::Partition)),
                    "{layout:?} seed {seed}: doorway {i}"
                );
            }
            assert_eq!(
                world.contact(&body(at(0.0, 0.0, o.size[2] + 0.1), yaw)),
                Some(Contact::Obstacle(i))
            );
        }
        if layout == Layout::Suite {
            assert!(any, "suite seed {seed} has no doorway");
            suites_with += 1;
        }
    }
    assert_eq!(suites_with, SEEDS);
    assert!(doorways > 2 * SEEDS as usize, "{doorways}");
}

#[test]
fn corridors_are_one_and_a_half_to_three_metres_wide() {
    let mut measured = 0;
    for seed in 0..SEEDS {
        let room = Room::generate(seed, Layout::Corridor);
        let plan = plan_of(&mut stream(seed, Layout::Corridor), Layout::Corridor);
        assert_eq!(plan.size, room.size);
        for leg in plan.spaces.iter().filter(|s| s.kind == SpaceKind::Corridor) {
            let narrow = leg.rect.w().min(leg.rect.d());
            assert!((1.5..=3.0).contains(&narrow), "seed {seed}: {narrow} m");
        }
        // Measured in the world: across the south leg, above all that stands in it.
        let world = World::new(&room);
        let leg = plan.spaces[0].rect;
        let z = room.size[2] - 0.2;
        let others: Vec<Rect> = plan.spaces[1..]
            .iter()
            .map(|s| s.rect)
            .chain(plan.doorways.iter().map(|o| o.rect))
            .collect();
        let mut y = 0.3;
        while y < leg.y1 - 0.3 {
            if others.iter().all(|r| y < r.y0 - 0.1 || y > r.y1 + 0.1) {
                let o = [leg.centre()[0], y, z];
                let (e, w) = (
                    world.cast(o, [1.0, 0.0, 0.0]),
                    world.cast(o, [-1.0, 0.0, 0.0]),
                );
                for hit in [e, w] {
                    assert!(
                        matches!(hit.surface, Surface::Partition(_) | Surface::Wall(_)),
                        "seed {seed} y {y}: {:?}",
                        hit.surface
                    );
                }
                let width = e.t + w.t;
                assert!((1.5..=3.0).contains(&width), "seed {seed} y {y}: {width} m");
                measured += 1;
            }
            y += 0.5;
        }
    }
    assert!(measured > SEEDS as usize * 5, "{measured}");
}

fn kinds_room() -> Room {
    Room::parse(
        r#"
size = [12.0, 10.0, 2.8]
lights = [{ at = [6.0, 5.0, 2.7], intensity = 2.0 }]
floor = { kind = "pattern", colour = [0.3, 0.1, 0.1], colour2 = [0.6, 0.6, 0.5], scale = 0.5, rugs = [{ at = [6.0, 5.0], size = [2.0, 1.5], colour = [0.5, 0.2, 0.2], colour2 = [0.8, 0.8, 0.7], border = 0.1 }] }
walls = { colours = [[0.8, 0.8, 0.8]], skirting = 0.1, windows = [{ wall = "north", at = 3.0, width = 1.2 }], pictures = [{ wall = "east", at = 5.0, z = 1.5, size = [0.6, 0.4], colour = [0.8, 0.2, 0.1], colour2 = [0.1, 0.3, 0.7] }] }
obstacles = [
  { kind = "shelf", at = [1.0, 8.0], size = [1.2, 0.35, 1.8], colour = [0.4, 0.3, 0.2] },
  { kind = "sofa", at = [4.0, 8.0], size = [2.0, 0.9, 0.85], colour = [0.2, 0.3, 0.6] },
  { kind = "desk", at = [7.0, 8.0], size = [1.05, 1.4, 0.75], colour = [0.5, 0.35, 0.2], facing = "east" },
  { kind = "bin", at = [9.0, 8.0], size = [0.3, 0.3, 0.5], colour = [0.3, 0.3, 0.3] },
  { kind = "lamp", at = [10.5, 8.0], size = [0.4, 0.4, 1.6], colour = [0.9, 0.9, 0.8] },
  { kind = "person", at = [1.0, 5.0], size = [0.5, 0.3, 1.75], colour = [0.2, 0.2, 0.5] },
  { kind = "partition", at = [6.0, 3.0], size = [4.0, 0.15, 2.8], colour = [0.8, 0.8, 0.8] },
  { kind = "doorway", at = [8.5, 3.0], size = [1.0, 0.15, 2.05], colour = [0.8, 0.8, 0.8] },
  { kind = "chair", at = [10.0, 5.0], size = [0.45, 0.45, 0.9], colour = [0.6, 0.2, 0.2], facing = "west" },
]
"#,
    )
    .unwrap()
}

#[test]
fn contacts_name_what_was_hit_by_kind() {
    let room = kinds_room();
    let w = World::new(&room);
    let hit = |x: f64, y: f64, z: f64| w.contact_kind(&body([x, y, z], 0.0)).map(|k| k.name());
    assert_eq!(hit(1.0, 8.0, 1.79).as_deref(), Some("shelf"));
    assert_eq!(hit(4.0, 8.0, 0.2).as_deref(), Some("sofa"));
    assert_eq!(hit(7.0, 8.0, 0.74).as_deref(), Some("desk"));
    assert_eq!(hit(9.0, 8.0, 0.3).as_deref(), Some("bin"));
    assert_eq!(hit(10.5, 8.0, 1.5).as_deref(), Some("lamp"));
    assert_eq!(hit(1.0, 5.0, 1.1).as_deref(), Some("person"));
    assert_eq!(hit(5.0, 3.0, 1.0).as_deref(), Some("partition wall"));
    assert_eq!(hit(8.5, 3.0, 2.3).as_deref(), Some("doorway"));
    assert_eq!(hit(8.5, 3.0, 1.0), None, "the opening is open");
    assert_eq!(hit(10.0, 5.0, 0.46).as_deref(), Some("chair"));
    assert_eq!(hit(11.9, 1.0, 1.0).as_deref(), Some("east wall"));
    // Between a shelf's boards, a lamp's pole and shade, a person's head.
    assert_eq!(hit(1.0, 8.0, 2.2), None, "above the shelf");
    assert_eq!(hit(10.5, 8.0, 0.3).as_deref(), Some("lamp"), "its pole");
    assert_eq!(w.kind_of(Contact::Obstacle(99)), None);
    // Facing east, the desk's top spans x 6.475..7.225, its chair x
    // 7.075..7.525 with the back at its east edge: a small probe at x 7.35
    // meets the chair's seat, and nothing at the top's height.
    let small = |x: f64, z: f64| {
        w.contact_kind(&Body {
            half_side: 0.1,
            ..body([x, 8.0, z], 0.0)
        })
    };
    let desk = Some(ContactKind::Obstacle(ObstacleKind::Desk));
    assert_eq!(small(7.35, 0.47), desk, "its chair's seat");
    assert_eq!(small(7.35, 0.74), None, "no top over the chair");
    assert_eq!(small(7.1, 0.74), desk, "the top");
    assert_eq!(small(7.5, 0.8), desk, "the chair's back");
}

#[test]
fn interior_walls_are_drawn_as_walls() {
    let room = kinds_room();
    let w = World::new(&room);
    // Looking south at the partition from 1 m away, low (skirting) and high.
    let hit = w.cast([5.0, 4.0, 1.0], [0.0, -1.0, 0.0]);
    assert_eq!(hit.surface, Surface::Partition([0.8, 0.8, 0.8]));
    assert!((hit.t - (4.0 - 3.075)).abs() < 1e-9, "{}", hit.t);
    // Through the doorway the ray goes on to the south wall.
    let through = w.cast([8.5, 4.0, 1.0], [0.0, -1.0, 0.0]);
    assert_eq!(through.surface, Surface::Wall(2));
    let r = crate::scene::render::render_front(
        &room,
        &w,
        &crate::scene::path::Pose {
            x: 5.0,
            y: 6.5,
            height: 1.0,
            yaw_deg: 180.0,
            attitude: Default::default(),
        },
        (64, 36),
        1,
        1,
    );
    // The bottom rows see the floor, the top rows the partition.
    assert!(r.1[(35 * 64)..].iter().all(|&l| l == 255));
    assert!(r.1[..64].iter().all(|&l| l == 0));
}

#[test]
fn walkers_walk_to_and_fro() {
    let mut room = kinds_room();
    room.walkers.push(crate::scene::walkers::Walker {
        from: [2.0, 1.5],
        to: [6.0, 1.5],
        speed: 1.0,
        height: 1.75,
        colour: [0.3, 0.3, 0.6],
    });
    assert_eq!(room.validate(), Ok(()));
    let text = toml::to_string(&room).unwrap();
    assert_eq!(Room::parse(&text), Ok(room.clone()));
    let n = room.obstacles.len();
    let at = |t: f64| World::new(&room.at(t));
    let probe = body([4.0, 1.5, 1.2], 0.0);
    assert_eq!(at(0.0).contact(&probe), None);
    assert_eq!(at(2.0).contact(&probe), Some(Contact::Obstacle(n)));
    assert_eq!(
        at(2.0).contact_kind(&probe),
        Some(ContactKind::Obstacle(ObstacleKind::Person))
    );
    // Out 4 s, back: at 5 s it is 1 m short of the far end, walking west.
    let (p, facing) = room.walkers[0].position(5.0);
    assert!((p[0] - 5.0).abs() < 1e-12 && p[1] == 1.5, "{p:?}");
    assert_eq!(facing, crate::scene::room::Facing::West);
    assert_eq!(room.walkers[0].position(8.0).0, [2.0, 1.5]);
    assert_eq!(room.at(3.0).obstacles.len(), n + 1);
    assert_eq!(
        World::new(&room).contact(&probe),
        None,
        "walkers only through Room::at"
    );
}

#[test]
fn fields_of_the_new_parts_that_mean_nothing_are_named() {
    let base = toml::to_string(&kinds_room()).unwrap();
    let mut bad = kinds_room();
    bad.walls.windows[0].wall = "up".into();
    assert!(bad
        .validate()
        .unwrap_err()
        .contains("walls.windows[0].wall"));
    let mut bad = kinds_room();
    bad.floor.rugs[0].at = [50.0, 1.0];
    assert!(bad.validate().unwrap_err().contains("floor.rugs[0]"));
    let mut bad = kinds_room();
    bad.obstacles[7].size[2] = 2.8;
    assert!(bad.validate().unwrap_err().contains("obstacles[7].size"));
    let mut bad = kinds_room();
    bad.walls.pictures[0].z = f64::NAN;
    assert!(bad.validate().unwrap_err().contains("walls.pictures[0]"));
    let mut bad = kinds_room();
    bad.walkers.push(crate::scene::walkers::Walker {
        from: [1.0, 1.0],
        to: [2.0, 1.0],
        speed: 9.0,
        height: 1.7,
        colour: [0.5; 3],
    });
    assert!(bad.validate().unwrap_err().contains("walkers[0].speed"));
    let err = Room::parse(&base.replace("kind = \"sofa\"", "kind = \"throne\"")).unwrap_err();
    assert!(err.contains("throne"), "{err}");
    let err = Room::parse(&base.replace("facing = \"east\"", "facing = \"up\"")).unwrap_err();
    assert!(err.contains("up"), "{err}");
    assert!(Layout::parse("maze").unwrap_err().contains("maze"));
    for l in Layout::ALL {
        assert_eq!(Layout::parse(l.name()), Ok(l));
    }
}

#[test]
fn a_walk_through_walled_layouts_stays_clear_and_goes_somewhere() {
    use crate::scene::path::{poses, PathKind};
    for (seed, layout, room) in v2_rooms().filter(|r| r.1 != Layout::Room) {
        let world = World::new(&room);
        let walk = poses(&room, PathKind::Walk, 12, 0.5);
        for p in &walk {
            assert_eq!(
                world.contact(&body([p.x, p.y, p.height], 0.0)),
                None,
                "{layout:?} seed {seed}: {p:?}"
            );
        }
        assert!(
            walk[11].y - walk[0].y > 1.0,
            "{layout:?} seed {seed}: {walk:?}"
        );
    }
}
