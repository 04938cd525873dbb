//! The dataset layout users put their recordings in, and its loader.
//!
//! ```text
//!     DATASET/
//!       README.md                 optional: provenance
//!       <sequence>/               one or more; a DATASET whose root holds front/ is one sequence
//!         front/<frame>.png       front camera, RGB8, any size
//!         bottom/<frame>.png      bottom frame taken with that front frame (optional per frame)
//!         label/<frame>.png       8-bit grey: 255 floor, 0 obstacle, other values ignored (optional)
//!         frames.csv              optional: frame, time_s, ... one row per frame
//! ```
//!
//! Frames are ordered by file name within a sequence; the bottom-frame
//! history runs within a sequence and starts empty in each. Every problem is
//! an error naming the file; nothing here panics on bad data.

use crate::camera::Attitude;
use crate::error::{Error, Result};
use crate::frame::Frame;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One frame's files.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameFiles {
    /// The frame's name (file stem).
    pub name: String,
    /// Front image.
    pub front: PathBuf,
    /// Bottom image, if any.
    pub bottom: Option<PathBuf>,
    /// Label image, if any.
    pub label: Option<PathBuf>,
}

/// One sequence of frames.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// The sequence's name (its folder name, or the dataset's for a one-sequence root).
    pub name: String,
    /// Its folder.
    pub dir: PathBuf,
    /// Its frames, ordered by name.
    pub frames: Vec<FrameFiles>,
    /// frames.csv, when present.
    pub table: Option<Table>,
    /// The front camera's attitude per frame name, from frames.csv's
    /// `pitch_deg` and `roll_deg` columns (empty without them).
    pub attitudes: BTreeMap<String, Attitude>,
}

/// The rows of a frames.csv.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// One row per frame, as many fields as the header.
    pub rows: Vec<Vec<String>>,
}

/// One loaded frame.
#[derive(Clone, Debug)]
pub struct LoadedFrame {
    /// The frame's name.
    pub name: String,
    /// Front camera frame.
    pub front: Frame,
    /// Bottom camera frame, if recorded.
    pub bottom: Option<Frame>,
    /// Label, one byte a front pixel, if labelled.
    pub label: Option<Vec<u8>>,
}

/// A dataset on disk.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// Its root folder.
    pub root: PathBuf,
    /// Its sequences, ordered by name.
    pub sequences: Vec<Sequence>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

const IMAGE_EXTENSIONS: [&str; 4] = ["png", "jpg", "jpeg", "ppm"];

/// Image files of a folder by stem, or empty when the folder is absent.
fn images(dir: &Path) -> Result<BTreeMap<String, PathBuf>> {
    let mut out = BTreeMap::new();
    if !dir.is_dir() {
        // Absent is empty; but a name that is there and cannot be followed
        // (a symlink loop, a dangling link) or is a file is named.
        return match std::fs::symlink_metadata(dir) {
            Err(_) => Ok(out),
            Ok(_) => Err(Error::Dataset {
                path: dir.to_path_buf(),
                reason: match std::fs::metadata(dir) {
                    Err(e) => format!("cannot be followed: {e}"),
                    Ok(_) => "is not a folder".into(),
                },
            }),
        };
    }
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let path = entry.map_err(io(dir))?.path();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !ext.is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.as_str())) {
            continue;
        }
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        if let Some(previous) = out.insert(stem.clone(), path.clone()) {
            return Err(Error::Dataset {
                path,
                reason: format!(
                    "two images for frame `{stem}` (also {})",
                    previous.display()
                ),
            });
        }
    }
    Ok(out)
}

fn read_table(path: &Path) -> Result<Option<Table>> {
    if !path.exists() {
        return Ok(None);
    }
    let text = crate::files::read_text(path)?;
    parse_table(&text).map_err(|reason| Error::Dataset {
        path: path.to_path_buf(),
        reason,
    })
}

