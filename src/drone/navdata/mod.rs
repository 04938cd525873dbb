//! Navdata, the drone's telemetry on UDP 5554 (docs/PROTOCOL.md, "Navdata").
//!
//! A datagram is a 16-byte header (magic 0x55667788, drone state bits,
//! sequence number, vision flag) and a list of options, each a u16 tag, a
//! u16 size that counts its own 4 header bytes, and size − 4 bytes of data.
//! The last option is the checksum (tag 0xFFFF, size 8): the u32 sum of
//! every byte before it. `parse` checks all of it and keeps every option
//! as its tag and raw bytes; the typed views (`Demo`, `DroneTime`,
//! `RawMeasures`, `PhysMeasures`, `VisionDetect`) decode on request, so
//! a packet re-encodes to exactly its bytes. `SequenceFilter` drops stale
//! and repeated packets and notices a restart.
//!
//! The parts, each in a file of its own:
//! - `parse`: the header, the walk of the options, the checksum, and the
//!   scan of a recording of packets one after another;
//! - `write`: the encoders (the emulator's side);
//! - `state`: the drone state bits and the demo option's control state;
//! - `views`: the typed views of the options;
//! - `sequence`: the sequence-number filter.

mod parse;
mod sequence;
mod state;
mod views;
mod write;

pub use parse::{checksum, parse, scan_concatenated, ChecksumVerdict, ScannedPacket};
pub use sequence::{SequenceFilter, Verdict};
pub use state::{ControlState, DroneState, STATE_BITS};
pub use views::{Demo, DroneTime, PhysMeasures, RawMeasures, VisionDetect};

/// The header's magic number.
pub const MAGIC: u32 = 0x5566_7788;
/// The checksum option's tag.
pub const CHECKSUM_TAG: u16 = 0xFFFF;
/// The largest datagram accepted (a full-mode packet is about 2 KiB).
pub const MAX_PACKET: usize = 65_536;
/// What the client sends to port 5554 to start the stream.
pub const HANDSHAKE: [u8; 4] = [1, 0, 0, 0];

/// Option tags decoded here.
pub mod tag {
    /// navdata_demo_t.
    pub const DEMO: u16 = 0;
    /// navdata_time_t.
    pub const TIME: u16 = 1;
    /// navdata_raw_measures_t.
    pub const RAW_MEASURES: u16 = 2;
    /// navdata_phys_measures_t.
    pub const PHYS_MEASURES: u16 = 3;
    /// navdata_vision_detect_t.
    pub const VISION_DETECT: u16 = 16;
}

/// Why a datagram was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NavdataError {
    /// Shorter than the 16-byte header, or longer than `MAX_PACKET`.
    #[error("navdata: datagram of {found} bytes, expected 16..={max}", max = MAX_PACKET)]
    Length {
        /// The datagram's length.
        found: usize,
    },
    /// The first word is not `MAGIC`.
    #[error("navdata: header {found:#010x} at byte 0, expected {magic:#010x}", magic = MAGIC)]
    Magic {
        /// The word found.
        found: u32,
    },
    /// An option's size is below 4 or runs past the datagram's end.
    #[error("navdata: option {tag} at byte {offset}: size {size} is below 4 or runs past the end")]
    OptionSize {
        /// Offset of the option's tag.
        offset: usize,
        /// Its tag.
        tag: u16,
        /// Its size field.
        size: u16,
    },
    /// The datagram ends without a checksum option.
    #[error("navdata: no checksum option")]
    NoChecksum,
    /// The checksum option's size is not 8.
    #[error("navdata: checksum option at byte {offset}: size {size}, expected 8")]
    ChecksumSize {
        /// Offset of the option.
        offset: usize,
        /// Its size field.
        size: u16,
    },
    /// The sum does not match.
    #[error("navdata: checksum {found:#010x}, expected {expected:#010x}")]
    Checksum {
        /// The sum of the bytes before the option.
        expected: u32,
        /// The value in the option.
        found: u32,
    },
    /// Bytes after the checksum option.
    #[error("navdata: bytes after the checksum option, from byte {offset}")]
    Trailing {
        /// Offset of the first.
        offset: usize,
    },
    /// A typed view of an option shorter than its fields.
    #[error("navdata: option {tag} holds {have} bytes, its fields need {need}")]
    OptionTooShort {
        /// The tag.
        tag: u16,
        /// Bytes the fields need.
        need: usize,
        /// Bytes the option holds.
        have: usize,
    },
    /// A field the station flies by is not finite or is outside what
    /// the drone can report (docs/PROTOCOL.md, "Navdata").
    #[error("navdata: option {tag} field {field} = {value} is outside {range}")]
    OutOfRange {
        /// The option's tag.
        tag: u16,
        /// The field.
        field: &'static str,
        /// Its value as read.
        value: String,
        /// What it may be.
        range: &'static str,
    },
}

/// One option: its tag and data (without the 4 header bytes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NavOption {
    /// The tag.
    pub tag: u16,
    /// The data.
    pub data: Vec<u8>,
}

/// One navdata datagram.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Navdata {
    /// Drone state bits.
    pub state: DroneState,
    /// Sequence number (the drone counts from 1 after the handshake).
    pub sequence: u32,
    /// Vision flag.
    pub vision_flag: u32,
    /// Every option but the checksum, in order.
    pub options: Vec<NavOption>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_error_message_names_what_and_where() {
        let cases = [
            (
                NavdataError::Length { found: 10 },
                "navdata: datagram of 10 bytes, expected 16..=65536",
            ),
            (
                NavdataError::Magic { found: 0x1234 },
                "navdata: header 0x00001234 at byte 0, expected 0x55667788",
            ),
            (
                NavdataError::OptionSize {
                    offset: 16,
                    tag: 3,
                    size: 2,
                },
                "navdata: option 3 at byte 16: size 2 is below 4 or runs past the end",
            ),
            (NavdataError::NoChecksum, "navdata: no checksum option"),
            (
                NavdataError::ChecksumSize {
                    offset: 40,
                    size: 6,
                },
                "navdata: checksum option at byte 40: size 6, expected 8",
            ),
            (
                NavdataError::Checksum {
                    expected: 0xabc,
                    found: 0xabd,
                },
                "navdata: checksum 0x00000abd, expected 0x00000abc",
            ),
            (
                NavdataError::Trailing { offset: 50 },
                "navdata: bytes after the checksum option, from byte 50",
            ),
            (
                NavdataError::OptionTooShort {
                    tag: 0,
                    need: 144,
                    have: 10,
                },
                "navdata: option 0 holds 10 bytes, its fields need 144",
            ),
        ];
        for (e, text) in cases {
            assert_eq!(e.to_string(), text);
        }
    }
}
