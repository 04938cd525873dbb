//! Frames in memory and on disk: packed RGB frames, reading PNG (and the
//! other formats `image` decodes) with conversion of grey, RGBA and 16-bit
//! images to RGB8, writing masks and overlays.

use crate::camera::Attitude;
use crate::error::{Error, Result};
use std::path::Path;
use std::time::Instant;

/// Largest frame side the engine accepts.
pub const MAX_SIDE: u32 = 4096;
/// Largest frame area the engine accepts: any frame within the side bound
/// (4096x4096 = 2^24 pixels; 4096x2160 fits), see docs/SPEC.md.
pub const MAX_PIXELS: u32 = MAX_SIDE * MAX_SIDE;

/// Checks a frame size against the engine's bounds.
pub fn check_size(width: u32, height: u32) -> Result<()> {
    let fail = |reason: &str| {
        Err(Error::FrameSize {
            width,
            height,
            reason: reason.to_string(),
        })
    };
    if width == 0 || height == 0 {
        return fail("the image is empty");
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return fail("a side is over 4096 pixels");
    }
    Ok(())
}

/// An RGB8 frame, one word a pixel: R | G<<8 | B<<16.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Packed pixels, row-major.
    pub pixels: Vec<u32>,
    /// When the frame was captured, on this host's monotonic clock (a live
    /// link sets it when the frame arrives; files have none). Results
    /// carry it on, so a command can tell the age of the image it came from.
    pub captured: Option<Instant>,
    /// The camera's pitch and roll when the frame was taken, where known
    /// (navdata's angles in flight, frames.csv's in a dataset). The
    /// `below-horizon` floor region cuts the mask at the horizon they give.
    pub attitude: Option<Attitude>,
}

impl Frame {
    /// A frame from packed pixels.
    pub fn new(width: u32, height: u32, pixels: Vec<u32>) -> Frame {
        assert_eq!(pixels.len(), width as usize * height as usize, "frame size");
        Frame {
            width,
            height,
            pixels,
            captured: None,
            attitude: None,
        }
    }

    /// The same frame stamped with its capture time.
    pub fn captured_at(mut self, t: Instant) -> Frame {
        self.captured = Some(t);
        self
    }

    /// The same frame taken at `attitude` (None: not known).
    pub fn taken_at(mut self, attitude: Option<Attitude>) -> Frame {
        self.attitude = attitude;
        self
    }

    /// Rows `first..first + rows` of the frame, as a frame of their own
    /// (with the same capture time and attitude).
    pub fn rows(&self, first: u32, rows: u32) -> Frame {
        let (a, b) = (first * self.width, (first + rows) * self.width);
        Frame {
            width: self.width,
            height: rows,
            pixels: self.pixels[a as usize..b as usize].to_vec(),
            captured: self.captured,
            attitude: self.attitude,
        }
    }

    /// A frame from an RGB8 image.
    pub fn from_rgb(img: &image::RgbImage) -> Frame {
        let pixels = img.pixels().map(|p| pack(p.0[0], p.0[1], p.0[2])).collect();
        Frame::new(img.width(), img.height(), pixels)
    }

    /// The frame as an RGB8 image.
    pub fn to_rgb(&self) -> image::RgbImage {
        let mut img = image::RgbImage::new(self.width, self.height);
        for (p, &w) in img.pixels_mut().zip(&self.pixels) {
            *p = image::Rgb(unpack(w));
        }
        img
    }

    /// Reads an image file as RGB8: grey, grey+alpha, RGBA and 16-bit
    /// images are converted (alpha dropped, 16-bit scaled to 8). The size
    /// in the file's header is checked against the engine's bounds
    /// (`check_size`) before anything is decoded; a FIFO or device, an
    /// empty, oversized or unreadable image is an error naming the file.
    pub fn load(path: &Path) -> Result<Frame> {
        let img = decode_checked(path, |w, h| check_size(w, h).map_err(|e| e.to_string()))
            .map_err(|reason| Error::Image {
                path: path.to_path_buf(),
                reason,
            })?;
        Ok(Frame::from_rgb(&img.to_rgb8()))
    }
}

/// The most a decoder may allocate: an image at the engine's largest
/// size in the widest format (RGBA, 16 bits a channel), with room to spare.
const DECODE_ALLOC: u64 = MAX_PIXELS as u64 * 8 * 2;