/// Parses the text of a frames.csv: a header and rows of as many
/// comma-separated fields, RFC 4180 quoting understood (a quoted field may
/// hold commas, doubled quotes and line breaks, as the reports write them);
/// unquoted fields are trimmed, blank lines skipped; `None` when it has no
/// header.
pub fn parse_table(text: &str) -> std::result::Result<Option<Table>, String> {
    let mut records = csv_records(text)?.into_iter();
    let Some((_, header)) = records.next() else {
        return Ok(None);
    };
    let mut rows = Vec::new();
    for (line, row) in records {
        if row.len() != header.len() {
            return Err(format!(
                "row at line {line} has {} fields, the header {}",
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok(Some(Table { header, rows }))
}

/// The camera angles a frames.csv gives: per `frame`, its `pitch_deg`
/// (negative nose down) and `roll_deg` (positive right side down), both
/// finite and under 90 degrees in magnitude. Neither column: none; one
/// without the other, a blank or bad value, or a frame named twice: an
/// error naming the row and field.
pub fn attitudes(table: &Table) -> std::result::Result<BTreeMap<String, Attitude>, String> {
    let column = |name: &str| table.header.iter().position(|h| h == name);
    let (pitch, roll) = match (column("pitch_deg"), column("roll_deg")) {
        (None, None) => return Ok(BTreeMap::new()),
        (Some(p), Some(r)) => (p, r),
        (Some(_), None) => return Err("has `pitch_deg` but no `roll_deg` column".into()),
        (None, Some(_)) => return Err("has `roll_deg` but no `pitch_deg` column".into()),
    };
    let frame = column("frame").ok_or("has camera angles but no `frame` column")?;
    let mut out = BTreeMap::new();
    for (k, row) in table.rows.iter().enumerate() {
        let angle = |i: usize| -> std::result::Result<f64, String> {
            let field = &table.header[i];
            let v: f64 = row[i].parse().map_err(|_| {
                format!(
                    "row {} (frame `{}`): {field} `{}` is not a number",
                    k + 1,
                    row[frame],
                    row[i]
                )
            })?;
            if !v.is_finite() || v.abs() >= 90.0 {
                return Err(format!(
                    "row {} (frame `{}`): {field} {v} is not a finite angle under 90 degrees",
                    k + 1,
                    row[frame]
                ));
            }
            Ok(v.to_radians())
        };
        let a = Attitude {
            pitch: angle(pitch)?,
            roll: angle(roll)?,
        };
        if out.insert(row[frame].clone(), a).is_some() {
            return Err(format!(
                "row {}: frame `{}` is named twice",
                k + 1,
                row[frame]
            ));
        }
    }
    Ok(out)
}

/// The records of a CSV text with the line each starts on (blank lines
/// are no record).
fn csv_records(text: &str) -> std::result::Result<Vec<(usize, Vec<String>)>, String> {
    let mut out = Vec::new();
    let (mut record, mut field) = (Vec::new(), String::new());
    let (mut quoted, mut was_quoted, mut line, mut start) = (false, false, 1, 1);
    let mut chars = text.chars().peekable();
    let end_field = |field: &mut String, was_quoted: &mut bool, record: &mut Vec<String>| {
        let f = std::mem::take(field);
        record.push(if *was_quoted { f } else { f.trim().to_string() });
        *was_quoted = false;
    };
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => {
                    line += (c == '\n') as usize;
                    field.push(c);
                }
            }
            continue;
        }
        match c {
            '"' if field.trim().is_empty() && !was_quoted => {
                field.clear();
                quoted = true;
                was_quoted = true;
            }
            '"' => return Err(format!("line {line}: a quote inside an unquoted field")),
            ',' => end_field(&mut field, &mut was_quoted, &mut record),
            '\n' => {
                end_field(&mut field, &mut was_quoted, &mut record);
                let blank = record.len() == 1 && record[0].is_empty();
                if !blank {
                    out.push((start, std::mem::take(&mut record)));
                }
                record.clear();
                line += 1;
                start = line;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            _ => field.push(c),
        }
    }
    if quoted {
        return Err(format!("line {start}: a quoted field is not closed"));
    }
    end_field(&mut field, &mut was_quoted, &mut record);
    if !(record.len() == 1 && record[0].is_empty()) {
        out.push((start, record));
    }
    Ok(out)
}

impl Sequence {
    fn open(name: String, dir: &Path) -> Result<Sequence> {
        let fronts = images(&dir.join("front"))?;
        let bottoms = images(&dir.join("bottom"))?;
        let labels = images(&dir.join("label"))?;
        for (kind, map) in [("bottom", &bottoms), ("label", &labels)] {
            if let Some((stem, path)) = map.iter().find(|(stem, _)| !fronts.contains_key(*stem)) {
                return Err(Error::Dataset {
                    path: path.clone(),
                    reason: format!("{kind} image of frame `{stem}` has no front/{stem} image"),
                });
            }
        }
        if fronts.is_empty() {
            return Err(Error::Dataset {
                path: dir.join("front"),
                reason: "no front images".into(),
            });
        }
        let frames = fronts
            .into_iter()
            .map(|(stem, front)| FrameFiles {
                bottom: bottoms.get(&stem).cloned(),
                label: labels.get(&stem).cloned(),
                name: stem,
                front,
            })
            .collect();
        let csv = dir.join("frames.csv");
        let table = read_table(&csv)?;
        let attitudes = match &table {
            None => BTreeMap::new(),
            Some(t) => attitudes(t).map_err(|reason| Error::Dataset { path: csv, reason })?,
        };
        Ok(Sequence {
            name,
            dir: dir.to_path_buf(),
            frames,
            table,
            attitudes,
        })
    }

    /// Loads frame `i`, checking the label against the front frame.
    pub fn load(&self, i: usize) -> Result<LoadedFrame> {
        let files = &self.frames[i];
        let front = Frame::load(&files.front)?;
        let bottom = files.bottom.as_deref().map(Frame::load).transpose()?;
        let label = match &files.label {
            None => None,
            Some(path) => Some(load_label(path, front.width, front.height)?),
        };
        let front = front.taken_at(self.attitudes.get(&files.name).copied());
        Ok(LoadedFrame {
            name: files.name.clone(),
            front,
            bottom,
            label,
        })
    }
}

/// Reads a label: 8-bit grey, the size of its front frame (checked in the
/// header, before decoding), 255 floor and 0 obstacle. A label with no 0
/// or 255 pixel, or one drawn as 0/1, is an error: it would score nothing,
/// or score every pixel as obstacle.
pub fn load_label(path: &Path, width: u32, height: u32) -> Result<Vec<u8>> {
    let err = |reason: String| Error::Dataset {
        path: path.to_path_buf(),
        reason,
    };
    let img = crate::frame::decode_checked(path, |w, h| {
        if (w, h) == (width, height) {
            Ok(())
        } else {
            Err(format!(
                "label is {w}x{h}, its front frame {width}x{height}"
            ))
        }
    })
    .map_err(err)?;
    let image::DynamicImage::ImageLuma8(grey) = img else {
        return Err(err(format!(
            "a label must be 8-bit grey, this one is {:?}",
            img.color()
        )));
    };
    let label = grey.into_raw();
    check_label_values(&label).map_err(err)?;
    Ok(label)
}

/// Refuses label values that cannot mean 255 floor, 0 obstacle.
pub fn check_label_values(label: &[u8]) -> std::result::Result<(), String> {
    let mut counts = [0u64; 256];
    for &v in label {
        counts[v as usize] += 1;
    }
    let (obstacle, floor) = (counts[0], counts[255]);
    if floor == 0 && counts[1] > 0 && counts[0] + counts[1] == label.len() as u64 {
        return Err(
            "the label holds only 0 and 1: floor is 255, obstacle 0 (scale it by 255)".into(),
        );
    }
    if floor + obstacle == 0 {
        let lo = counts.iter().position(|&c| c > 0).unwrap_or(0);
        let hi = counts.iter().rposition(|&c| c > 0).unwrap_or(0);
        return Err(format!(
            "no pixel is 0 (obstacle) or 255 (floor); values {lo}..{hi}: nothing to score"
        ));
    }
    Ok(())
}

impl Dataset {
    /// Opens a dataset: a root holding front/ is one sequence; otherwise
    /// every sub-folder holding front/ is a sequence.
    pub fn open(root: &Path) -> Result<Dataset> {
        if !root.is_dir() {
            return Err(Error::Dataset {
                path: root.to_path_buf(),
                reason: "no such dataset folder".into(),
            });
        }
        let name_of = |p: &Path| {
            p.file_name().map_or_else(
                || p.display().to_string(),
                |n| n.to_string_lossy().to_string(),
            )
        };
        let mut sequences = Vec::new();
        if root.join("front").is_dir() {
            sequences.push(Sequence::open(name_of(root), root)?);
        } else {
            let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
                .map_err(io(root))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.join("front").is_dir())
                .collect();
            dirs.sort();
            for d in dirs {
                sequences.push(Sequence::open(name_of(&d), &d)?);
            }
        }
        if sequences.is_empty() {
            return Err(Error::Dataset {
                path: root.to_path_buf(),
                reason: "no sequence: neither front/ nor sub-folders with front/".into(),
            });
        }
        Ok(Dataset {
            root: root.to_path_buf(),
            sequences,
        })
    }

    /// Takes every frame that frames.csv gives no camera angles for as
    /// shot by a level camera (pitch and roll 0), for the `below-horizon`
    /// floor region; returns how many frames that was. An experiment for
    /// sets without angles: hand-held photos are seldom level.
    pub fn assume_level(&mut self) -> usize {
        let mut assumed = 0;
        for s in &mut self.sequences {
            for f in &s.frames {
                if !s.attitudes.contains_key(&f.name) {
                    s.attitudes.insert(f.name.clone(), Attitude::default());
                    assumed += 1;
                }
            }
        }
        assumed
    }

    /// Opens every dataset of a list, in order; the first that fails is the error.
    pub fn open_all(roots: &[PathBuf]) -> Result<Vec<Dataset>> {
        roots.iter().map(|r| Dataset::open(r)).collect()
    }

    /// Frames in all sequences.
    pub fn frame_count(&self) -> usize {
        self.sequences.iter().map(|s| s.frames.len()).sum()
    }

    /// The dataset's name: its root folder's name, or `dataset` for a
    /// root that has none (such as `/` or `..`).
    pub fn name(&self) -> String {
        self.root
            .file_name()
            .map_or("dataset".into(), |n| n.to_string_lossy().into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_folder_that_cannot_be_followed_is_named_not_empty() {
        let dir = std::env::temp_dir().join(format!("groundseg-ds-loop-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let label = dir.join("label");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&label, &label).unwrap();
            let e = images(&label).unwrap_err().to_string();
            assert!(
                e.contains("label") && e.contains("cannot be followed"),
                "{e}"
            );
            std::fs::remove_file(&label).unwrap();
        }
        std::fs::write(&label, "not a folder").unwrap();
        let e = images(&label).unwrap_err().to_string();
        assert!(e.contains("is not a folder"), "{e}");
        std::fs::remove_file(&label).unwrap();
        assert!(images(&label).unwrap().is_empty(), "absent is empty");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn frames_csv_reads_quoted_fields_as_the_reports_write_them() {
        let text =
            "frame,note, time_s\r\n000001,\"a, b\",0.5\n\n000002,\"say \"\"hi\"\"\nthere\", 1.0\n";
        let t = parse_table(text).unwrap().unwrap();
        assert_eq!(t.header, ["frame", "note", "time_s"]);
        assert_eq!(t.rows[0], ["000001", "a, b", "0.5"]);
        assert_eq!(t.rows[1], ["000002", "say \"hi\"\nthere", "1.0"]);
        // What the reports write reads back.
        let field = crate::html::csv_field("x,\"y\"");
        let t = parse_table(&format!("a,b\n{field},2\n")).unwrap().unwrap();
        assert_eq!(t.rows[0], ["x,\"y\"", "2"]);
        let e = parse_table("a,b\n1,\"open\n").unwrap_err();
        assert!(e.contains("line 2: a quoted field is not closed"), "{e}");
        let e = parse_table("a,b\n1,x\"y\n").unwrap_err();
        assert!(e.contains("line 2: a quote inside"), "{e}");
        let e = parse_table("a,b\n1,2\n3\n").unwrap_err();
        assert!(
            e.contains("row at line 3 has 1 fields, the header 2"),
            "{e}"
        );
        assert!(parse_table("\n\n").unwrap().is_none());
    }

    #[test]
    fn a_dataset_is_named_by_its_folder() {
        let named = |root: &str| {
            let d = Dataset {
                root: PathBuf::from(root),
                sequences: Vec::new(),
            };
            d.name()
        };
        assert_eq!(named("fixtures/scenes/patchwork"), "patchwork");
        assert_eq!(named("fixtures/scenes/patchwork/"), "patchwork");
        assert_eq!(named(".."), "dataset");
    }

    #[test]
    fn a_list_opens_in_order_and_fails_at_its_first_bad_dataset() {
        let base = std::env::temp_dir().join(format!("groundseg-open-all-{}", std::process::id()));
        for d in ["one", "two"] {
            std::fs::create_dir_all(base.join(d).join("front")).unwrap();
            image::RgbImage::new(8, 8)
                .save(base.join(d).join("front/a.png"))
                .unwrap();
        }
        let sets = Dataset::open_all(&[base.join("two"), base.join("one")]).unwrap();
        let names: Vec<String> = sets.iter().map(Dataset::name).collect();
        assert_eq!(names, ["two", "one"]);
        assert!(Dataset::open_all(&[]).unwrap().is_empty());
        let e = Dataset::open_all(&[base.join("one"), base.join("absent")]).unwrap_err();
        assert!(e.to_string().contains("absent"), "{e}");
        std::fs::remove_dir_all(base).unwrap();
    }

    #[test]
    fn frames_csv_camera_angles_are_read_and_checked() {
        let table = |text: &str| parse_table(text).unwrap().unwrap();
        let t = table("frame,pitch_deg,roll_deg\n000001,-12.5,3\n000002,0,0\n");
        let a = attitudes(&t).unwrap();
        assert_eq!(a.len(), 2);
        assert!((a["000001"].pitch - (-12.5f64).to_radians()).abs() < 1e-15);
        assert!((a["000001"].roll - 3f64.to_radians()).abs() < 1e-15);
        assert!(attitudes(&table("frame,time_s\n000001,0\n"))
            .unwrap()
            .is_empty());
        for (text, says) in [
            ("frame,pitch_deg\n1,0\n", "no `roll_deg`"),
            ("frame,roll_deg\n1,0\n", "no `pitch_deg`"),
            ("time,pitch_deg,roll_deg\n1,0,0\n", "no `frame`"),
            (
                "frame,pitch_deg,roll_deg\n1,NaN,0\n",
                "pitch_deg NaN is not a finite angle",
            ),
            (
                "frame,pitch_deg,roll_deg\n1,0,90\n",
                "roll_deg 90 is not a finite angle",
            ),
            (
                "frame,pitch_deg,roll_deg\n1,0,\n",
                "roll_deg `` is not a number",
            ),
            (
                "frame,pitch_deg,roll_deg\n1,0,0\n1,1,1\n",
                "frame `1` is named twice",
            ),
        ] {
            let e = attitudes(&table(text)).unwrap_err();
            assert!(e.contains(says), "{text:?}: {e}");
        }
    }
}
