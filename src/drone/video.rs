//! H.264 video of PaVE frames to engine frames, and back (docs/PROTOCOL.md,
//! "H.264"). The AR.Drone 2 sends Constrained Baseline, coded 640x368 and
//! displayed 640x360; an IDR (with SPS and PPS) comes every 15 frames.
//!
//! `VideoDecoder` decodes with openh264, concealment on (`h264`), and
//! keeps pictures honest: it starts at an IDR; after a lost frame (a gap in
//! `frame_number`) or a frame openh264 reports damaged it goes on decoding,
//! and marks every picture up to the next intact IDR `concealed` (its
//! references hold guessed areas), so that one bad frame costs at most
//! that frame, and the station never steers forward on a guess. Pictures
//! are cropped to the header's display size and converted by `yuv` with
//! the range the SPS signals. `VideoEncoder` (for the emulator) turns
//! engine frames into PaVE frames.

use super::h264;
use super::pave::{FrameType, PaveFrame, PaveHeader};
use super::yuv::{Range, Yuv420};
use crate::frame::Frame;

/// A frame the decoder could not use.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum VideoError {
    /// openh264 refused the payload.
    #[error("H.264 frame {frame_number}: cannot decode: {reason}")]
    Decode {
        /// The PaVE frame number.
        frame_number: u32,
        /// openh264's message.
        reason: String,
    },
    /// A decoded picture smaller than the header's display size, or of an
    /// odd size the engine does not accept.
    #[error(
        "H.264 frame {frame_number}: decoded {}x{} does not hold the display size",
        .decoded.0,
        .decoded.1
    )]
    Size {
        /// The PaVE frame number.
        frame_number: u32,
        /// Decoded width and height.
        decoded: (u32, u32),
    },
    /// The encoder failed.
    #[error("H.264 encoder: {0}")]
    Encode(String),
}

/// Counts of what the decoder did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VideoStats {
    /// Pictures returned.
    pub pictures: u64,
    /// Of those, pictures marked concealed.
    pub concealed: u64,
    /// Of those, the last picture repeated for a frame openh264 could not
    /// reconstruct at all (also concealed).
    pub repeated: u64,
    /// Frames dropped while waiting for the first IDR.
    pub dropped: u64,
    /// Gaps in the frame numbers.
    pub gaps: u64,
    /// Frames openh264 reported damaged (concealed or refused).
    pub errors: u64,
}

/// One decoded picture.
#[derive(Clone, Debug)]
pub struct Picture {
    /// The PaVE frame number.
    pub frame_number: u32,
    /// The PaVE timestamp, milliseconds.
    pub timestamp: u32,
    /// The cropped planes.
    pub yuv: Yuv420,
    /// The range the stream signalled.
    pub range: Range,
    /// Whether any part of it may be a guess: decoded after a lost or
    /// damaged frame and before the next intact IDR. Never a reason for
    /// forward motion.
    pub concealed: bool,
}

impl Picture {
    /// The picture as an engine frame.
    pub fn to_frame(&self) -> Frame {
        self.yuv.to_frame(self.range)
    }
}

/// Decodes a PaVE stream's payloads.
pub struct VideoDecoder {
    /// Made at the first IDR (a stream that never syncs never needs one).
    decoder: Option<openh264::decoder::Decoder>,
    /// openh264's concealment mode (`h264::CONCEALMENT` unless compared).
    concealment: i32,
    synced: bool,
    /// Whether the references hold concealed areas (since a loss or a
    /// damaged frame, until an intact IDR).
    damaged: bool,
    last: Option<u32>,
    /// The last picture given, repeated for a frame that gives none.
    previous: Option<Yuv420>,
    range: Range,
    stats: VideoStats,
}

impl VideoDecoder {
    /// A decoder waiting for its first IDR (openh264 is opened then).
    pub fn new() -> Result<VideoDecoder, VideoError> {
        VideoDecoder::with_concealment(h264::CONCEALMENT)
    }

    /// A decoder with openh264's concealment `mode` (0 off, 1 to 7: its
    /// `ERROR_CON_IDC` modes), to compare them.
    pub fn with_concealment(mode: i32) -> Result<VideoDecoder, VideoError> {
        Ok(VideoDecoder {
            decoder: None,
            concealment: mode,
            synced: false,
            damaged: false,
            last: None,
            previous: None,
            range: Range::Limited,
            stats: VideoStats::default(),
        })
    }

    /// What it did so far.
    pub fn stats(&self) -> VideoStats {
        self.stats
    }

    /// Whether it is decoding (false until the first IDR).
    pub fn synced(&self) -> bool {
        self.synced
    }

    /// Whether the pictures it gives now are marked concealed.
    pub fn concealing(&self) -> bool {
        self.damaged
    }