/// Decodes an image file, in this order: it must be a regular file (a
/// FIFO would block); its format is guessed from its first bytes; the
/// dimensions in its header go to `fits`, which may refuse them; only then
/// is it decoded, with the decoder's allocations bounded. The error is the
/// reason, for the caller to pair with the file's name.
pub fn decode_checked(
    path: &Path,
    fits: impl FnOnce(u32, u32) -> std::result::Result<(), String>,
) -> std::result::Result<image::DynamicImage, String> {
    crate::files::regular_file(path).map_err(Error::reason)?;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    decode_from(std::io::BufReader::new(file), fits)
}

/// `decode_checked` of bytes already open: the format guessed, the header's
/// dimensions given to `fits`, then decoded with bounded allocations.
pub fn decode_from(
    input: impl std::io::BufRead + std::io::Seek,
    fits: impl FnOnce(u32, u32) -> std::result::Result<(), String>,
) -> std::result::Result<image::DynamicImage, String> {
    let mut reader = image::ImageReader::new(input)
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(DECODE_ALLOC);
    reader.limits(limits);
    let decoder = reader
        .into_decoder()
        .map_err(|e| format!("cannot decode: {e}"))?;
    let (w, h) = image::ImageDecoder::dimensions(&decoder);
    fits(w, h)?;
    image::DynamicImage::from_decoder(decoder).map_err(|e| format!("cannot decode: {e}"))
}

/// Packs one RGB8 pixel.
pub fn pack(r: u8, g: u8, b: u8) -> u32 {
    r as u32 | (g as u32) << 8 | (b as u32) << 16
}

/// Unpacks one pixel.
pub fn unpack(w: u32) -> [u8; 3] {
    [w as u8, (w >> 8) as u8, (w >> 16) as u8]
}

/// Writes an 8-bit grey PNG (a mask: 255 floor, 0 obstacle).
pub fn save_mask(path: &Path, width: u32, height: u32, mask: &[u8]) -> Result<()> {
    let img = image::GrayImage::from_raw(width, height, mask.to_vec()).expect("mask size");
    crate::files::write_png(path, &img)
}

/// The thesis's picture of a segmentation: floor tinted green, obstacles red.
pub fn overlay(frame: &Frame, mask: &[u8]) -> image::RgbImage {
    let mut img = frame.to_rgb();
    for (p, &m) in img.pixels_mut().zip(mask) {
        let tint: [u16; 3] = if m == 255 { [0, 255, 0] } else { [255, 0, 0] };
        for (c, t) in p.0.iter_mut().zip(tint) {
            *c = ((*c as u16 + t) / 2) as u8;
        }
    }
    img
}

/// Writes an RGB8 PNG (whole or not at all: `files::write_png`).
pub fn save_rgb(path: &Path, img: &image::RgbImage) -> Result<()> {
    crate::files::write_png(path, img)
}

/// The file name of a feature plane: its name with spaces and `+` made `_`.
pub fn plane_file_name(name: &str) -> String {
    format!("{}.png", name.replace([' ', '+'], "_"))
}

/// Writes each named feature plane of a `width` x `height` frame into
/// `dir` as a 16-bit grey PNG (`plane_file_name`), values clamped to 65535.
pub fn save_feature_planes(
    dir: &Path,
    width: u32,
    height: u32,
    planes: &[(String, Vec<u32>)],
) -> Result<()> {
    for (name, plane) in planes {
        let data: Vec<u16> = plane.iter().map(|&v| v.min(65535) as u16).collect();
        let path = dir.join(plane_file_name(name));
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(width, height, data)
            .ok_or_else(|| Error::Image {
                path: path.clone(),
                reason: format!(
                    "the plane holds {} values, not {width}x{height}",
                    plane.len()
                ),
            })?;
        crate::files::write_png(&path, &img)?;
    }
    Ok(())
}

#[cfg(test)]
mod plane_tests {
    use super::*;

    #[test]
    fn planes_are_written_clamped_under_their_names() {
        let dir = std::env::temp_dir().join(format!("groundseg-planes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let planes = vec![("H mean+std".to_string(), vec![0, 70000, 5, 65535])];
        save_feature_planes(&dir, 2, 2, &planes).unwrap();
        let img = image::open(dir.join("H_mean_std.png"))
            .unwrap()
            .into_luma16();
        assert_eq!(img.into_raw(), vec![0, 65535, 5, 65535]);
        let short = vec![("x".to_string(), vec![1])];
        let e = save_feature_planes(&dir, 2, 2, &short).unwrap_err();
        assert!(e.to_string().contains("x.png"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
