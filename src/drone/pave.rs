//! PaVE (Parrot Video Encapsulation), the framing of the AR.Drone 2's video
//! stream on TCP 5555: a header of `header_size` bytes (64 on older
//! firmware, 68 on newer; always skipped by `header_size`) beginning with
//! the signature "PaVE", then `payload_size` bytes of H.264 Annex-B.
//!
//! `PaveParser` is incremental: `feed` it what the socket gave, then take
//! frames with `next` until it says it needs more. Bytes before a signature
//! (garbage, a cut stream) are skipped and counted; a header whose fields
//! are out of bounds is an error value naming the field, after which the
//! parser resynchronises at the next signature. A payload over
//! `MAX_PAYLOAD` is refused before a byte of it is buffered.

/// The four bytes every header starts with.
pub const SIGNATURE: [u8; 4] = *b"PaVE";
/// The shortest header (firmware up to 2.x); fields end at byte 64.
pub const MIN_HEADER: usize = 64;
/// The longest header accepted (newer firmware sends 68).
pub const MAX_HEADER: usize = 256;
/// The largest payload accepted: 1 MiB (a 640x360 IDR is about 10 to 40 KiB).
pub const MAX_PAYLOAD: u32 = 1 << 20;
/// The most bytes the parser holds at once: one largest frame.
pub const MAX_BUFFERED: usize = MAX_HEADER + MAX_PAYLOAD as usize;

/// What a frame holds, from the header's `frame_type` byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameType {
    /// 0: not said.
    Unknown,
    /// 1: an IDR frame (SPS and PPS come with it); decoding may start here.
    Idr,
    /// 2: an I frame that is not an IDR.
    I,
    /// 3: a P frame.
    P,
    /// 4: stream headers only.
    Headers,
    /// Any other value, kept.
    Other(u8),
}

impl FrameType {
    /// The type of a header byte.
    pub fn from_byte(b: u8) -> FrameType {
        match b {
            0 => FrameType::Unknown,
            1 => FrameType::Idr,
            2 => FrameType::I,
            3 => FrameType::P,
            4 => FrameType::Headers,
            v => FrameType::Other(v),
        }
    }

    /// The header byte of a type.
    pub fn to_byte(self) -> u8 {
        match self {
            FrameType::Unknown => 0,
            FrameType::Idr => 1,
            FrameType::I => 2,
            FrameType::P => 3,
            FrameType::Headers => 4,
            FrameType::Other(v) => v,
        }
    }
}

/// Every field of a PaVE header (little-endian on the wire).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaveHeader {
    /// Byte 4: version (2 on the AR.Drone 2).
    pub version: u8,
    /// Byte 5: codec (4 = H.264 / MPEG-4 AVC, 1 = MPEG-4 visual).
    pub codec: u8,
    /// Bytes 6-7: the header's own size; the payload starts there.
    pub header_size: u16,
    /// Bytes 8-11: payload bytes after the header.
    pub payload_size: u32,
    /// Bytes 12-13: coded width (640).
    pub encoded_width: u16,
    /// Bytes 14-15: coded height (368: 23 macroblocks).
    pub encoded_height: u16,
    /// Bytes 16-17: displayed width (640).
    pub display_width: u16,
    /// Bytes 18-19: displayed height (360).
    pub display_height: u16,
    /// Bytes 20-23: frame number, +1 a frame.
    pub frame_number: u32,
    /// Bytes 24-27: timestamp, milliseconds.
    pub timestamp: u32,
    /// Byte 28: chunks of this frame.
    pub total_chunks: u8,
    /// Byte 29: index of this chunk.
    pub chunk_index: u8,
    /// Byte 30: the frame type.
    pub frame_type: FrameType,
    /// Byte 31: control bits (1: advertisement, 2: last data in stream).
    pub control: u8,
    /// Bytes 32-35: stream byte position, low word.
    pub stream_position_low: u32,
    /// Bytes 36-39: stream byte position, high word.
    pub stream_position_high: u32,
    /// Bytes 40-41: stream id.
    pub stream_id: u16,
    /// Byte 42: slices in the frame.
    pub total_slices: u8,
    /// Byte 43: index of this slice.
    pub slice_index: u8,
    /// Byte 44: size of the SPS at the payload's start (0: none said).
    pub header1_size: u8,
    /// Byte 45: size of the PPS after it.
    pub header2_size: u8,
    /// Bytes 46-47: reserved, kept as sent.
    pub reserved2: [u8; 2],
    /// Bytes 48-51: the size the drone advertised.
    pub advertised_size: u32,
    /// Bytes 52-63: reserved, kept as sent (newer firmware fills them).
    pub reserved3: [u8; 12],
    /// Bytes 64..header_size: what newer firmware adds, kept as is.
    pub extra: Vec<u8>,
}