    /// Decodes one frame: a picture (marked `concealed` while the
    /// references are damaged), `Ok(None)` when the frame comes before the
    /// first IDR or holds none, or the error of a frame that gave no
    /// picture (decoding goes on: the next frames are concealed).
    pub fn push(&mut self, frame: &PaveFrame) -> Result<Option<Picture>, VideoError> {
        let h = &frame.header;
        let n = h.frame_number;
        let idr = h.frame_type == FrameType::Idr;
        if let Some(last) = self.last {
            if n != last.wrapping_add(1) && self.synced {
                self.stats.gaps += 1;
                self.damaged = true;
            }
        }
        self.last = Some(n);
        if idr {
            self.synced = true;
            if let Some(full) = sps_full_range(&frame.payload) {
                self.range = if full { Range::Full } else { Range::Limited };
            }
        }
        if !self.synced {
            self.stats.dropped += 1;
            return Ok(None);
        }
        let decode_error = |reason: String| VideoError::Decode {
            frame_number: n,
            reason,
        };
        if self.decoder.is_none() {
            let d = h264::open_with(self.concealment)
                .map_err(|e| decode_error(format!("cannot open the decoder: {e}")))?;
            self.decoder = Some(d);
        }
        let decoder = self.decoder.as_mut().expect("made above");
        let outcome = h264::decode(decoder, &frame.payload).map_err(decode_error)?;
        if outcome.damaged() {
            self.stats.errors += 1;
            self.damaged = true;
        } else if idr {
            self.damaged = false; // an intact IDR refers to nothing before it
        }
        let Some(planes) = outcome.planes else {
            if !outcome.damaged() {
                return Ok(None);
            }
            // Nothing of the frame could be reconstructed: its picture is
            // the last one (frame-copy concealment), marked.
            let Some(yuv) = self.previous.clone() else {
                return Err(decode_error(format!(
                    "openh264 state {:#x}, no picture",
                    outcome.state
                )));
            };
            self.stats.repeated += 1;
            return Ok(Some(self.give(frame, yuv)));
        };
        let (dw, dh) = planes.size;
        let (w, h_) = (h.display_width as usize, h.display_height as usize);
        let (w, hgt) = if w == 0 || h_ == 0 { (dw, dh) } else { (w, h_) };
        if w > dw || hgt > dh || dh % 2 == 1 {
            self.damaged = true;
            return Err(VideoError::Size {
                frame_number: n,
                decoded: (dw as u32, dh as u32),
            });
        }
        let crop = |plane: &[u8], stride: usize, cw: usize, ch: usize| -> Vec<u8> {
            (0..ch)
                .flat_map(|r| plane[r * stride..r * stride + cw].iter().copied())
                .collect()
        };
        let (cw, ch) = (w.div_ceil(2), hgt.div_ceil(2));
        let (sy, sc) = planes.strides;
        let yuv = Yuv420 {
            width: w as u32,
            height: hgt as u32,
            y: crop(&planes.y, sy, w, hgt),
            u: crop(&planes.u, sc, cw, ch),
            v: crop(&planes.v, sc, cw, ch),
        };
        Ok(Some(self.give(frame, yuv)))
    }

    /// Counts and stamps a picture of `frame`, and keeps it to repeat.
    fn give(&mut self, frame: &PaveFrame, yuv: Yuv420) -> Picture {
        self.stats.pictures += 1;
        self.stats.concealed += self.damaged as u64;
        self.previous = Some(yuv.clone());
        Picture {
            frame_number: frame.header.frame_number,
            timestamp: frame.header.timestamp,
            yuv,
            range: self.range,
            concealed: self.damaged,
        }
    }
}

/// Reads bits of an RBSP (emulation prevention removed).
struct Bits {
    b: Vec<u8>,
    at: usize,
}

impl Bits {
    fn bit(&mut self) -> Option<u32> {
        let byte = *self.b.get(self.at / 8)?;
        let v = (byte >> (7 - self.at % 8)) & 1;
        self.at += 1;
        Some(v as u32)
    }

    fn bits(&mut self, n: u32) -> Option<u32> {
        (0..n).try_fold(0u32, |v, _| Some(v << 1 | self.bit()?))
    }

    /// Exp-Golomb ue(v), at most 31 leading zeros.
    fn ue(&mut self) -> Option<u32> {
        let mut zeros = 0;
        while self.bit()? == 0 {
            zeros += 1;
            if zeros > 31 {
                return None;
            }
        }
        Some(((1u64 << zeros) - 1 + self.bits(zeros)? as u64).min(u32::MAX as u64) as u32)
    }

