//! Files in and out, so that no input can hang a run and no run can
//! destroy a file:
//!
//! - inputs are read only when they are regular files (a FIFO or a device
//!   would block or never end), and text inputs only up to a size bound;
//! - a file output is written whole to a temporary file beside its target
//!   and renamed over it: the target is the old file or the new one, never
//!   a part (Ctrl-C, a full disk, two runs at once);
//! - a folder output (a report, a rendered scene) is built in a staging
//!   folder beside its target and swapped in at the end; a target that
//!   holds anything but an earlier output of the same kind is refused
//!   unless the caller forces it;
//! - an output that is one of the run's inputs, or a folder holding one,
//!   is refused.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The largest text input read (parameter, room, pilot files, frames.csv).
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An error about a file, naming it.
fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::Dataset {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Checks that `path` is a regular file (symbolic links followed) and
/// returns its length; a folder, FIFO, socket or device is an error.
pub fn regular_file(path: &Path) -> Result<u64> {
    let meta = std::fs::metadata(path).map_err(io_error(path))?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a FIFO, socket or device)"
        };
        return Err(bad(path, format!("{what}: expected a file")));
    }
    Ok(meta.len())
}

/// Reads a text input: a regular file of at most `MAX_TEXT_BYTES`, UTF-8.
pub fn read_text(path: &Path) -> Result<String> {
    let len = regular_file(path)?;
    if len > MAX_TEXT_BYTES {
        return Err(bad(
            path,
            format!("{len} bytes: over the {MAX_TEXT_BYTES} a text input may hold"),
        ));
    }
    std::fs::read_to_string(path).map_err(io_error(path))
}

/// Creates a folder and its parents.
pub fn make_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))
}

/// Creates the folder a file goes into.
pub fn make_parent(file: &Path) -> Result<()> {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => make_dir(p),
        _ => Ok(()),
    }
}

/// A sibling of `target` named `.NAME.TAG-PID`, in the same folder (so a
/// rename onto the target never crosses file systems).
pub fn sibling(target: &Path, tag: &str) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().to_string());
    target.with_file_name(format!(
        ".{}.{tag}-{}",
        short_name(&name),
        std::process::id()
    ))
}

/// A name cut to at most 200 bytes (on a character boundary), so that a
/// sibling's name stays within the 255 bytes file systems allow.
fn short_name(name: &str) -> &str {
    let mut end = name.len().min(200);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    &name[..end]
}

/// Writes `bytes` to `path` whole: to a temporary file beside it, then
/// renamed over it. On any error the target is as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    make_parent(path)?;
    if path.is_dir() {
        return Err(bad(path, "is a folder: expected a file name"));
    }
    let tmp = sibling(path, "partial");
    let result = std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(io_error(path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Checks, before any work, that a file can be written at `path`: not a
/// folder, its folder creatable and writable (a temporary file is made
/// beside it and removed).
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(bad(path, "is a folder: expected a file name"));
    }
    make_parent(path)?;
    let tmp = sibling(path, "partial");
    std::fs::write(&tmp, b"").map_err(io_error(path))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(())
}

/// Writes a text file whole (`write_atomic`).
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

/// Encodes an image as PNG in memory and writes it whole. The name must
/// end in `.png`: checked before anything is encoded or written.
pub fn write_png<P, C>(path: &Path, img: &image::ImageBuffer<P, C>) -> Result<()>
where
    P: image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    check_png_name(path)?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::Image {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Checks that an image output's name ends in `.png` (the one format written).
pub fn check_png_name(path: &Path) -> Result<()> {
    let png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        Ok(())
    } else {
        Err(Error::Image {
            path: path.to_path_buf(),
            reason: "images are written as PNG: give the output a .png name".into(),
        })
    }
}

/// The absolute, symlink-free form of a path that may not exist yet: its
/// longest existing ancestor canonicalised, the rest appended.
pub fn resolve(path: &Path) -> PathBuf {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut head = abs.clone();
    let mut tail = Vec::new();
    loop {
        if let Ok(c) = head.canonicalize() {
            let mut out = c;
            for part in tail.iter().rev() {
                out.push(part);
            }
            return out;
        }
        match (head.file_name().map(|n| n.to_os_string()), head.parent()) {
            (Some(name), Some(parent)) => {
                tail.push(name);
                head = parent.to_path_buf();
            }
            _ => return abs,
        }
    }
}