impl Default for PaveHeader {
    /// A header as the AR.Drone 2 sends it for a 640x360 P frame.
    fn default() -> Self {
        PaveHeader {
            version: 2,
            codec: 4,
            header_size: MIN_HEADER as u16,
            payload_size: 0,
            encoded_width: 640,
            encoded_height: 368,
            display_width: 640,
            display_height: 360,
            frame_number: 0,
            timestamp: 0,
            total_chunks: 1,
            chunk_index: 0,
            frame_type: FrameType::P,
            control: 0,
            stream_position_low: 0,
            stream_position_high: 0,
            stream_id: 5,
            total_slices: 1,
            slice_index: 0,
            header1_size: 0,
            header2_size: 0,
            reserved2: [0; 2],
            advertised_size: 0,
            reserved3: [0; 12],
            extra: Vec::new(),
        }
    }
}

/// One PaVE frame: its header and its H.264 payload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaveFrame {
    /// The header.
    pub header: PaveHeader,
    /// `payload_size` bytes of H.264 Annex-B.
    pub payload: Vec<u8>,
    /// Offset of the header's first byte in the stream fed so far.
    pub offset: u64,
}

/// A header the parser refuses.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PaveError {
    /// `header_size` below 64 or above `MAX_HEADER`.
    #[error(
        "PaVE header at byte {offset}: header_size {found}, expected {min}..={max}",
        min = MIN_HEADER,
        max = MAX_HEADER
    )]
    HeaderSize {
        /// Stream offset of the header.
        offset: u64,
        /// The value found.
        found: u16,
    },
    /// `payload_size` above `MAX_PAYLOAD`.
    #[error(
        "PaVE header at byte {offset}: payload_size {found}, expected at most {max}",
        max = MAX_PAYLOAD
    )]
    PayloadSize {
        /// Stream offset of the header.
        offset: u64,
        /// The value found.
        found: u32,
    },
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

/// Reads the header fields of `b` (at least `MIN_HEADER` bytes, starting
/// with the signature); `extra` is filled by the caller.
fn read_header(b: &[u8]) -> PaveHeader {
    PaveHeader {
        version: b[4],
        codec: b[5],
        header_size: u16_at(b, 6),
        payload_size: u32_at(b, 8),
        encoded_width: u16_at(b, 12),
        encoded_height: u16_at(b, 14),
        display_width: u16_at(b, 16),
        display_height: u16_at(b, 18),
        frame_number: u32_at(b, 20),
        timestamp: u32_at(b, 24),
        total_chunks: b[28],
        chunk_index: b[29],
        frame_type: FrameType::from_byte(b[30]),
        control: b[31],
        stream_position_low: u32_at(b, 32),
        stream_position_high: u32_at(b, 36),
        stream_id: u16_at(b, 40),
        total_slices: b[42],
        slice_index: b[43],
        header1_size: b[44],
        header2_size: b[45],
        reserved2: [b[46], b[47]],
        advertised_size: u32_at(b, 48),
        reserved3: b[52..64].try_into().expect("12 bytes"),
        extra: Vec::new(),
    }
}

/// Counts of what the parser has seen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PaveStats {
    /// Frames returned.
    pub frames: u64,
    /// Bytes skipped while looking for a signature.
    pub skipped: u64,
    /// Headers refused.
    pub errors: u64,
}

/// The incremental PaVE parser.
#[derive(Debug, Default)]
pub struct PaveParser {
    buf: Vec<u8>,
    /// Bytes of `buf` already consumed (dropped lazily, so that skipping
    /// one byte at a time stays linear).
    start: usize,
    /// Stream offset of `buf[start]`.
    base: u64,
    /// Bytes after `start` known to hold no signature start.
    scanned: usize,
    stats: PaveStats,
}

