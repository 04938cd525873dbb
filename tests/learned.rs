//! The learned classifiers as a user meets them: `train` writes a model
//! file, the same run twice writes the same bytes, `--model` makes `eval`
//! use it, and bad model files, mismatched parameters and bad flags get a
//! clear error naming the file or field, a non-zero exit and no panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn groundseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_groundseg"))
        .args(args)
        .output()
        .expect("run groundseg")
}

fn scenes(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/scenes")
        .join(name)
        .display()
        .to_string()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-learned-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn fails_with(o: &Output, needles: &[&str]) {
    let t = text(o);
    assert!(!o.status.success(), "expected a failure: {t}");
    assert!(!t.contains("panicked"), "panic: {t}");
    for n in needles {
        assert!(t.contains(n), "`{n}` not in: {t}");
    }
}

fn train(dir: &Path, kind: &str, extra: &[&str]) -> (PathBuf, Output) {
    let out = dir.join(format!("{kind}.json"));
    let mut args = vec![
        "train",
        "--dataset",
        &scenes("patchwork"),
        "--model",
        kind,
        "--samples",
        "400",
        "--trees",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    args.extend(extra.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = groundseg(&args);
    (out, o)
}

#[test]
fn train_writes_a_model_that_eval_uses_and_the_same_run_gives_the_same_bytes() {
    let dir = temp("train");
    for kind in ["boosted", "rep-tree"] {
        let (model, o) = train(&dir, kind, &["--test", &scenes("dark-carpet")]);
        assert!(o.status.success(), "{}", text(&o));
        let t = text(&o);
        assert!(
            t.contains("training samples: accuracy") && t.contains("held-out samples"),
            "{t}"
        );
        let first = std::fs::read(&model).unwrap();
        let (_, o) = train(&dir, kind, &["--test", &scenes("dark-carpet")]);
        assert!(o.status.success());
        assert_eq!(
            first,
            std::fs::read(&model).unwrap(),
            "{kind}: not deterministic"
        );
        let report = dir.join(format!("report-{kind}"));
        let o = groundseg(&[
            "eval",
            "--dataset",
            &scenes("tiled-corridor"),
            "--method",
            "learned",
            "--model",
            model.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            report.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            text(&o).lines().any(|l| l.starts_with("learned ")),
            "{}",
            text(&o)
        );
        let metrics = std::fs::read_to_string(report.join("metrics.json")).unwrap();
        assert!(metrics.contains("\"learned\""), "{metrics}");
    }
    // The seed changes the samples, so the model.
    let (model, _) = train(&dir, "boosted", &[]);
    let a = std::fs::read(&model).unwrap();
    let (model, _) = train(&dir, "boosted", &["--seed", "2"]);
    assert_ne!(a, std::fs::read(&model).unwrap());
}

#[test]
fn bad_models_and_flags_are_refused_naming_them() {
    let dir = temp("bad");
    let eval_with = |model: &Path| {
        groundseg(&[
            "eval",
            "--dataset",
            &scenes("patchwork"),
            "--method",
            "learned",
            "--model",
            model.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            dir.join("report").to_str().unwrap(),
        ])
    };
    let garbage = dir.join("garbage.json");
    std::fs::write(&garbage, "not json").unwrap();
    fails_with(&eval_with(&garbage), &["garbage.json", "not a model file"]);
    let missing = dir.join("missing.json");
    fails_with(&eval_with(&missing), &["missing.json"]);
    // A valid model with a field out of range.
    let (model, o) = train(&dir, "boosted", &[]);
    assert!(o.status.success(), "{}", text(&o));
    let good = std::fs::read_to_string(&model).unwrap();
    let bad = dir.join("bad-version.json");
    std::fs::write(&bad, good.replacen("\"version\":1", "\"version\":7", 1)).unwrap();
    fails_with(&eval_with(&bad), &["bad-version.json", "version: 7"]);
    // A model trained under other parameters.
    let params = dir.join("bins8.toml");
    std::fs::write(&params, "bins = 8\n").unwrap();
    let (other, o) = train(&dir, "rep-tree", &["--params", params.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    fails_with(&eval_with(&other), &["rep-tree.json", "bins = 8"]);
    // Flags.
    let (_, o) = train(&dir, "forest", &[]);
    fails_with(&o, &["forest", "boosted, rep-tree"]);
    let (_, o) = train(&dir, "boosted", &["--samples", "0"]);
    fails_with(&o, &["samples"]);
    let o = groundseg(&[
        "train",
        "--dataset",
        &scenes("patchwork"),
        "--out",
        dir.join("m.toml").to_str().unwrap(),
    ]);
    fails_with(&o, &["m.toml", ".json"]);
    let o = groundseg(&[
        "train",
        "--dataset",
        "/nonexistent/set",
        "--out",
        dir.join("m.json").to_str().unwrap(),
    ]);
    fails_with(&o, &["/nonexistent/set"]);
    // A model written over its own training set is refused.
    let inside = format!("{}/front/model.json", scenes("patchwork"));
    let o = groundseg(&["train", "--dataset", &scenes("patchwork"), "--out", &inside]);
    fails_with(&o, &["out"]);
    assert!(!Path::new(&inside).exists());
}

/// A network file of the trainer's shape with seeded random weights.
fn network(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let file = groundseg::learn::cnn::Cnn::random(11).file;
    let mut v = serde_json::to_value(&file).unwrap();
    edit(&mut v);
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    path
}

#[test]
fn cnn_data_writes_the_engines_grid_and_model_runs_a_network_file() {
    let dir = temp("cnn");
    let data = dir.join("data");
    let o = groundseg(&[
        "cnn-data",
        "--dataset",
        &scenes("patchwork"),
        "--out",
        data.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let set = data.join("patchwork");
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(set.join("index.json")).unwrap()).unwrap();
    assert_eq!(index["format"], "groundseg-cnn-data");
    let frames = index["frames"].as_array().unwrap();
    assert!(!frames.is_empty());
    for f in frames {
        let n = |k: &str| f[k].as_u64().unwrap() as usize;
        let (w, h, gw, gh) = (n("width"), n("height"), n("grid_width"), n("grid_height"));
        // Cells of ⌊W/160⌋ pixels (4 at 640 wide), at least 1.
        let cell = n("cell");
        assert_eq!(cell, (w / 160).max(1));
        assert_eq!((gw, gh), (w.div_ceil(cell), h.div_ceil(cell)));
        let grid = std::fs::read(set.join(f["input"].as_str().unwrap())).unwrap();
        assert_eq!(grid.len(), 6 * gw * gh);
        let label = std::fs::read(set.join(f["label"].as_str().unwrap())).unwrap();
        assert_eq!(label.len(), w * h);
        // Channels 0..3 of cell (0, 0): the floored means of its pixels.
        let name = f["name"]
            .as_str()
            .unwrap()
            .rsplit('/')
            .next()
            .unwrap()
            .to_string();
        let png = Path::new(&scenes("patchwork")).join(format!("front/{name}.png"));
        let img = image::open(&png).unwrap().to_rgb8();
        for c in 0..3 {
            let side = cell as u32;
            let sum: u32 = (0..side)
                .flat_map(|y| (0..side).map(move |x| (x, y)))
                .map(|(x, y)| img.get_pixel(x, y)[c] as u32)
                .sum();
            assert_eq!(
                grid[c * gw * gh] as u32,
                sum / (side * side),
                "{name}: channel {c}"
            );
        }
    }
    // A network file runs with --model; eval reports the method.
    let net = network(&dir, "net.json", |_| {});
    let report = dir.join("report");
    let eval_with = |model: &Path| {
        groundseg(&[
            "eval",
            "--dataset",
            &scenes("patchwork"),
            "--method",
            "cnn",
            "--model",
            model.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            report.to_str().unwrap(),
            "--force",
        ])
    };
    let o = eval_with(&net);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("cnn: network"), "{}", text(&o));
    assert!(
        text(&o).lines().any(|l| l.starts_with("cnn ")),
        "{}",
        text(&o)
    );
    // Bad network files are refused, naming the file and the field.
    let bad = network(&dir, "bad-weight.json", |v| {
        v["layers"][2]["w"][5] = 300.into()
    });
    fails_with(&eval_with(&bad), &["bad-weight.json", "layers[2].w[5]"]);
    let bad = network(&dir, "bad-up.json", |v| {
        v["layers"][5]["inputs"][0]["up"] = false.into()
    });
    fails_with(&eval_with(&bad), &["bad-up.json", "layers[5].inputs[1]"]);
    let bad = network(&dir, "bad-version.json", |v| v["version"] = 9.into());
    fails_with(&eval_with(&bad), &["bad-version.json", "version: 9"]);
}
