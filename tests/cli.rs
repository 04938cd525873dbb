//! The command line as a user meets it: the fixtures segment on both
//! backends into identical files, and bad input gets one clear error line,
//! a non-zero exit and no panic.

use crate::support::gpu_engine;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn groundseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_groundseg"))
        .args(args)
        .output()
        .expect("run groundseg")
}

/// `segment` on the CPU backend: front, bottom, mask path, then extra arguments.
fn segment_cpu(front: &str, bottom: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "segment",
        "--front",
        front,
        "--bottom",
        bottom,
        "--backend",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    groundseg(&args)
}

fn fixture(scene: &str, what: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/scenes")
        .join(scene)
        .join(what)
        .join("000001.png")
        .display()
        .to_string()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Asserts a run failed with an error line containing `needle`, without a panic.
fn assert_clean_failure(o: &Output, needle: &str) {
    let err = stderr(o);
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr: {err}"
    );
    assert!(!err.contains("panicked"), "panic: {err}");
    assert!(err.contains(needle), "stderr lacks `{needle}`: {err}");
}

#[test]
fn gpu_and_cpu_masks_are_identical_files() {
    if gpu_engine(groundseg::Params::default()).is_none() {
        return;
    }
    let dir = temp_dir("same-mask");
    for method in ["hsv-outlier", "laws-distance", "edges-outlier"] {
        let mut files = vec![];
        for backend in ["cpu", "gpu"] {
            let mask = dir.join(format!("{method}-{backend}.png"));
            let over = dir.join(format!("{method}-{backend}-overlay.png"));
            let o = groundseg(&[
                "segment",
                "--front",
                &fixture("dark-carpet", "front"),
                "--bottom",
                &fixture("dark-carpet", "bottom"),
                "--method",
                method,
                "--backend",
                backend,
                "--out",
                mask.to_str().unwrap(),
                "--overlay",
                over.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{backend}: {}", stderr(&o));
            files.push((std::fs::read(&mask).unwrap(), std::fs::read(&over).unwrap()));
        }
        assert!(
            files[0] == files[1],
            "{method}: the CPU and GPU files differ"
        );
    }
}

#[test]
fn missing_and_unreadable_files_are_named() {
    let dir = temp_dir("bad-files");
    let out = dir.join("m.png");
    let o = segment_cpu(
        "/no/such/front.png",
        &fixture("dark-carpet", "bottom"),
        &out,
        &[],
    );
    assert_clean_failure(&o, "/no/such/front.png");
    let junk = dir.join("junk.png");
    std::fs::write(&junk, b"not a png at all").unwrap();
    let o = segment_cpu(
        junk.to_str().unwrap(),
        &fixture("dark-carpet", "bottom"),
        &out,
        &[],
    );
    assert_clean_failure(&o, "junk.png");
    // A PNG header claiming 0 x 0 pixels.
    let empty = dir.join("empty.png");
    let mut png = vec![
        0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, b'I', b'H', b'D', b'R',
    ];
    png.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0, 0, 0, 0, 0]);
    std::fs::write(&empty, &png).unwrap();
    let o = segment_cpu(
        empty.to_str().unwrap(),
        &fixture("dark-carpet", "bottom"),
        &out,
        &[],
    );
    assert_clean_failure(&o, "empty.png");
    assert!(!out.exists(), "nothing is written on failure");
}

#[test]
fn grey_rgba_and_16_bit_images_are_converted() {
    let dir = temp_dir("convert");
    let front = groundseg::Frame::load(Path::new(&fixture("dark-carpet", "front")))
        .unwrap()
        .to_rgb();
    let grey = image::DynamicImage::ImageRgb8(front.clone()).to_luma8();
    let rgba = image::DynamicImage::ImageRgb8(front.clone()).to_rgba8();
    let deep = image::DynamicImage::ImageRgb8(front).to_rgb16();
    grey.save(dir.join("grey.png")).unwrap();
    rgba.save(dir.join("rgba.png")).unwrap();
    deep.save(dir.join("deep.png")).unwrap();
    for name in ["grey.png", "rgba.png", "deep.png"] {
        let out = dir.join(format!("mask-{name}"));
        let o = segment_cpu(
            dir.join(name).to_str().unwrap(),
            dir.join("rgba.png").to_str().unwrap(),
            &out,
            &[],
        );
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let mask = image::open(&out).unwrap();
        assert_eq!((mask.width(), mask.height()), (320, 180));
    }
}