impl PaveParser {
    /// A parser at the start of a stream.
    pub fn new() -> PaveParser {
        PaveParser::default()
    }

    /// What it has seen so far.
    pub fn stats(&self) -> PaveStats {
        self.stats
    }

    /// Bytes held, waiting for the rest of a frame.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }

    /// Whether the bytes held begin a frame (its signature) that has not
    /// all arrived: at the end of a stream, a frame cut short.
    pub fn holds_partial_frame(&self) -> bool {
        self.held().starts_with(&SIGNATURE)
    }

    /// The bytes not yet consumed.
    fn held(&self) -> &[u8] {
        &self.buf[self.start..]
    }

    /// Adds bytes from the stream. Garbage is dropped as it is found, so
    /// the buffer never holds more than one frame and a few bytes.
    pub fn feed(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start >= self.buf.len() / 2 {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
        self.drop_garbage();
    }

    fn consume(&mut self, n: usize) {
        self.start += n;
        self.base += n as u64;
        self.scanned = self.scanned.saturating_sub(n);
    }

    /// Drops everything before the first signature (or before the last
    /// three bytes, which may begin one). Each byte is searched once.
    fn drop_garbage(&mut self) {
        let held = self.held();
        let from = self.scanned.min(held.len());
        let at = held[from..]
            .windows(4)
            .position(|w| w == SIGNATURE)
            .map(|i| from + i);
        let drop = match at {
            Some(i) => i,
            None => held.len().saturating_sub(3),
        };
        if drop > 0 {
            self.stats.skipped += drop as u64;
            self.consume(drop);
        }
        self.scanned = match at {
            Some(_) => 0,
            None => self.buffered().saturating_sub(3),
        };
    }

    /// The next whole frame, `Ok(None)` when more bytes are needed, or the
    /// error of a refused header (the parser then looks for the next
    /// signature after it).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Result<Option<PaveFrame>, PaveError> {
        self.drop_garbage();
        if self.buffered() < MIN_HEADER {
            return Ok(None);
        }
        let offset = self.base;
        let mut header = read_header(self.held());
        let hs = header.header_size as usize;
        let refuse = |p: &mut PaveParser, e: PaveError| {
            p.stats.errors += 1;
            p.stats.skipped += 1;
            p.consume(1); // past this signature: resynchronise at the next
            Err(e)
        };
        if !(MIN_HEADER..=MAX_HEADER).contains(&hs) {
            return refuse(
                self,
                PaveError::HeaderSize {
                    offset,
                    found: header.header_size,
                },
            );
        }
        if header.payload_size > MAX_PAYLOAD {
            return refuse(
                self,
                PaveError::PayloadSize {
                    offset,
                    found: header.payload_size,
                },
            );
        }
        let total = hs + header.payload_size as usize;
        if self.buffered() < total {
            return Ok(None);
        }
        header.extra = self.held()[MIN_HEADER..hs].to_vec();
        let payload = self.held()[hs..total].to_vec();
        self.consume(total);
        self.stats.frames += 1;
        Ok(Some(PaveFrame {
            header,
            payload,
            offset,
        }))
    }
}

/// Encodes a frame: the header with `payload_size` set to the payload's
/// length and `header_size` to 64 plus the extra bytes; the reserved bytes
/// as the header holds them.
pub fn encode(header: &PaveHeader, payload: &[u8]) -> Vec<u8> {
    let hs = MIN_HEADER + header.extra.len();
    let mut b = vec![0u8; hs];
    b[..4].copy_from_slice(&SIGNATURE);
    b[4] = header.version;
    b[5] = header.codec;
    b[6..8].copy_from_slice(&(hs as u16).to_le_bytes());
    b[8..12].copy_from_slice(&(payload.len() as u32).to_le_bytes());
    b[12..14].copy_from_slice(&header.encoded_width.to_le_bytes());
    b[14..16].copy_from_slice(&header.encoded_height.to_le_bytes());
    b[16..18].copy_from_slice(&header.display_width.to_le_bytes());
    b[18..20].copy_from_slice(&header.display_height.to_le_bytes());
    b[20..24].copy_from_slice(&header.frame_number.to_le_bytes());
    b[24..28].copy_from_slice(&header.timestamp.to_le_bytes());
    b[28] = header.total_chunks;
    b[29] = header.chunk_index;
    b[30] = header.frame_type.to_byte();
    b[31] = header.control;
    b[32..36].copy_from_slice(&header.stream_position_low.to_le_bytes());
    b[36..40].copy_from_slice(&header.stream_position_high.to_le_bytes());
    b[40..42].copy_from_slice(&header.stream_id.to_le_bytes());
    b[42] = header.total_slices;
    b[43] = header.slice_index;
    b[44] = header.header1_size;
    b[45] = header.header2_size;
    b[46..48].copy_from_slice(&header.reserved2);
    b[48..52].copy_from_slice(&header.advertised_size.to_le_bytes());
    b[52..64].copy_from_slice(&header.reserved3);
    b[MIN_HEADER..].copy_from_slice(&header.extra);
    b.extend_from_slice(payload);
    b
}