/// Whether `path` is a regular file whose first bytes are `magic`.
pub fn begins_with(path: &Path, magic: &[u8]) -> bool {
    let mut head = vec![0u8; magic.len()];
    path.is_file()
        && std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
            .is_ok()
        && head == magic
}

/// Refuses an output that is one of the inputs, holds one (a folder output
/// around an input) or lies inside an input folder. `field` names the
/// output's option in the error.
pub fn check_not_input(field: &str, output: &Path, inputs: &[&Path]) -> Result<()> {
    let out = resolve(output);
    for input in inputs {
        let inp = resolve(input);
        let reason = if out == inp {
            "is also an input"
        } else if inp.starts_with(&out) {
            "holds an input"
        } else if out.starts_with(&inp) {
            "is inside an input folder"
        } else {
            continue;
        };
        return Err(Error::param(
            field,
            format!(
                "{} {reason} ({}): choose another output, nothing was written",
                output.display(),
                input.display()
            ),
        ));
    }
    Ok(())
}

/// What a folder output is, and so what an earlier one of its kind holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// An evaluation report (`eval`, `eval-demo`).
    Report,
    /// A flight report (`demo`) or a set of them (`sim`).
    Flight,
    /// A rendered dataset (`scene`) or the fixtures (`fixtures`).
    Scene,
    /// Feature planes (`segment --features`): only PNG files.
    Features,
    /// The network's training data of one dataset (`cnn-data`).
    CnnData,
}

/// The file each output folder carries to say what wrote it.
pub const MARKER: &str = ".groundseg-output";

impl OutputKind {
    fn name(self) -> &'static str {
        match self {
            OutputKind::Report => "report",
            OutputKind::Flight => "flight",
            OutputKind::Scene => "scene",
            OutputKind::Features => "features",
            OutputKind::CnnData => "cnn-data",
        }
    }

    /// What an earlier output of this kind holds: its entries (a file,
    /// or a folder whose files all end in one of the extensions), and the
    /// entries of which one identifies it when it predates the marker.
    fn entries(self) -> (&'static [Entry], &'static [&'static str]) {
        const IMAGES: &[&str] = &["png", "svg"];
        match self {
            OutputKind::Report => (
                &[
                    ("metrics.json", None),
                    ("frames.csv", None),
                    ("index.html", None),
                    ("plots", Some(IMAGES)),
                    ("overlays", Some(IMAGES)),
                ],
                &["metrics.json", "index.html"],
            ),
            OutputKind::Flight => (
                &[
                    ("summary.json", None),
                    ("commands.csv", None),
                    ("trajectory.svg", None),
                    ("trajectory.png", None),
                    ("index.html", None),
                    ("sim.json", None),
                    ("sim.md", None),
                    ("frames", Some(IMAGES)),
                ],
                &["summary.json", "sim.json"],
            ),
            OutputKind::Scene => (
                &[
                    ("frames.csv", None),
                    ("room.toml", None),
                    ("front", Some(IMAGES)),
                    ("bottom", Some(IMAGES)),
                    ("label", Some(IMAGES)),
                ],
                &["room.toml", "frames.csv"],
            ),
            OutputKind::Features => (&[], &[]),
            OutputKind::CnnData => (
                &[("index.json", None), ("frames", Some(&["in", "label"]))],
                &["index.json"],
            ),
        }
    }
}

/// An entry of an output folder: its name, and for a folder the
/// extensions its files may have.
type Entry = (&'static str, Option<&'static [&'static str]>);

/// The marker's text, if `dir` holds a marker that is a small regular file.
fn marker(dir: &Path) -> Option<String> {
    let path = dir.join(MARKER);
    match regular_file(&path) {
        Ok(len) if len <= 64 => std::fs::read_to_string(path).ok(),
        _ => None,
    }
}

/// Whether every file of `dir` (not recursing) ends in one of `exts`.
fn only_files_with(dir: &Path, exts: &[&str]) -> Result<bool> {
    for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
        let p = entry.map_err(io_error(dir))?.path();
        let ok_ext = p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e));
        if !(ok_ext && std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file())) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Whether folder `dir` holds an earlier output of `kind` and nothing
