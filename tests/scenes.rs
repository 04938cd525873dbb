//! The renderer and the dataset layout: labels that match the geometry,
//! determinism, the loader reading back what `scene` writes, and the
//! loader's errors on broken datasets.

use groundseg::camera::{Attitude, FRONT};
use groundseg::dataset::Dataset;
use groundseg::scene::geometry::World;
use groundseg::scene::path::{PathKind, Pose};
use groundseg::scene::render::render;
use groundseg::scene::room::{Rgb, Room};
use groundseg::scene::{write_sequence, SceneSpec};
use std::path::PathBuf;

fn empty_room() -> Room {
    toml::from_str(
        r#"
        size = [6.0, 30.0, 3.0]
        [floor]
        kind = "linoleum"
        colour = [0.4, 0.3, 0.2]
        [walls]
        colours = [[0.9, 0.9, 0.9]]
        [[lights]]
        at = [3.0, 5.0, 2.9]
        intensity = 2.0
        "#,
    )
    .unwrap()
}

/// The walk through the version-1 room of `seed`, a 64x36 bottom camera.
fn seeded_walk(seed: u64, frames: u32, height: f64, front: (u32, u32), tilt: f64) -> SceneSpec {
    SceneSpec {
        room: Room::from_seed(seed),
        seed,
        frames,
        height,
        path: PathKind::Walk,
        front_size: front,
        bottom_size: (64, 36),
        tilt_deg: tilt,
    }
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-scenes-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn labels_follow_the_geometry() {
    let room = empty_room();
    let world = World::new(&room);
    let pose = Pose {
        x: 3.0,
        y: 1.0,
        height: 0.5,
        yaw_deg: 0.0,
        attitude: Default::default(),
    };
    let (w, h) = (640u32, 360u32);
    let r = render(&room, &world, &pose, (w, h), (640, 360), 1, 1);
    let focal = FRONT.focal_px(w);
    // A pixel centre k rows below the horizon meets the floor 0.5 * focal / k
    // metres ahead: row h/2 + 10 (k = 10.5) is 19.9 m ahead, inside the 30 m room;
    // the row above the horizon is not floor.
    let label = |x: u32, y: u32| r.label[(y * w + x) as usize];
    assert_eq!(label(w / 2, h / 2 + 10), 255);
    assert_eq!(label(w / 2, h / 2 - 1), 0);
    assert_eq!(label(w / 2, h - 1), 255);
    assert!((0.5 * focal / 10.5) < 29.0 && (0.5 * focal / 10.5) > 19.0);
    // An obstacle straight ahead: a box 3 m ahead, 1 m tall, hides the floor behind it.
    let mut with_box = room.clone();
    with_box.obstacles.push(groundseg::scene::room::Obstacle {
        kind: groundseg::scene::room::ObstacleKind::Box,
        at: [3.0, 4.0],
        size: [0.6, 0.6, 1.0],
        colour: [0.1, 0.2, 0.8] as Rgb,
        facing: Default::default(),
    });
    let r2 = render(
        &with_box,
        &World::new(&with_box),
        &pose,
        (w, h),
        (640, 360),
        1,
        1,
    );
    let label2 = |x: u32, y: u32| r2.label[(y * w + x) as usize];
    // The box's foot is at 2.7 m: row h/2 + 0.5 * focal / 2.7 = 180 + 77 is its bottom edge;
    // rows just above it (the box face) are obstacle, rows below are floor in front of it.
    let foot = (h as f64 / 2.0 + 0.5 * focal / 2.7) as u32;
    assert_eq!(label2(w / 2, foot - 3), 0);
    assert_eq!(label2(w / 2, foot + 3), 255);
    assert_eq!(
        label2(w / 2, h / 2 + 10),
        0,
        "the floor 20 m ahead is now hidden"
    );
    // The bottom camera sees the floor only: its centre is floor-coloured (reddish brown).
    let [rr, _, bb] = groundseg::frame::unpack(r.bottom.pixels[(180 * 640 + 320) as usize]);
    assert!(rr > bb, "bottom centre {rr} vs {bb}");
}

/// The topmost floor row of column `x` of a label.
fn first_floor_row(label: &[u8], (w, h): (u32, u32), x: u32) -> Option<u32> {
    (0..h).find(|&y| label[(y * w + x) as usize] == 255)
}

#[test]
fn the_body_fixed_camera_moves_the_horizon_by_the_rows_the_intrinsics_predict() {
    // The floor meets the far wall 29 m ahead of a camera 0.5 m up: a
    // depression of atan(0.5 / 29) below the horizon. Pitched by θ (nose
    // down negative), that line is at row h/2 + f·tan(depression + θ).
    let room = empty_room();
    let world = World::new(&room);
    let size = (320u32, 180u32);
    let f = FRONT.focal_px(size.0);
    let depression = (0.5f64 / 29.0).atan();
    let mut rows = Vec::new();
    for pitch in [0.0, -0.21, -0.1, 0.08] {
        let pose = Pose {
            x: 3.0,
            y: 1.0,
            height: 0.5,
            yaw_deg: 0.0,
            attitude: Attitude { pitch, roll: 0.0 },
        };
        let r = render(&room, &world, &pose, size, (160, 120), 1, 1);
        let got = first_floor_row(&r.label, size, size.0 / 2).unwrap() as f64;
        // The first pixel centre (row + 0.5) at or below the line.
        let line = size.1 as f64 / 2.0 + f * (depression + pitch).tan();
        let want = (line - 0.5).ceil();
        assert!(
            (got - want).abs() <= 1.0,
            "pitch {pitch}: row {got}, predicted {want}"
        );
        let horizon = FRONT.horizon_row(size, pose.attitude, 160.0).unwrap();
        assert!(got > horizon, "pitch {pitch}: floor above the horizon");
        rows.push(got);
    }
    // Full forward stick (12 degrees nose down) lifts the line by about 44 rows at 320x180.
    assert!((rows[0] - rows[1] - 44.0).abs() <= 2.0, "{rows:?}");
    // Rolled right, the left side of the line is lower than the right.
    let rolled = Pose {
        x: 3.0,
        y: 1.0,
        height: 0.5,
        yaw_deg: 0.0,
        attitude: Attitude {
            pitch: 0.0,
            roll: 0.15,
        },
    };
    let r = render(&room, &world, &rolled, size, (160, 120), 1, 1);
    let left = first_floor_row(&r.label, size, 100).unwrap();
    let right = first_floor_row(&r.label, size, 220).unwrap();
    let want = 120.0 * 0.15f64.tan();
    assert!(
        ((left - right) as f64 - want).abs() <= 2.0,
        "{left} {right} {want}"
    );
}

#[test]
fn same_room_seed_and_path_give_same_bytes() {
    let room = Room::from_seed(7);
    assert_eq!(room, Room::from_seed(7));
    assert_ne!(room, Room::from_seed(8));
    let world = World::new(&room);
    let pose = Pose {
        x: 2.0,
        y: 2.0,
        height: 1.5,
        yaw_deg: 30.0,
        attitude: Default::default(),
    };
    let a = render(&room, &world, &pose, (320, 180), (320, 180), 7, 99);
    let b = render(&room, &world, &pose, (320, 180), (320, 180), 7, 99);
    assert!(a.front == b.front && a.bottom == b.bottom && a.label == b.label);
    let c = render(&room, &world, &pose, (320, 180), (320, 180), 7, 100);
    assert!(
        a.front != c.front,
        "the sensor noise changes from frame to frame"
    );
}

#[test]
fn scene_command_writes_a_dataset_the_loader_reads() {
    let out = temp("cli");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_groundseg"))
        .args([
            "scene",
            "--seed",
            "1",
            "--frames",
            "3",
            "--front-size",
            "160x90",
            "--bottom-size",
            "160x90",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = Dataset::open(&out).unwrap();
    assert_eq!(d.sequences.len(), 1);
    let s = &d.sequences[0];
    assert_eq!(s.frames.len(), 3);
    let table = s.table.clone().unwrap();
    assert_eq!(table.header[0], "frame");
    assert_eq!(table.rows.len(), 3);
    let f = s.load(2).unwrap();
    assert_eq!((f.front.width, f.front.height), (160, 90));
    let label = f.label.unwrap();
    assert!(
        label.iter().all(|&l| l == 0 || l == 255) && label.contains(&255) && label.contains(&0)
    );
    assert!(f.bottom.is_some());
}

#[test]
fn loader_errors_name_the_file() {
    let spec = seeded_walk(3, 2, 0.5, (64, 36), 0.0);
    let base = temp("broken");
    write_sequence(&spec, &base.join("good"), |_| {}).unwrap();
    let d = Dataset::open(&base).unwrap();
    assert_eq!(d.sequences[0].name, "good");

    // A label with no front frame.
    let orphan = base.join("good/label/000009.png");
    std::fs::copy(base.join("good/label/000001.png"), &orphan).unwrap();
    let e = Dataset::open(&base).unwrap_err().to_string();
    assert!(e.contains("000009.png") && e.contains("no front"), "{e}");
    std::fs::remove_file(&orphan).unwrap();

    // A label of the wrong size, and one that is not 8-bit grey.
    let label = base.join("good/label/000002.png");
    image::GrayImage::new(10, 10).save(&label).unwrap();
    let e = Dataset::open(&base).unwrap().sequences[0]
        .load(1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("000002.png") && e.contains("10x10"), "{e}");
    image::RgbImage::new(64, 36).save(&label).unwrap();
    let e = Dataset::open(&base).unwrap().sequences[0]
        .load(1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("000002.png") && e.contains("8-bit grey"), "{e}");

    // An unreadable front image.
    std::fs::write(base.join("good/front/000001.png"), b"junk").unwrap();
    let e = Dataset::open(&base).unwrap().sequences[0]
        .load(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("front/000001.png"), "{e}");

    // No sequences at all; a missing folder.
    let empty = temp("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(Dataset::open(&empty)
        .unwrap_err()
        .to_string()
        .contains("no sequence"));
    assert!(Dataset::open(&empty.join("nope"))
        .unwrap_err()
        .to_string()
        .contains("no such dataset"));

    // A room file with a bad field.
    let room = empty.join("room.toml");
    std::fs::write(&room, "size = [0.5, 3.0, 3.0]\n[floor]\nkind = \"carpet\"\ncolour = [0.1, 0.1, 0.1]\n[walls]\ncolours = [[1.0, 1.0, 1.0]]\n[[lights]]\nat = [1.0, 1.0, 2.0]\nintensity = 1.0\n").unwrap();
    let e = Room::load(&room).unwrap_err().to_string();
    assert!(e.contains("room.toml") && e.contains("size"), "{e}");
}

#[test]
fn the_scan_ranges_a_rendered_wall_within_a_tenth_level_and_tilted() {
    // The far wall 3.5 m ahead of a camera 0.8 m up; the renderer's label
    // (the floor as a perfect mask) through the station's scan.
    use groundseg::avoid::{FloorProfile, Scan};
    let mut room = empty_room();
    room.size = [6.0, 4.5, 3.0];
    let world = World::new(&room);
    let size = (320u32, 180u32);
    for (pitch, roll) in [
        (0.0, 0.0),
        (-0.1, 0.0),
        (-0.21, 0.0),
        (0.08, 0.0),
        (-0.1, 0.1),
    ] {
        let pose = Pose {
            x: 3.0,
            y: 1.0,
            height: 0.8,
            yaw_deg: 0.0,
            attitude: Attitude { pitch, roll },
        };
        let r = render(&room, &world, &pose, size, (160, 120), 1, 1);
        let floor: Vec<u8> = r
            .label
            .iter()
            .map(|&v| if v == 255 { 255 } else { 0 })
            .collect();
        let nav = groundseg::nav::navigate(&floor, size.0, size.1, &Default::default());
        let profile = FloorProfile::of_region(&nav.region_mask, size.0, size.1);
        let scan = Scan::of(&profile, &FRONT, pose.attitude, pose.height);
        for ray in scan.rays.iter().filter(|r| r.bearing.abs() < 0.3) {
            // The wall is the line forward = 3.5 m: at bearing b it is 3.5 / cos b away.
            let want = 3.5 / ray.bearing.cos();
            assert!(!ray.open, "pitch {pitch} roll {roll}: {ray:?}");
            assert!(
                (ray.range - want).abs() <= 0.1 * want,
                "pitch {pitch} roll {roll}: {:.2} m at {:.2} rad, the wall at {want:.2} m",
                ray.range,
                ray.bearing
            );
        }
    }
}

#[test]
fn a_tilted_scene_gives_its_angles_and_no_floor_above_their_horizon() {
    let spec = seeded_walk(11, 6, 0.8, (160, 90), 20.0);
    let dir = temp("tilted");
    write_sequence(&spec, &dir, |_| {}).unwrap();
    let d = Dataset::open(&dir).unwrap();
    let seq = &d.sequences[0];
    let (mut tilted, mut with_floor) = (0, 0);
    for i in 0..seq.frames.len() {
        let f = seq.load(i).unwrap();
        let a = f.front.attitude.expect("frames.csv gives the angles");
        assert!(a.pitch.abs() <= 20f64.to_radians() && a.roll.abs() <= 20f64.to_radians());
        tilted += (a.pitch.abs() > 1f64.to_radians() || a.roll.abs() > 1f64.to_radians()) as usize;
        // The label's floor lies below the horizon the read-back angles
        // give (within the pixel the label's ray and the centre share).
        let label = f.label.unwrap();
        let (w, h) = (f.front.width, f.front.height);
        for x in 0..w {
            let horizon = FRONT.horizon_row((w, h), a, x as f64 + 0.5).unwrap();
            for y in 0..h {
                if label[(y * w + x) as usize] == 255 {
                    assert!(
                        y as f64 + 1.0 >= horizon,
                        "frame {i}: floor at ({x}, {y}) above the horizon {horizon}"
                    );
                }
            }
        }
        with_floor += label.contains(&255) as usize;
    }
    assert!(tilted >= 4, "the frames are tilted");
    assert!(with_floor >= 4, "the frames see floor: {with_floor} of 6");
    // At tilt 0 every frame is level, and frames.csv says so.
    let level = SceneSpec {
        tilt_deg: 0.0,
        ..spec.clone()
    };
    write_sequence(&level, &dir, |_| {}).unwrap();
    let d = Dataset::open(&dir).unwrap();
    assert!(d.sequences[0]
        .attitudes
        .values()
        .all(|a| *a == Attitude::default()));
    let bad = SceneSpec {
        tilt_deg: 31.0,
        ..spec
    };
    let e = write_sequence(&bad, &temp("tilt-bad"), |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("tilt"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
