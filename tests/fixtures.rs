//! The committed fixtures are what the generator makes today, byte for byte.

use groundseg::synth::{scene, Floor, FIXTURE_BOTTOM, FIXTURE_FRONT, FIXTURE_SEED};
use groundseg::Frame;
use std::path::Path;

#[test]
fn committed_fixtures_are_reproduced() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    for floor in Floor::ALL {
        let s = scene(floor, FIXTURE_SEED, FIXTURE_FRONT, FIXTURE_BOTTOM);
        let dir = root.join(floor.name());
        let front = Frame::load(&dir.join("front/000001.png")).unwrap();
        let bottom = Frame::load(&dir.join("bottom/000001.png")).unwrap();
        let label = image::open(dir.join("label/000001.png"))
            .unwrap()
            .to_luma8();
        assert!(
            front == s.front,
            "{}: front differs from a fresh render (run `groundseg fixtures`)",
            floor.name()
        );
        assert!(
            bottom == s.bottom,
            "{}: bottom differs from a fresh render",
            floor.name()
        );
        assert_eq!(
            label.as_raw(),
            &s.label,
            "{}: label differs from a fresh render",
            floor.name()
        );
    }
}

#[test]
fn labels_follow_the_geometry() {
    // Just below the frame's bottom edge centre is floor; the top row is wall.
    let (w, h) = FIXTURE_FRONT;
    for floor in Floor::ALL {
        let s = scene(floor, FIXTURE_SEED, FIXTURE_FRONT, FIXTURE_BOTTOM);
        assert_eq!(
            s.label[((h - 1) * w + w / 2) as usize],
            255,
            "{}",
            floor.name()
        );
        assert!(
            s.label[..w as usize].iter().all(|&l| l == 0),
            "{}",
            floor.name()
        );
        assert_eq!(
            scene(floor, FIXTURE_SEED, FIXTURE_FRONT, FIXTURE_BOTTOM).front,
            s.front,
            "deterministic"
        );
    }
}