/// else: every entry is one that kind writes (folders holding only its
/// kinds of files; a flight set's `room-NNN` folders each a flight), and
/// it carries the marker of that kind or, predating the marker, all of
/// the identifying entries the kind always writes.
fn is_earlier_output(dir: &Path, kind: OutputKind) -> Result<bool> {
    if kind == OutputKind::Features {
        let marked = marker(dir).is_some_and(|m| m.trim() == kind.name());
        let planes = std::fs::read_dir(dir)
            .map_err(io_error(dir))?
            .flatten()
            .all(|e| {
                let n = e.file_name().to_string_lossy().to_string();
                n == MARKER || (n.ends_with(".png") && e.path().is_file())
            });
        return Ok(marked && planes);
    }
    let (known, identifying) = kind.entries();
    let mark = marker(dir);
    if mark.as_deref().is_some_and(|m| m.trim() != kind.name()) {
        return Ok(false);
    }
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
        let entry = entry.map_err(io_error(dir))?;
        let name = entry.file_name().to_string_lossy().to_string();
        let path = entry.path();
        let meta = std::fs::symlink_metadata(&path).map_err(io_error(&path))?;
        if name == MARKER && meta.is_file() {
            continue;
        }
        let ok = match known.iter().find(|(n, _)| *n == name) {
            Some((_, None)) => meta.is_file(),
            Some((_, Some(exts))) => meta.is_dir() && only_files_with(&path, exts)?,
            None => {
                let room = name
                    .strip_prefix("room-")
                    .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
                kind == OutputKind::Flight
                    && room
                    && meta.is_dir()
                    && is_earlier_output(&path, kind)?
            }
        };
        if !ok {
            return Ok(false);
        }
        seen.push(name);
    }
    let identified = match kind {
        // A sim set holds sim.json; a demo, summary.json.
        OutputKind::Flight => identifying.iter().any(|n| seen.iter().any(|s| s == n)),
        _ => identifying.iter().all(|n| seen.iter().any(|s| s == n)),
    };
    Ok(mark.is_some() || identified)
}