    fn se(&mut self) -> Option<i64> {
        let k = self.ue()? as i64;
        Some(if k % 2 == 1 { (k + 1) / 2 } else { -k / 2 })
    }
}

/// The NAL units of an Annex-B stream (start codes 00 00 01 or 00 00 00 01).
pub fn nal_units(b: &[u8]) -> Vec<&[u8]> {
    let mut starts = Vec::new();
    let mut i = 0;
    while i + 3 <= b.len() {
        if b[i] == 0 && b[i + 1] == 0 && b[i + 2] == 1 {
            starts.push(i + 3);
            i += 3;
        } else {
            i += 1;
        }
    }
    let mut out = Vec::new();
    for (k, &s) in starts.iter().enumerate() {
        let mut e = starts.get(k + 1).map_or(b.len(), |&n| n - 3);
        while e > s && b[e - 1] == 0 {
            e -= 1; // the leading zero of a 4-byte start code, trailing zeros
        }
        out.push(&b[s..e]);
    }
    out
}

/// The video_full_range_flag of the first SPS in an Annex-B payload: Some
/// when an SPS is there and parses (false when its VUI says nothing, the
/// standard's default), None otherwise.
pub fn sps_full_range(payload: &[u8]) -> Option<bool> {
    let nal = nal_units(payload)
        .into_iter()
        .find(|n| !n.is_empty() && n[0] & 0x1f == 7)?;
    let mut rbsp = Vec::with_capacity(nal.len());
    let mut zeros = 0;
    for &byte in &nal[1..] {
        if zeros >= 2 && byte == 3 {
            zeros = 0;
            continue;
        }
        zeros = if byte == 0 { zeros + 1 } else { 0 };
        rbsp.push(byte);
    }
    let mut r = Bits { b: rbsp, at: 0 };
    let profile = r.bits(8)?;
    r.bits(16)?; // constraint flags, level
    r.ue()?; // seq_parameter_set_id
    if matches!(
        profile,
        100 | 110 | 122 | 244 | 44 | 83 | 86 | 118 | 128 | 138 | 139 | 134 | 135
    ) {
        let chroma = r.ue()?;
        if chroma == 3 {
            r.bit()?;
        }
        r.ue()?;
        r.ue()?;
        r.bit()?;
        if r.bit()? == 1 {
            return None; // scaling matrices: not read here
        }
    }
    r.ue()?; // log2_max_frame_num_minus4
    match r.ue()? {
        0 => {
            r.ue()?;
        }
        1 => {
            r.bit()?;
            r.se()?;
            r.se()?;
            for _ in 0..r.ue()?.min(255) {
                r.se()?;
            }
        }
        _ => {}
    }
    r.ue()?; // max_num_ref_frames
    r.bit()?;
    r.ue()?; // width in MBs − 1
    r.ue()?; // height in map units − 1
    if r.bit()? == 0 {
        r.bit()?; // mb_adaptive_frame_field_flag
    }
    r.bit()?; // direct_8x8_inference_flag
    if r.bit()? == 1 {
        for _ in 0..4 {
            r.ue()?;
        }
    }
    if r.bit()? == 0 {
        return Some(false); // no VUI
    }
    if r.bit()? == 1 && r.bits(8)? == 255 {
        r.bits(32)?; // sar width and height
    }
    if r.bit()? == 1 {
        r.bit()?; // overscan_appropriate_flag
    }
    if r.bit()? == 0 {
        return Some(false); // no video signal type
    }
    r.bits(3)?; // video_format
    Some(r.bit()? == 1)
}

/// Encodes engine frames to PaVE frames (the emulator's camera).
pub struct VideoEncoder {
    encoder: openh264::encoder::Encoder,
    frame_number: u32,
}

impl VideoEncoder {
    /// An encoder for 30 fps with an IDR every `idr_period` frames (the
    /// AR.Drone 2 uses 15).
    pub fn new(idr_period: u32) -> Result<VideoEncoder, VideoError> {
        use openh264::encoder::{
            BitRate, EncoderConfig, FrameRate, IntraFramePeriod, RateControlMode,
        };
        let config = EncoderConfig::new()
            .bitrate(BitRate::from_bps(2_000_000))
            .max_frame_rate(FrameRate::from_hz(30.0))
            .intra_frame_period(IntraFramePeriod::from_num_frames(idr_period.max(1)))
            .skip_frames(false)
            // Buffer-based rate control: no frame is ever skipped, and
            // openh264 does not warn that it cannot hold a bitrate.
            .rate_control_mode(RateControlMode::Bufferbased);
        let api = openh264::OpenH264API::from_source();
        let encoder = openh264::encoder::Encoder::with_api_config(api, config)
            .map_err(|e| VideoError::Encode(e.to_string()))?;
        Ok(VideoEncoder {
            encoder,
            frame_number: 0,
        })
    }

