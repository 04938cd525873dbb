//! YUV 4:2:0 ↔ the engine's RGB, in integers (BT.601; docs/PROTOCOL.md,
//! "Colour"). `>>` on a negative i32 is an arithmetic shift (floor), in
//! Rust as in the formulas.
//!
//! Limited ("video") range, Y 16..235 and U, V 16..240, the H.264 default:
//!   R = clip((298(Y−16) + 409(V−128) + 128) >> 8)
//!   G = clip((298(Y−16) − 100(U−128) − 208(V−128) + 128) >> 8)
//!   B = clip((298(Y−16) + 516(U−128) + 128) >> 8)
//! Full range (video_full_range_flag = 1 in the SPS's VUI):
//!   R = clip((256Y + 359(V−128) + 128) >> 8)
//!   G = clip((256Y − 88(U−128) − 183(V−128) + 128) >> 8)
//!   B = clip((256Y + 454(U−128) + 128) >> 8)
//! with clip to 0..=255. Each chroma sample serves its 2x2 block (nearest).
//!
//! The encoder's side (limited range), per pixel then averaged per block:
//!   Y = ((66R + 129G + 25B + 128) >> 8) + 16
//!   U = ((−38R − 74G + 112B + 128) >> 8) + 128
//!   V = ((112R − 94G − 18B + 128) >> 8) + 128
//! and a block's U, V = (sum of its (up to) four + count/2) / count.

use crate::frame::{pack, unpack, Frame};

/// Planes of a YUV 4:2:0 picture, tightly packed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Yuv420 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// width x height luma samples.
    pub y: Vec<u8>,
    /// ⌈width/2⌉ x ⌈height/2⌉ samples.
    pub u: Vec<u8>,
    /// ⌈width/2⌉ x ⌈height/2⌉ samples.
    pub v: Vec<u8>,
}

/// The sample range the stream signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Range {
    /// Y 16..235, chroma 16..240 (H.264's default).
    Limited,
    /// 0..255.
    Full,
}

fn clip(v: i32) -> u8 {
    v.clamp(0, 255) as u8
}

/// One pixel to RGB.
pub fn to_rgb(y: u8, u: u8, v: u8, range: Range) -> [u8; 3] {
    let (u, v) = (u as i32 - 128, v as i32 - 128);
    let l = match range {
        Range::Limited => 298 * (y as i32 - 16),
        Range::Full => 256 * y as i32,
    };
    let (rv, gu, gv, bu) = match range {
        Range::Limited => (409, 100, 208, 516),
        Range::Full => (359, 88, 183, 454),
    };
    [
        clip((l + rv * v + 128) >> 8),
        clip((l - gu * u - gv * v + 128) >> 8),
        clip((l + bu * u + 128) >> 8),
    ]
}

/// One pixel to limited-range Y, U, V.
pub fn from_rgb(r: u8, g: u8, b: u8) -> [i32; 3] {
    let (r, g, b) = (r as i32, g as i32, b as i32);
    [
        ((66 * r + 129 * g + 25 * b + 128) >> 8) + 16,
        ((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128,
        ((112 * r - 94 * g - 18 * b + 128) >> 8) + 128,
    ]
}

impl Yuv420 {
    /// Chroma plane width.
    pub fn chroma_width(&self) -> u32 {
        self.width.div_ceil(2)
    }

    /// The picture as an engine frame.
    pub fn to_frame(&self, range: Range) -> Frame {
        let (w, cw) = (self.width as usize, self.chroma_width() as usize);
        let mut pixels = Vec::with_capacity(w * self.height as usize);
        for y in 0..self.height as usize {
            for x in 0..w {
                let c = (y / 2) * cw + x / 2;
                let [r, g, b] = to_rgb(self.y[y * w + x], self.u[c], self.v[c], range);
                pixels.push(pack(r, g, b));
            }
        }
        Frame::new(self.width, self.height, pixels)
    }

    /// An engine frame as limited-range YUV 4:2:0.
    pub fn from_frame(f: &Frame) -> Yuv420 {
        let (w, h) = (f.width as usize, f.height as usize);
        let (cw, ch) = (w.div_ceil(2), h.div_ceil(2));
        let mut out = Yuv420 {
            width: f.width,
            height: f.height,
            y: vec![0; w * h],
            u: vec![0; cw * ch],
            v: vec![0; cw * ch],
        };
        let mut sums = vec![[0i32; 3]; cw * ch];
        for y in 0..h {
            for x in 0..w {
                let [r, g, b] = unpack(f.pixels[y * w + x]);
                let yuv = from_rgb(r, g, b);
                out.y[y * w + x] = yuv[0] as u8;
                let s = &mut sums[(y / 2) * cw + x / 2];
                s[0] += yuv[1];
                s[1] += yuv[2];
                s[2] += 1;
            }
        }
        for (k, [su, sv, n]) in sums.into_iter().enumerate() {
            out.u[k] = ((su + n / 2) / n) as u8;
            out.v[k] = ((sv + n / 2) / n) as u8;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_colours() {
        // Limited range: black, white and mid grey, and the primaries.
        assert_eq!(to_rgb(16, 128, 128, Range::Limited), [0, 0, 0]);
        assert_eq!(to_rgb(235, 128, 128, Range::Limited), [255, 255, 255]);
        assert_eq!(to_rgb(0, 128, 128, Range::Full), [0, 0, 0]);
        assert_eq!(to_rgb(255, 128, 128, Range::Full), [255, 255, 255]);
        assert_eq!(from_rgb(255, 255, 255), [235, 128, 128]);
        assert_eq!(from_rgb(0, 0, 0), [16, 128, 128]);
        let red = from_rgb(255, 0, 0);
        assert_eq!(red, [82, 90, 240]);
        let back = to_rgb(red[0] as u8, red[1] as u8, red[2] as u8, Range::Limited);
        assert!(back[0] >= 250 && back[1] <= 3 && back[2] <= 3, "{back:?}");
    }

    #[test]
    fn round_trip_of_a_frame_is_close() {
        let px: Vec<u32> = (0..15u32)
            .map(|i| pack((i * 17) as u8, 200 - i as u8 * 9, 90))
            .collect();
        let f = Frame::new(5, 3, px);
        let yuv = Yuv420::from_frame(&f);
        assert_eq!((yuv.u.len(), yuv.y.len()), (6, 15));
        let g = yuv.to_frame(Range::Limited);
        for (a, b) in f.pixels.iter().zip(&g.pixels) {
            let (a, b) = (unpack(*a), unpack(*b));
            for c in 0..3 {
                assert!((a[c] as i32 - b[c] as i32).abs() <= 60, "{a:?} {b:?}");
            }
        }
    }
}
