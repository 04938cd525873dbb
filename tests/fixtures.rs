//! The committed default scenes are what the renderer makes today, byte for
//! byte (regenerate with `cargo run --release -- fixtures`).

use groundseg::scene::{write_sequence, SceneSpec, DEFAULT_SCENES};
use std::path::Path;

#[test]
fn committed_scenes_are_reproduced() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let tmp = std::env::temp_dir().join(format!("groundseg-fixtures-{}", std::process::id()));
    for (name, height) in DEFAULT_SCENES {
        let spec = SceneSpec::default_scene(&root.join("rooms"), name, height).unwrap();
        let fresh = tmp.join(name);
        write_sequence(&spec, &fresh, |_| {}).unwrap();
        let committed = root.join("scenes").join(name);
        let mut files = vec!["frames.csv".to_string(), "room.toml".to_string()];
        for sub in ["front", "bottom", "label"] {
            for k in 1..=spec.frames {
                files.push(format!("{sub}/{k:06}.png"));
            }
        }
        for f in files {
            let a = std::fs::read(committed.join(&f)).unwrap_or_else(|e| panic!("{name}/{f}: {e}"));
            let b = std::fs::read(fresh.join(&f)).unwrap();
            assert!(
                a == b,
                "{name}/{f} differs from a fresh render (run `groundseg fixtures`)"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
