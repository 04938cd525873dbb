//! The layering of docs/ARCHITECTURE.md, checked on the source: a module
//! may name (`crate::x`) only modules of lower layers, so the arrows point
//! one way. A new module must be given a layer here.

use std::path::Path;

/// The layers, lowest first.
const LAYERS: &[&[&str]] = &[
    &[
        "error", "fixed", "uniform", "family", "score", "html", "camera",
    ],
    &["files"],
    &["frame", "params", "twin"],
    &[
        "kernels", "fused", "learn", "nav", "dataset", "scene", "floor", "drone", "avoid",
    ],
    &["plan", "emulator"],
    &["backend", "methods"],
    &["gpu"],
    &["engine"],
    &["session"],
    &["eval", "training", "station", "bench"],
    &["flight"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The `crate::name` references of a source, comments left out.
fn crate_refs(source: &str) -> Vec<String> {
    let mut refs = Vec::new();
    for line in source.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + 7..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            refs.push(name);
        }
    }
    refs
}

#[test]
fn every_module_uses_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut checked = 0;
    for f in files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "lib.rs" || rel.starts_with("bin/") {
            continue;
        }
        let module = rel.split('/').next().unwrap().trim_end_matches(".rs");
        let own =
            layer(module).unwrap_or_else(|| panic!("src/{rel}: module `{module}` has no layer"));
        for used in crate_refs(&std::fs::read_to_string(&f).unwrap()) {
            if used == module {
                continue;
            }
            let theirs =
                layer(&used).unwrap_or_else(|| panic!("src/{rel}: `crate::{used}` has no layer"));
            assert!(
                theirs < own,
                "src/{rel}: `{module}` (layer {own}) uses `crate::{used}` (layer {theirs}); arrows must point down"
            );
        }
        checked += 1;
    }
    assert!(checked > 30, "only {checked} files checked");
}

/// Every `docs/SPEC.md, "Section"` citation in the shaders and the source
/// names a heading that exists.
#[test]
fn spec_citations_name_existing_sections() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = std::fs::read_to_string(root.join("docs/SPEC.md")).unwrap();
    let headings: Vec<&str> = spec.lines().filter_map(|l| l.strip_prefix("## ")).collect();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    for e in std::fs::read_dir(root.join("shaders")).unwrap() {
        files.push(e.unwrap().path());
    }
    let mut cited = 0;
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let mut rest = text.as_str();
        while let Some(i) = rest.find("SPEC.md") {
            rest = &rest[i + 7..];
            let after = rest.trim_start_matches([',', ' ', '(']);
            let Some(quoted) = after.strip_prefix('"') else {
                continue;
            };
            let section = &quoted[..quoted.find('"').unwrap()];
            assert!(
                headings.iter().any(|h| h.starts_with(section)),
                "{}: cites docs/SPEC.md \"{section}\", which has no such section",
                f.display()
            );
            cited += 1;
        }
    }
    assert!(cited > 10, "only {cited} citations found");
}