/// Removes staging folders of `target` left by runs that were killed
/// (their process is gone; Linux only, where /proc tells).
fn remove_stale_staging(target: &Path) {
    let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
        return;
    };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{}.", short_name(&name.to_string_lossy()));
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        let Some(rest) = n.strip_prefix(&prefix) else {
            continue;
        };
        let pid = rest
            .strip_prefix("partial-")
            .or_else(|| rest.strip_prefix("old-"))
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid {
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

/// A folder output under construction: written into a staging folder
/// beside the target, swapped in whole by `commit`. Dropped without a
/// commit, it removes the staging folder and leaves the target as it was.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Starts a folder output at `target`. `field` names the option in
    /// errors; `force` allows replacing a folder that is not an earlier
    /// output of `kind`; `inputs` are the run's inputs, which the target
    /// may neither be nor hold.
    pub fn stage(
        field: &str,
        target: &Path,
        kind: OutputKind,
        force: bool,
        inputs: &[&Path],
    ) -> Result<OutputDir> {
        check_not_input(field, target, inputs)?;
        let target = &resolve(target);
        if target.exists() {
            if !target.is_dir() {
                return Err(Error::param(
                    field,
                    format!(
                        "{} is a file: a {} is a folder",
                        target.display(),
                        kind.name()
                    ),
                ));
            }
            let empty = std::fs::read_dir(target)
                .map_err(io_error(target))?
                .next()
                .is_none();
            if !empty && !force && !is_earlier_output(target, kind)? {
                return Err(Error::param(
                    field,
                    format!(
                        "{} holds files that are not an earlier {}: give another folder, \
                         or --force to replace it",
                        target.display(),
                        kind.name()
                    ),
                ));
            }
        }
        make_parent(target)?;
        remove_stale_staging(target);
        let staging = sibling(target, "partial");
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(io_error(&staging))?;
        }
        make_dir(&staging)?;
        write_text(&staging.join(MARKER), kind.name())?;
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// Where to write the output's files until `commit`.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the output will be once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Swaps the finished output in for the target (the earlier one, if
    /// any, is moved aside first and then removed).
    pub fn commit(mut self) -> Result<PathBuf> {
        let old = sibling(&self.target, "old");
        let had_old = self.target.exists();
        if had_old {
            if old.exists() {
                std::fs::remove_dir_all(&old).map_err(io_error(&old))?;
            }
            std::fs::rename(&self.target, &old).map_err(io_error(&self.target))?;
        }
        if let Err(source) = std::fs::rename(&self.staging, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(Error::Io {
                path: self.target.clone(),
                source,
            });
        }
        self.committed = true;
        if had_old {
            std::fs::remove_dir_all(&old).map_err(io_error(&old))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("groundseg-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn atomic_write_replaces_whole_and_leaves_no_temporary() {
        let d = temp("atomic");
        let f = d.join("a.txt");
        write_text(&f, "one").unwrap();
        write_text(&f, "two").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "two");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        // A folder in the way is refused and kept.
        std::fs::create_dir(d.join("b")).unwrap();
        assert!(write_text(&d.join("b"), "x").is_err());
        assert!(d.join("b").is_dir());
    }

    #[test]
    fn non_regular_and_oversized_inputs_are_refused() {
        let d = temp("inputs");
        assert!(read_text(&d).unwrap_err().to_string().contains("a folder"));
        assert!(read_text(&d.join("absent")).is_err());
        let big = d.join("big.toml");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_TEXT_BYTES + 1)
            .unwrap();
        assert!(read_text(&big)
            .unwrap_err()
            .to_string()
            .contains("over the"));
    }

    #[test]
    fn outputs_that_are_or_hold_inputs_are_refused() {
        let d = temp("inputs-out");
        let data = d.join("data");
        std::fs::create_dir_all(data.join("front")).unwrap();
        let f = data.join("front/1.png");
        std::fs::write(&f, b"x").unwrap();
        for out in [f.clone(), data.clone(), d.clone(), data.join("front/new")] {
            assert!(check_not_input("out", &out, &[&data]).is_err(), "{out:?}");
        }
        assert!(check_not_input("out", &d.join("report"), &[&data]).is_ok());
        // The same file by another spelling.
        let other = data.join("front/../front/1.png");
        assert!(check_not_input("out", &other, &[&f]).is_err());
    }

    #[test]
    fn output_folders_are_swapped_whole_and_foreign_folders_kept() {
        let d = temp("dirs");
        let target = d.join("report");
        let out = OutputDir::stage("out", &target, OutputKind::Report, false, &[]).unwrap();
        std::fs::write(out.path().join("metrics.json"), "1").unwrap();
        std::fs::write(out.path().join("index.html"), "1").unwrap();
        std::fs::create_dir(out.path().join("overlays")).unwrap();
        std::fs::write(out.path().join("overlays/stale.png"), "1").unwrap();
        out.commit().unwrap();
        // A second run replaces the first whole: nothing of it stays.
        let out = OutputDir::stage("out", &target, OutputKind::Report, false, &[]).unwrap();
        std::fs::write(out.path().join("metrics.json"), "2").unwrap();
        std::fs::write(out.path().join("index.html"), "2").unwrap();
        out.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("metrics.json")).unwrap(),
            "2"
        );
        assert!(!target.join("overlays/stale.png").exists());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no staging left");
        // A run that fails before its commit leaves the earlier report.
        let out = OutputDir::stage("out", &target, OutputKind::Report, false, &[]).unwrap();
        std::fs::write(out.path().join("metrics.json"), "3").unwrap();
        drop(out);
        assert_eq!(
            std::fs::read_to_string(target.join("metrics.json")).unwrap(),
            "2"
        );
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        // An earlier report with someone's notes added is not an earlier report.
        std::fs::write(target.join("notes.txt"), "mine").unwrap();
        assert!(OutputDir::stage("out", &target, OutputKind::Report, false, &[]).is_err());
        std::fs::remove_file(target.join("notes.txt")).unwrap();
        // A folder of someone else's files is refused, unless forced.
        let mine = d.join("mine");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("thesis.pdf"), "keep").unwrap();
        let err = OutputDir::stage("out", &mine, OutputKind::Report, false, &[]).unwrap_err();
        assert!(err.to_string().contains("--force"), "{err}");
        assert!(mine.join("thesis.pdf").exists());
        // A report is not a scene, and a marker-less earlier report counts.
        assert!(OutputDir::stage("out", &target, OutputKind::Scene, false, &[]).is_err());
        std::fs::remove_file(target.join(MARKER)).unwrap();
        assert!(OutputDir::stage("out", &target, OutputKind::Report, false, &[]).is_ok());
        let forced = OutputDir::stage("out", &mine, OutputKind::Report, true, &[]).unwrap();
        forced.commit().unwrap();
        assert!(!mine.join("thesis.pdf").exists());
    }
}