/// Every frame of a whole recording, with the refused headers' errors.
pub fn parse_all(bytes: &[u8]) -> (Vec<PaveFrame>, Vec<PaveError>, PaveStats) {
    let mut p = PaveParser::new();
    p.feed(bytes);
    let (mut frames, mut errors) = (Vec::new(), Vec::new());
    loop {
        match p.next() {
            Ok(Some(f)) => frames.push(f),
            Ok(None) => break,
            Err(e) => errors.push(e),
        }
    }
    (frames, errors, p.stats())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(n: u32, payload: &[u8], extra: usize) -> Vec<u8> {
        let h = PaveHeader {
            frame_number: n,
            extra: vec![7; extra],
            ..PaveHeader::default()
        };
        encode(&h, payload)
    }

    #[test]
    fn byte_by_byte_and_garbage_between_frames() {
        let mut stream = b"xxPaV".to_vec();
        stream.extend(frame(1, b"abc", 0));
        stream.extend(b"garbage PaV");
        stream.extend(frame(2, b"defg", 4));
        let mut p = PaveParser::new();
        let mut got = Vec::new();
        for b in &stream {
            p.feed(std::slice::from_ref(b));
            while let Some(f) = p.next().unwrap() {
                got.push(f);
            }
        }
        assert_eq!(got.len(), 2);
        assert_eq!(
            (got[0].header.frame_number, &got[0].payload[..]),
            (1, &b"abc"[..])
        );
        assert_eq!(
            (got[1].header.frame_number, &got[1].payload[..]),
            (2, &b"defg"[..])
        );
        assert_eq!(got[1].header.header_size, 68);
        assert_eq!(got[1].header.extra, vec![7; 4]);
        assert_eq!(p.stats().skipped, 5 + 11);
        assert_eq!(got[1].offset, 5 + 67 + 11);
    }

    #[test]
    fn oversized_payloads_are_refused_without_buffering_them() {
        let mut bad = frame(1, b"", 0);
        bad[8..12].copy_from_slice(&(MAX_PAYLOAD + 1).to_le_bytes());
        let mut p = PaveParser::new();
        p.feed(&bad);
        let e = p.next().unwrap_err();
        assert!(e.to_string().contains("payload_size"), "{e}");
        assert!(p.buffered() < MIN_HEADER, "the refused header is dropped");
        p.feed(&frame(9, b"ok", 0));
        assert_eq!(p.next().unwrap().unwrap().header.frame_number, 9);
        let mut short = frame(1, b"", 0);
        short[6..8].copy_from_slice(&10u16.to_le_bytes());
        assert!(matches!(
            parse_all(&short).1[..],
            [PaveError::HeaderSize { found: 10, .. }]
        ));
    }

    #[test]
    fn error_messages_name_the_field_and_its_bounds() {
        let e = PaveError::HeaderSize {
            offset: 7,
            found: 10,
        };
        assert_eq!(
            e.to_string(),
            "PaVE header at byte 7: header_size 10, expected 64..=256"
        );
        let e = PaveError::PayloadSize {
            offset: 0,
            found: 2_000_000,
        };
        assert_eq!(
            e.to_string(),
            "PaVE header at byte 0: payload_size 2000000, expected at most 1048576"
        );
    }
}