    /// Encodes one frame (even width and height) as a PaVE frame stamped
    /// `timestamp` milliseconds.
    pub fn encode(&mut self, frame: &Frame, timestamp: u32) -> Result<PaveFrame, VideoError> {
        if frame.width % 2 == 1 || frame.height % 2 == 1 {
            return Err(VideoError::Encode(format!(
                "{}x{}: the encoder needs even sides",
                frame.width, frame.height
            )));
        }
        let yuv = Yuv420::from_frame(frame);
        let mut buf = Vec::with_capacity(yuv.y.len() * 3 / 2);
        buf.extend_from_slice(&yuv.y);
        buf.extend_from_slice(&yuv.u);
        buf.extend_from_slice(&yuv.v);
        let src = openh264::formats::YUVBuffer::from_vec(
            buf,
            frame.width as usize,
            frame.height as usize,
        );
        let bits = self
            .encoder
            .encode(&src)
            .map_err(|e| VideoError::Encode(e.to_string()))?;
        let frame_type = match bits.frame_type() {
            openh264::encoder::FrameType::IDR => FrameType::Idr,
            openh264::encoder::FrameType::I => FrameType::I,
            openh264::encoder::FrameType::P => FrameType::P,
            _ => FrameType::Unknown,
        };
        let payload = bits.to_vec();
        self.frame_number = self.frame_number.wrapping_add(1);
        let (w, h) = (frame.width as u16, frame.height as u16);
        let header = PaveHeader {
            payload_size: payload.len() as u32,
            encoded_width: w,
            encoded_height: h.div_ceil(16) * 16,
            display_width: w,
            display_height: h,
            frame_number: self.frame_number,
            timestamp,
            frame_type,
            advertised_size: payload.len() as u32,
            ..PaveHeader::default()
        };
        Ok(PaveFrame {
            header,
            payload,
            offset: 0,
        })
    }
}

/// A frame as the station would see it from the drone: encoded as one IDR
/// by the emulator's encoder (`VideoEncoder`: openh264, 2 Mbit/s at
/// 30 frames/s, buffer-based rate control) and decoded again by
/// `VideoDecoder`; even sides only. For training on the stream's
/// artefacts (`cnn-data --stream`).
pub fn round_trip(frame: &Frame) -> Result<Frame, VideoError> {
    let pave = VideoEncoder::new(1)?.encode(frame, 0)?;
    let mut decoder = VideoDecoder::new()?;
    match decoder.push(&pave)? {
        Some(p) if (p.yuv.width, p.yuv.height) == (frame.width, frame.height) => Ok(p.to_frame()),
        _ => Err(VideoError::Encode(format!(
            "{}x{}: the encoded frame did not decode to its size",
            frame.width, frame.height
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_round_trip_keeps_the_size_and_stays_near_the_frame() {
        // A smooth gradient with a checker of fine detail on it.
        let pixels = (0..160 * 90)
            .map(|p| {
                let (x, y) = (p % 160, p / 160);
                let fine = if (x / 3 + y / 3) % 2 == 0 { 24 } else { 0 };
                crate::frame::pack((x + fine) as u8, (y * 2 + fine) as u8, 90)
            })
            .collect();
        let f = Frame::new(160, 90, pixels);
        let g = round_trip(&f).unwrap();
        assert_eq!((g.width, g.height), (f.width, f.height));
        assert_ne!(g.pixels, f.pixels, "the codec leaves its mark");
        let (mut se, mut n) = (0f64, 0f64);
        for (a, b) in f.pixels.iter().zip(&g.pixels) {
            for k in 0..3 {
                let d = ((a >> (8 * k)) & 255) as f64 - ((b >> (8 * k)) & 255) as f64;
                se += d * d;
                n += 1.0;
            }
        }
        let psnr = 10.0 * (255.0f64 * 255.0 / (se / n)).log10();
        assert!(psnr > 28.0, "PSNR {psnr:.1} dB");
        let odd = Frame::new(3, 2, vec![0; 6]);
        assert!(round_trip(&odd).unwrap_err().to_string().contains("even"));
    }

    #[test]
    fn error_messages_name_the_frame() {
        let e = VideoError::Decode {
            frame_number: 3,
            reason: "bad slice".into(),
        };
        assert_eq!(e.to_string(), "H.264 frame 3: cannot decode: bad slice");
        let e = VideoError::Size {
            frame_number: 4,
            decoded: (320, 176),
        };
        assert_eq!(
            e.to_string(),
            "H.264 frame 4: decoded 320x176 does not hold the display size"
        );
        let e = VideoError::Encode("no memory".into());
        assert_eq!(e.to_string(), "H.264 encoder: no memory");
    }
}