#[test]
fn bad_parameters_are_named() {
    let dir = temp_dir("bad-params");
    let out = dir.join("m.png");
    for (text, needle) in [
        ("window = 16", "`window`"),
        ("window = 33", "`window`"),
        ("bins = 1", "`bins`"),
        ("bins = 40", "`bins`"),
        ("bottom_history = 0", "`bottom_history`"),
        ("[distance]\nhsv = [1.0, 3.0, 1.0]", "distance.hsv[1]"),
        ("windw = 15", "windw"),
    ] {
        let p = dir.join("p.toml");
        std::fs::write(&p, text).unwrap();
        let o = segment_cpu(
            &fixture("dark-carpet", "front"),
            &fixture("dark-carpet", "bottom"),
            &out,
            &["--params", p.to_str().unwrap()],
        );
        assert_clean_failure(&o, needle);
        assert_eq!(
            stderr(&o).trim().lines().count(),
            1,
            "one error line: {}",
            stderr(&o)
        );
    }
}

#[test]
fn unknown_method_and_no_bottom() {
    let o = segment_cpu(
        &fixture("dark-carpet", "front"),
        &fixture("dark-carpet", "bottom"),
        Path::new("/tmp/x.png"),
        &["--method", "magic"],
    );
    assert_clean_failure(&o, "hsv-outlier");
    let o = groundseg(&[
        "segment",
        "--front",
        &fixture("dark-carpet", "front"),
        "--backend",
        "cpu",
        "--out",
        "/tmp/x.png",
    ]);
    assert_clean_failure(&o, "--bottom");
}

#[test]
fn oversized_frames_are_refused() {
    let err = groundseg::plan::check_size(4097, 10)
        .unwrap_err()
        .to_string();
    assert!(err.contains("4097x10"), "{err}");
    assert!(groundseg::plan::check_size(10, 4097).is_err());
    assert!(groundseg::plan::check_size(4096, 4096).is_ok());
    assert!(groundseg::plan::check_size(4096, 2160).is_ok());
    assert!(groundseg::plan::check_size(0, 5).is_err());
}

#[test]
fn segment_help_names_every_method() {
    let o = groundseg(&["segment", "--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout).replace(['\n', ' '], "");
    for m in groundseg::Method::all() {
        assert!(help.contains(m.name()), "`segment --help` omits {m}");
    }
}

#[test]
fn sim_shards_merge_into_the_report_of_one_run() {
    let d = temp_dir("sim-shards");
    let sim = |extra: &[&str], out: &Path| {
        let mut args = vec![
            "sim",
            "--rooms",
            "3",
            "--seconds",
            "4",
            "--seed",
            "7",
            "--size",
            "160x90",
            "--method",
            "truth",
            "--engine-ms",
            "40",
            "--force",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = groundseg(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let whole = sim(&["--jobs", "1"], &d.join("whole"));
    assert!(whole.contains("x real time"), "{whole}");
    sim(&["--shard", "0/2"], &d.join("s0"));
    sim(&["--shard", "1/2", "--jobs", "2"], &d.join("s1"));
    let o = groundseg(&[
        "sim-merge",
        d.join("s0").to_str().unwrap(),
        d.join("s1").to_str().unwrap(),
        "--out",
        d.join("merged").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let load = |dir: &str| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(dir).join("sim.json")).unwrap())
                .unwrap();
        v["wall_seconds"] = 0.into();
        for r in v["rooms"].as_array_mut().unwrap() {
            r["summary"]["wall_seconds"] = 0.into();
        }
        v
    };
    assert_eq!(load("merged"), load("whole"));
    for k in 0..3 {
        let room = format!("room-{k:03}/summary.json");
        assert!(d.join("merged").join(&room).is_file(), "{room}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
