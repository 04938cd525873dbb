//! A battery of bad inputs, as a careful new user and an adversarial
//! tester would try them, against every subcommand that reads files or
//! writes them. Each case asserts the exit code, that the message names the
//! file or field, that nothing panicked or hung, and that no file on disk
//! was lost. Classes: sizes and counts bounded before any work; image
//! files (headers over the bounds, FIFOs, folders, truncation); outputs
//! never destroyed (an output that is an input, a wrong format, a foreign
//! folder, an earlier longer output); numbers that mean nothing (no
//! reference, 0/1 labels, labels of one class, calibration on nothing);
//! unusable frames skipped and named, never the end of a run; fields
//! validated where they are read (rooms, parameters, pilots, tables);
//! names that reach HTML and CSV.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Bad inputs tried so far (printed by the last test to finish).
static TRIED: AtomicUsize = AtomicUsize::new(0);

/// No bad input may take longer than this: a hang fails the test.
const LIMIT: Duration = Duration::from_secs(120);

fn run(args: &[&str]) -> Output {
    TRIED.fetch_add(1, Ordering::SeqCst);
    let mut child = Command::new(env!("CARGO_BIN_EXE_groundseg"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run groundseg");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            panic!("groundseg {args:?} hung (over {LIMIT:?})");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// Prints how many bad inputs the suite has tried so far (with
/// `--test-threads=1` the last line is the suite's total).
fn tally(test: &str) {
    println!(
        "{test}: bad inputs tried so far {}",
        TRIED.load(Ordering::SeqCst)
    );
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Asserts a clean failure (exit 1, no panic) whose output names every needle.
fn fails(o: &Output, needles: &[&str]) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(1), "expected exit 1: {t}");
    assert!(!t.contains("panicked"), "panic: {t}");
    for n in needles {
        assert!(t.contains(n), "`{n}` not in: {t}");
    }
}

fn succeeds(o: &Output) -> String {
    let t = text(o);
    assert!(o.status.success(), "expected success: {t}");
    t
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

/// A copy of a fixture scene (8 labelled 320x180 frames with bottoms).
fn scene_copy(dir: &Path, name: &str) -> PathBuf {
    let d = dir.join(name);
    copy_dir(&fixtures().join("dark-carpet"), &d);
    d
}

/// Every file under a folder with its bytes, to show nothing changed.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if d.is_file() {
            out.push((d.clone(), std::fs::read(&d).unwrap()));
            continue;
        }
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let kind = std::fs::symlink_metadata(&p).unwrap().file_type();
            if kind.is_dir() || kind.is_file() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

fn grey_png(path: &Path, w: u32, h: u32, value: u8) {
    image::GrayImage::from_pixel(w, h, image::Luma([value]))
        .save(path)
        .unwrap();
}

fn rgb_png(path: &Path, w: u32, h: u32) {
    image::RgbImage::from_pixel(w, h, image::Rgb([90, 80, 70]))
        .save(path)
        .unwrap();
}

/// A PNG whose header says `w`x`h` (1-bit grey) and whose data is a few
/// kilobytes of compressed zeros: a decompression bomb for any loader that
/// decodes before it checks.
fn bomb_png(path: &Path, w: u32, h: u32) {
    let mut f = std::fs::File::create(path).unwrap();
    let enc = png_header_only(w, h);
    std::io::Write::write_all(&mut f, &enc).unwrap();
}

fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    fn crc(data: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in data {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut v = (data.len() as u32).to_be_bytes().to_vec();
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        v.extend_from_slice(&body);
        v.extend_from_slice(&crc(&body).to_be_bytes());
        v
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[1, 0, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    out.extend(chunk(b"IHDR", &ihdr));
    // A stored (uncompressed) zlib stream of one empty row: the decoder
    // runs out of data long before the size it was promised.
    out.extend(chunk(
        b"IDAT",
        &[0x78, 0x01, 0x01, 0x01, 0x00, 0xFE, 0xFF, 0x00, 0, 0, 0, 1],
    ));
    out.extend(chunk(b"IEND", &[]));
    out
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo {path:?}");
}

/// `segment` on the fast CPU path: front, bottom, mask, then more arguments.
fn segment(front: &str, bottom: &str, out: &str, extra: &[&str]) -> Output {
    let mut a = vec!["segment", "--front", front, "--bottom", bottom];
    a.extend_from_slice(&["--backend", "cpu", "--out", out]);
    a.extend_from_slice(extra);
    run(&a)
}

/// `eval` of a dataset on the fast CPU path into a report, then more arguments.
fn eval(dataset: &str, out: &str, extra: &[&str]) -> Output {
    let mut a = vec![
        "eval",
        "--dataset",
        dataset,
        "--backend",
        "cpu",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    run(&a)
}

/// `calibrate` of a dataset into a parameter file, then more arguments.
fn calibrate(dataset: &str, out: &str, extra: &[&str]) -> Output {
    let mut a = vec!["calibrate", "--dataset", dataset, "--out", out];
    a.extend_from_slice(extra);
    run(&a)
}

/// `scene` of a small generated room (seed 2, 32x18) into `out`.
fn tiny_scene(out: &str, frames: &str) -> Output {
    run(&[
        "scene",
        "--seed",
        "2",
        "--frames",
        frames,
        "--front-size",
        "32x18",
        "--bottom-size",
        "32x18",
        "--out",
        out,
    ])
}

fn front(scene: &Path) -> PathBuf {
    scene.join("front/000001.png")
}

fn bottom(scene: &Path) -> PathBuf {
    scene.join("bottom/000001.png")
}

#[test]
fn sizes_and_counts_are_bounded_before_any_work() {
    let d = temp("sizes");
    for size in [
        "0x0",
        "65536x65537",
        "99999x99999",
        "20000x20000",
        "4097x8",
        "12",
        "axb",
    ] {
        fails(
            &run(&[
                "bench",
                "--size",
                size,
                "--backends",
                "cpu",
                "--frames",
                "3",
            ]),
            &["size"],
        );
    }
    let out = d.join("s");
    for frames in ["4294967295", "0", "100001"] {
        fails(
            &run(&[
                "scene",
                "--seed",
                "1",
                "--frames",
                frames,
                "--front-size",
                "8x8",
                "--bottom-size",
                "8x8",
                "--out",
                s(&out),
            ]),
            &["frames"],
        );
    }
    fails(
        &run(&[
            "scene",
            "--seed",
            "1",
            "--front-size",
            "0x10",
            "--out",
            s(&out),
        ]),
        &["size"],
    );
    assert!(!out.exists(), "nothing written");
    fails(
        &run(&["demo", "--size", "99999x2", "--out", s(&d.join("demo"))]),
        &["size"],
    );
    fails(
        &run(&["sim", "--rooms", "0", "--out", s(&d.join("sim"))]),
        &["rooms"],
    );
    for seconds in ["nan", "-1", "0", "1e9"] {
        let arg = format!("--seconds={seconds}");
        fails(&run(&["emulate", "--port", "0", &arg]), &["seconds"]);
        fails(&run(&["fly", "--drone", "127.0.0.1", &arg]), &["seconds"]);
        fails(
            &run(&["demo", &arg, "--out", s(&d.join("demo"))]),
            &["seconds"],
        );
    }
    fails(
        &run(&["sim", "--engine-ms", "nan", "--out", s(&d.join("sim"))]),
        &["engine-ms"],
    );
    fails(
        &run(&["sim", "--shard", "3/3", "--out", s(&d.join("sim"))]),
        &["shard", "3/3"],
    );
    fails(
        &run(&["sim", "--suite", "easy", "--out", s(&d.join("sim"))]),
        &["suite", "quick, standard, hard"],
    );
    fails(
        &run(&[
            "sim",
            "--suite",
            "quick",
            "--rooms",
            "2",
            "--out",
            s(&d.join("sim")),
        ]),
        &["--rooms", "--suite"],
    );
    fails(
        &run(&["sim-merge", s(&d), "--out", s(&d.join("merged"))]),
        &["sim.json"],
    );
    let shard = d.join("shard");
    let o = run(&[
        "sim",
        "--rooms",
        "1",
        "--seconds",
        "2",
        "--size",
        "160x90",
        "--method",
        "truth",
        "--engine-ms",
        "10",
        "--out",
        s(&shard),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = std::fs::read(shard.join("sim.json")).unwrap();
    fails(
        &run(&["sim-merge", s(&shard), "--out", s(&shard)]),
        &["also an input"],
    );
    assert_eq!(
        std::fs::read(shard.join("sim.json")).unwrap(),
        before,
        "the shard is kept"
    );
    fails(
        &run(&["emulate", "--port", "65535", "--seconds", "1"]),
        &["port"],
    );
    fails(
        &run(&["fly", "--port", "65534", "--seconds", "1"]),
        &["port"],
    );
    fails(
        &run(&[
            "eval",
            "--dataset",
            s(&fixtures()),
            "--bottom-history",
            "99999",
            "--out",
            s(&d.join("r")),
        ]),
        &["bottom_history"],
    );
    tally("sizes_and_counts_are_bounded_before_any_work");
}

#[test]
fn image_headers_are_checked_before_decoding() {
    let d = temp("headers");
    let scene = scene_copy(&d, "seq");
    let bomb = d.join("bomb.png");
    bomb_png(&bomb, 23000, 23000);
    let wide = d.join("wide.png");
    rgb_png(&wide, 4097, 16);
    let mask = d.join("mask.png");
    let b = bottom(&scene);
    for (input, needle) in [(&bomb, "4096"), (&wide, "4096")] {
        let start = Instant::now();
        let o = segment(s(input), s(&b), s(&mask), &[]);
        fails(&o, &[s(input), needle]);
        // Not a timing assertion on the engine: a header check takes
        // milliseconds, decoding 23000x23000 took 13 s and 4 GB.
        assert!(start.elapsed() < Duration::from_secs(60));
        let o = segment(s(&front(&scene)), s(input), s(&mask), &[]);
        fails(&o, &[s(input)]);
    }
    assert!(!mask.exists());
    tally("image_headers_are_checked_before_decoding");
}

#[test]
fn unreadable_images_are_named_and_never_block() {
    let d = temp("images");
    let scene = scene_copy(&d, "seq");
    let mask = d.join("mask.png");
    let fifo = d.join("fifo.png");
    mkfifo(&fifo);
    let folder = d.join("folder.png");
    std::fs::create_dir(&folder).unwrap();
    let truncated = d.join("truncated.png");
    let bytes = std::fs::read(front(&scene)).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 3]).unwrap();
    let empty = d.join("empty.png");
    std::fs::write(&empty, b"").unwrap();
    let text = d.join("text.png");
    std::fs::write(&text, b"not a picture at all").unwrap();
    for (input, needle) in [
        (&fifo, "not a regular file"),
        (&folder, "a folder"),
        (&truncated, "decode"),
        (&empty, "decode"),
        (&text, "decode"),
    ] {
        let o = segment(s(input), s(&bottom(&scene)), s(&mask), &[]);
        fails(&o, &[s(input), needle]);
        let o = segment(s(&front(&scene)), s(input), s(&mask), &[]);
        fails(&o, &[s(input)]);
    }
    // Only the bottoms the reference keeps are read (bottom_history 3):
    // older unreadable ones do not matter.
    let b = bottom(&scene);
    let o = run(&[
        "segment",
        "--front",
        s(&front(&scene)),
        "--bottom",
        s(&fifo),
        "--bottom",
        s(&truncated),
        "--bottom",
        s(&b),
        "--bottom",
        s(&b),
        "--bottom",
        s(&b),
        "--backend",
        "cpu",
        "--out",
        s(&mask),
    ]);
    succeeds(&o);
    assert!(mask.is_file());
    // Ulrich reads no bottom at all.
    let o = segment(
        s(&front(&scene)),
        s(&fifo),
        s(&mask),
        &["--method", "ulrich"],
    );
    succeeds(&o);
    tally("unreadable_images_are_named_and_never_block");
}

#[test]
fn outputs_that_are_inputs_or_the_wrong_format_are_refused_and_kept() {
    let d = temp("outputs");
    let scene = scene_copy(&d, "seq");
    let (f, b) = (front(&scene), bottom(&scene));
    let photo = d.join("photo.jpg");
    std::fs::write(&photo, b"a photo worth keeping").unwrap();
    let params = d.join("params.toml");
    std::fs::write(&params, "window = 15\n").unwrap();
    let report_md = d.join("P.md");
    std::fs::write(&report_md, "# my notes\n").unwrap();
    let before = snapshot(&d);
    let seg = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "segment",
            "--front",
            s(&f),
            "--bottom",
            s(&b),
            "--backend",
            "cpu",
            "--out",
            s(out),
        ];
        a.extend_from_slice(extra);
        run(&a)
    };
    fails(&seg(&photo, &[]), &["photo.jpg", ".png"]);
    fails(&seg(&f, &[]), &["out", "input"]);
    fails(&seg(&b, &[]), &["out", "input"]);
    fails(
        &seg(&d.join("m.png"), &["--overlay", s(&b)]),
        &["overlay", "input"],
    );
    fails(
        &seg(&d.join("m.png"), &["--overlay", s(&d.join("m.png"))]),
        &["overlay"],
    );
    fails(
        &seg(&d.join("m.png"), &["--overlay", s(&photo)]),
        &["photo.jpg", ".png"],
    );
    fails(
        &seg(
            &d.join("m.png"),
            &["--params", s(&params), "--features", s(&scene)],
        ),
        &["features", "input"],
    );
    fails(
        &calibrate(s(&scene), s(&report_md), &["--method", "hsv-outlier"]),
        &["P.md", ".toml"],
    );
    fails(
        &calibrate(
            s(&scene),
            s(&params),
            &["--method", "hsv-outlier", "--params", s(&params)],
        ),
        &["out", "input"],
    );
    fails(
        &calibrate(
            s(&scene),
            s(&scene.join("frames.toml")),
            &["--method", "hsv-outlier"],
        ),
        &["out", "input"],
    );
    for out in [scene.clone(), scene.join("front"), d.clone(), photo.clone()] {
        fails(&eval(s(&scene), s(&out), &[]), &["out"]);
    }
    fails(
        &run(&[
            "bench",
            "--size",
            "16x16",
            "--backends",
            "cpu",
            "--params",
            s(&params),
            "--json",
            s(&params),
        ]),
        &["json", "input"],
    );
    fails(
        &run(&[
            "scene",
            "--room",
            s(&fixtures().join("../rooms/dark-carpet.toml")),
            "--frames",
            "2",
            "--out",
            s(&fixtures().join("../rooms")),
        ]),
        &["out"],
    );
    fails(
        &run(&[
            "demo",
            "--seconds",
            "1",
            "--record",
            s(&photo),
            "--out",
            s(&d.join("demo")),
        ]),
        &["photo.jpg", "not a groundseg recording"],
    );
    fails(
        &run(&[
            "demo",
            "--seconds",
            "1",
            "--record",
            s(&d.join("demo/x.rec")),
            "--out",
            s(&d.join("demo")),
        ]),
        &["record", "inside the report folder"],
    );
    assert_eq!(snapshot(&d), before, "a refused output changed a file");
    tally("outputs_that_are_inputs_or_the_wrong_format_are_refused_and_kept");
}

#[test]
fn output_folders_are_replaced_whole_and_foreign_ones_kept() {
    let d = temp("folders");
    let scene = scene_copy(&d, "seq");
    // A folder of someone else's files: refused, unless --force.
    let mine = d.join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "keep me").unwrap();
    let hsv = |out: &Path, extra: &[&str]| {
        let mut a = vec!["--method", "hsv-outlier"];
        a.extend_from_slice(extra);
        eval(s(&scene), s(out), &a)
    };
    fails(&hsv(&mine, &[]), &["mine", "--force"]);
    fails(&tiny_scene(s(&mine), "2"), &["mine", "--force"]);
    assert_eq!(
        std::fs::read_to_string(mine.join("thesis.tex")).unwrap(),
        "keep me"
    );
    // A real dataset (no room.toml: not an earlier render) is not a scene to replace.
    let real = scene_copy(&d, "real");
    std::fs::remove_file(real.join("room.toml")).unwrap();
    let _ = std::fs::remove_file(real.join(".groundseg-output"));
    let before = snapshot(&real);
    fails(&tiny_scene(s(&real), "2"), &["--force"]);
    assert_eq!(snapshot(&real), before);
    // An earlier report is replaced whole: a stale file of it goes.
    let report = d.join("report");
    succeeds(&hsv(&report, &[]));
    std::fs::write(report.join("overlays/stale.png"), b"old").unwrap();
    succeeds(&hsv(&report, &[]));
    assert!(report.join("metrics.json").is_file());
    assert!(!report.join("overlays/stale.png").exists());
    succeeds(&hsv(&mine, &["--force"]));
    assert!(!mine.join("thesis.tex").exists());
    // An earlier, longer render leaves none of its frames behind.
    let render = d.join("render");
    succeeds(&tiny_scene(s(&render), "5"));
    succeeds(&tiny_scene(s(&render), "2"));
    assert_eq!(std::fs::read_dir(render.join("front")).unwrap().count(), 2);
    assert_eq!(std::fs::read_dir(render.join("label")).unwrap().count(), 2);
    // No staging folder is left beside the outputs.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    tally("output_folders_are_replaced_whole_and_foreign_ones_kept");
}

#[test]
fn numbers_over_nothing_are_not_reported_as_numbers() {
    let d = temp("nothing");
    // No bottom frames: the bottom method scores nothing (exit 1, named),
    // Ulrich, which needs none, is scored all the same.
    let nob = scene_copy(&d, "nob");
    std::fs::remove_dir_all(nob.join("bottom")).unwrap();
    let report = d.join("r1");
    let o = eval(s(&nob), s(&report), &["--method", "hsv-outlier, ulrich"]);
    fails(&o, &["hsv-outlier segmented no frame"]);
    assert!(!text(&o).contains("no labels"), "{}", text(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("metrics.json")).unwrap())
            .unwrap();
    assert!(m["methods"]["hsv-outlier"]["balanced_accuracy"].is_null());
    assert_eq!(m["methods"]["hsv-outlier"]["frames_without_reference"], 8);
    assert!(
        m["methods"]["ulrich"]["balanced_accuracy"]
            .as_f64()
            .unwrap()
            > 0.5
    );
    succeeds(&eval(s(&nob), s(&d.join("r2")), &["--method", "ulrich"]));
    // Labels drawn 0/1, or with no 0/255 pixel: each frame is refused by name.
    for (name, value, needle) in [
        ("zero-one", 1u8, "only 0 and 1"),
        ("grey", 128, "no pixel is 0"),
    ] {
        let seq = scene_copy(&d, name);
        for e in std::fs::read_dir(seq.join("label")).unwrap() {
            grey_png(&e.unwrap().path(), 320, 180, value);
        }
        let o = eval(s(&seq), s(&d.join(format!("r-{name}"))), &[]);
        fails(&o, &[needle, "label/000001.png", "no frame was segmented"]);
        let o = calibrate(
            s(&seq),
            s(&d.join("c.toml")),
            &["--method", "hsv-outlier", "--backend", "cpu"],
        );
        fails(&o, &["floor (255) and obstacle (0)"]);
        assert!(!d.join("c.toml").exists());
    }
    // Labels of one class: scored, with a loud warning in the output and the report.
    let one = scene_copy(&d, "one-class");
    for e in std::fs::read_dir(one.join("label")).unwrap() {
        grey_png(&e.unwrap().path(), 320, 180, 0);
    }
    let report = d.join("r-one");
    let o = eval(s(&one), s(&report), &["--method", "hsv-outlier"]);
    let t = succeeds(&o);
    assert!(t.contains("every labelled pixel scored is obstacle"), "{t}");
    let m = std::fs::read_to_string(report.join("metrics.json")).unwrap();
    assert!(m.contains("every labelled pixel scored is obstacle"));
    let o = calibrate(
        s(&one),
        s(&d.join("c.toml")),
        &["--method", "hsv-outlier", "--backend", "cpu"],
    );
    fails(&o, &["0 floor"]);
    tally("numbers_over_nothing_are_not_reported_as_numbers");
}

#[test]
fn unusable_frames_are_skipped_and_named_never_the_end_of_the_run() {
    let d = temp("frames");
    let seq = scene_copy(&d, "seq");
    rgb_png(&seq.join("front/000009.png"), 16, 4097);
    mkfifo(&seq.join("front/000010.png"));
    std::fs::create_dir(seq.join("front/000011.png")).unwrap();
    rgb_png(&seq.join("front/000012.png"), 320, 180);
    grey_png(&seq.join("label/000012.png"), 160, 90, 255);
    bomb_png(&seq.join("front/000013.png"), 30000, 30000);
    let report = d.join("report");
    let o = eval(s(&seq), s(&report), &["--method", "hsv-outlier"]);
    fails(&o, &["5 frame(s) could not be used"]);
    let t = text(&o);
    for (frame, why) in [
        ("000009", "4096"),
        ("000010", "not a regular file"),
        ("000011", "a folder"),
        ("000012", "label is 160x90"),
        ("000013", "4096"),
    ] {
        assert!(
            t.contains(&format!("seq/{frame}")) && t.contains(why),
            "{frame}: {t}"
        );
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(m["frames"], 8, "the good frames are scored");
    assert_eq!(m["skipped_frames"], 5);
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(html.contains("seq/000010"));
    // A FIFO where frames.csv should be, or an oversized one, is an error, not a hang.
    let t2 = scene_copy(&d, "table");
    std::fs::remove_file(t2.join("frames.csv")).unwrap();
    mkfifo(&t2.join("frames.csv"));
    fails(
        &eval(s(&t2), s(&d.join("r2")), &[]),
        &["frames.csv", "not a regular file"],
    );
    tally("unusable_frames_are_skipped_and_named_never_the_end_of_the_run");
}

#[test]
fn fields_are_validated_where_they_are_read() {
    let d = temp("fields");
    let base = std::fs::read_to_string(fixtures().join("../rooms/dark-carpet.toml")).unwrap();
    let cases = [
        ("intensity = 2.0", "intensity = nan", "intensity"),
        ("intensity = 2.0", "intensity = -1.0", "intensity"),
        ("intensity = 2.0", "intensity = inf", "intensity"),
    ];
    for (k, (from, to, needle)) in cases.iter().enumerate() {
        assert!(base.contains(from));
        let room = d.join(format!("room{k}.toml"));
        std::fs::write(&room, base.replacen(from, to, 1)).unwrap();
        let out = d.join(format!("s{k}"));
        fails(
            &run(&[
                "scene",
                "--room",
                s(&room),
                "--frames",
                "1",
                "--out",
                s(&out),
            ]),
            &[needle, s(&room)],
        );
        fails(
            &run(&[
                "demo",
                "--room",
                s(&room),
                "--seconds",
                "1",
                "--out",
                s(&out),
            ]),
            &[needle],
        );
        assert!(!out.exists());
    }
    for (section, field, needle) in [
        ("front_camera", "exposure_target = -0.5", "exposure_target"),
        ("bottom_camera", "exposure_target = nan", "exposure_target"),
        (
            "front_camera",
            "white_balance = [0.0, 1.0, 1.0]",
            "white_balance",
        ),
        ("front_camera", "noise = nan", "noise"),
        ("front_camera", "blur = 7", "blur"),
    ] {
        let room = d.join(format!("{section}-{needle}.toml"));
        std::fs::write(&room, format!("{base}\n[{section}]\n{field}\n")).unwrap();
        fails(
            &run(&[
                "scene",
                "--room",
                s(&room),
                "--frames",
                "1",
                "--out",
                s(&d.join("s")),
            ]),
            &[section, needle],
        );
    }
    // Parameter, pilot and room files that are FIFOs or too big never block.
    let fifo = d.join("fifo.toml");
    mkfifo(&fifo);
    let big = d.join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(64 << 20)
        .unwrap();
    let scene = fixtures().join("dark-carpet");
    for file in [&fifo, &big] {
        fails(
            &run(&[
                "segment",
                "--front",
                s(&front(&scene)),
                "--bottom",
                s(&bottom(&scene)),
                "--params",
                s(file),
                "--out",
                s(&d.join("m.png")),
            ]),
            &[s(file)],
        );
        fails(
            &run(&["scene", "--room", s(file), "--out", s(&d.join("s"))]),
            &[s(file)],
        );
        fails(
            &run(&[
                "sim",
                "--rooms",
                "1",
                "--pilot",
                s(file),
                "--out",
                s(&d.join("sim")),
            ]),
            &[s(file)],
        );
        fails(&run(&["replay", s(file)]), &[s(file)]);
        fails(&run(&["probe", s(file)]), &[s(file)]);
    }
    let params = d.join("nan.toml");
    std::fs::write(&params, "iqr_factor = nan\n").unwrap();
    fails(
        &run(&[
            "eval",
            "--dataset",
            s(&scene),
            "--params",
            s(&params),
            "--out",
            s(&d.join("r")),
        ]),
        &["iqr_factor"],
    );
    let pilot = d.join("pilot.toml");
    std::fs::write(&pilot, "fresh = -1.0\n").unwrap();
    fails(
        &run(&[
            "sim",
            "--rooms",
            "1",
            "--pilot",
            s(&pilot),
            "--out",
            s(&d.join("sim")),
        ]),
        &["fresh"],
    );
    tally("fields_are_validated_where_they_are_read");
}

#[test]
fn names_are_escaped_in_html_and_csv() {
    let d = temp("names");
    let data = d.join("data");
    let evil = "x<img src=x onerror=alert(1)>";
    let odd = "a#b?c%d,e";
    for name in [evil, odd] {
        copy_dir(&fixtures().join("dark-carpet"), &data.join(name));
    }
    let report = d.join("report");
    succeeds(&eval(s(&data), s(&report), &["--method", "hsv-outlier"]));
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(!html.contains("<img src=x"), "unescaped name in index.html");
    assert!(html.contains("x&lt;img src=x onerror=alert(1)&gt;"));
    // Every picture the page links exists under its decoded name.
    let mut links = 0;
    for part in html.split("src=\"").skip(1) {
        let link = part.split('"').next().unwrap();
        assert!(!link.contains(['#', '?', '<', ' ']), "raw link {link}");
        let mut bytes = Vec::new();
        let mut it = link.bytes();
        while let Some(b) = it.next() {
            if b == b'%' {
                let hex: String = [it.next().unwrap() as char, it.next().unwrap() as char]
                    .iter()
                    .collect();
                bytes.push(u8::from_str_radix(&hex, 16).unwrap());
            } else {
                bytes.push(b);
            }
        }
        let path = report.join(String::from_utf8(bytes).unwrap());
        assert!(path.is_file(), "{link} -> {path:?}");
        links += 1;
    }
    assert!(links >= 4, "{links} links");
    // The CSV quotes a name with a comma: every row has the header's fields.
    let csv = std::fs::read_to_string(report.join("frames.csv")).unwrap();
    assert!(csv.contains("\"a#b?c%d,e\""), "{csv}");
    tally("names_are_escaped_in_html_and_csv");
}

#[test]
fn what_a_hunt_for_bad_inputs_found() {
    let d = temp("hunt");
    let scene = scene_copy(&d, "seq");
    let (f, b) = (
        s(&front(&scene)).to_string(),
        s(&bottom(&scene)).to_string(),
    );
    // A marker that is a FIFO, or an earlier report with a user's file
    // added, or a lone metrics.json: none is an earlier report.
    let fifo_out = d.join("fifo-out");
    std::fs::create_dir(&fifo_out).unwrap();
    mkfifo(&fifo_out.join(".groundseg-output"));
    fails(&eval(s(&scene), s(&fifo_out), &[]), &["--force"]);
    let report = d.join("report");
    succeeds(&eval(s(&scene), s(&report), &[]));
    std::fs::write(report.join("notes.txt"), "mine").unwrap();
    fails(&eval(s(&scene), s(&report), &[]), &["--force"]);
    assert!(report.join("notes.txt").is_file());
    let lone = d.join("lone");
    std::fs::create_dir(&lone).unwrap();
    std::fs::write(lone.join("metrics.json"), "{\"precious\": 1}").unwrap();
    fails(&eval(s(&scene), s(&lone), &[]), &["--force"]);
    // Feature planes: staged whole, never over the mask, never into a
    // folder of other files.
    let planes = d.join("planes");
    let mask = d.join("mask.png");
    succeeds(&segment(
        &f,
        &b,
        s(&mask),
        &["--method", "laws-outlier", "--features", s(&planes)],
    ));
    let laws = std::fs::read_dir(&planes).unwrap().count();
    succeeds(&segment(
        &f,
        &b,
        s(&mask),
        &["--method", "edges-outlier", "--features", s(&planes)],
    ));
    assert!(
        std::fs::read_dir(&planes).unwrap().count() < laws,
        "stale planes stayed"
    );
    fails(
        &segment(
            &f,
            &b,
            s(&planes.join("edgeness.png")),
            &["--method", "edges-outlier", "--features", s(&planes)],
        ),
        &["out"],
    );
    fails(
        &segment(&f, &b, s(&mask), &["--features", s(&lone)]),
        &["features"],
    );
    // A method listed twice is an error, not a false "segmented no frame".
    fails(
        &eval(
            s(&scene),
            s(&d.join("r2")),
            &["--method", "hsv-outlier,hsv-outlier"],
        ),
        &["listed twice"],
    );
    // calibrate --test on a set that can show nothing.
    let nolab = scene_copy(&d, "nolab");
    std::fs::remove_dir_all(nolab.join("label")).unwrap();
    fails(
        &calibrate(
            s(&scene),
            s(&d.join("c.toml")),
            &[
                "--method",
                "hsv-outlier",
                "--backend",
                "cpu",
                "--test",
                s(&nolab),
            ],
        ),
        &["nolab", "floor (255) and obstacle (0)"],
    );
    assert!(!d.join("c.toml").exists());
    // Broken fixtures leave every fixture scene as it was.
    let fx = d.join("fx");
    copy_dir(&fixtures().join("../rooms"), &fx.join("rooms"));
    copy_dir(&fixtures(), &fx.join("scenes"));
    std::fs::write(
        fx.join("rooms/tiled-corridor.toml"),
        "size = [nan, 1.0, 1.0]\n",
    )
    .unwrap();
    let before = snapshot(&fx);
    fails(
        &run(&["fixtures", "--out", s(&fx)]),
        &["tiled-corridor.toml"],
    );
    assert_eq!(snapshot(&fx), before);
    // probe never writes its pictures over the recording.
    let rec = d.join("pics/0000000009.png");
    std::fs::create_dir_all(rec.parent().unwrap()).unwrap();
    std::fs::write(&rec, b"a recording").unwrap();
    fails(
        &run(&["probe", s(&rec), "--frames", s(&d.join("pics"))]),
        &["frames", "input"],
    );
    assert_eq!(std::fs::read(&rec).unwrap(), b"a recording");
    // Seeds that wrap, doors and lights far outside the room.
    fails(
        &run(&[
            "sim",
            "--seed",
            "18446744073709551615",
            "--rooms",
            "2",
            "--out",
            s(&d.join("sim")),
        ]),
        &["seed"],
    );
    let base = std::fs::read_to_string(fixtures().join("../rooms/dark-carpet.toml")).unwrap();
    let room = d.join("far.toml");
    assert!(base.contains("at = [3.0, 3.0, 2.75]"));
    std::fs::write(
        &room,
        base.replacen("at = [3.0, 3.0, 2.75]", "at = [3.0, 3.0, -1e9]", 1),
    )
    .unwrap();
    fails(
        &run(&[
            "scene",
            "--room",
            s(&room),
            "--frames",
            "1",
            "--out",
            s(&d.join("s")),
        ]),
        &["lights[0].at"],
    );
    // A long but legal output name still works (the temporary name is cut).
    let long = d.join(format!("{}.png", "m".repeat(240)));
    succeeds(&segment(&f, &b, s(&long), &[]));
    assert!(long.is_file());
    tally("what_a_hunt_for_bad_inputs_found");
}

#[test]
fn nothing_is_written_for_nothing_and_no_users_file_is_replaced() {
    let d = temp("nothing-written");
    // cnn-data on a dataset without labels: exit 1, and no empty folder.
    let unlabelled = scene_copy(&d, "unlabelled");
    std::fs::remove_dir_all(unlabelled.join("label")).unwrap();
    let out = d.join("cnn");
    let o = run(&["cnn-data", "--dataset", s(&unlabelled), "--out", s(&out)]);
    fails(&o, &["no labelled frame", "unlabelled"]);
    assert!(!out.join("unlabelled").exists(), "an empty folder was left");
    // calibrate beside a user's own P.md: refused before any work, the
    // notes kept; --force replaces them.
    let seq = scene_copy(&d, "seq");
    let notes = d.join("params.md");
    std::fs::write(&notes, "my notes on these parameters\n").unwrap();
    let o = calibrate(
        s(&seq),
        s(&d.join("params.toml")),
        &["--method", "hsv-outlier", "--backend", "cpu"],
    );
    fails(
        &o,
        &[
            "params.md",
            "not an earlier calibration's report",
            "--force",
        ],
    );
    assert_eq!(
        std::fs::read_to_string(&notes).unwrap(),
        "my notes on these parameters\n"
    );
    assert!(!d.join("params.toml").exists());
    // The same dataset twice to train, by two spellings: refused, named.
    let twice = format!("{},{}/../seq", s(&seq), s(&seq));
    let o = run(&["train", "--dataset", &twice, "--out", s(&d.join("m.json"))]);
    fails(&o, &["is given twice", "seq"]);
    assert!(!d.join("m.json").exists());
    tally("nothing_is_written_for_nothing_and_no_users_file_is_replaced");
}
