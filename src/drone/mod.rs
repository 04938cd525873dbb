//! The AR.Drone 2 protocol, without I/O: every parser is fed bytes and gives
//! whole items or "need more", never blocks, and never allocates more than
//! its documented bounds; every parser has an encoder, because the emulator
//! speaks the drone's side. Layouts, units, bounds and their sources are in
//! docs/PROTOCOL.md.
//!
//! - `pave`: the video stream's framing (TCP 5555), PaVE headers and payloads;
//! - `video`: H.264 decoding of PaVE payloads to engine frames (and encoding);
//! - `h264`: openh264 with its error concealment on, the state of each frame kept;
//! - `yuv`: the integer BT.601 conversion between YUV 4:2:0 and RGB;
//! - `navdata`: navdata datagrams (UDP 5554), options, checksum, sequence filter;
//! - `at`: AT commands (UDP 5556), encoder and datagram decoder;
//! - `probe`: what a recording holds, in words (`groundseg probe`).
//!
//! Nothing here opens a socket; the station (`crate::station::net`) and the
//! emulator (`crate::emulator::net`) own them.

pub mod at;
pub mod h264;
pub mod navdata;
pub mod pave;
pub mod probe;
pub mod video;
pub mod yuv;

/// The three ports (the AR.Drone 2's are 5554 navdata, 5555 video, 5556 AT).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ports {
    /// Navdata, UDP.
    pub navdata: u16,
    /// Video, TCP.
    pub video: u16,
    /// AT commands, UDP.
    pub at: u16,
}

impl Default for Ports {
    fn default() -> Self {
        Ports {
            navdata: 5554,
            video: 5555,
            at: 5556,
        }
    }
}

impl Ports {
    /// Three consecutive ports from `base` (0: any free ports).
    pub fn from_base(base: u16) -> Ports {
        if base == 0 {
            return Ports {
                navdata: 0,
                video: 0,
                at: 0,
            };
        }
        Ports {
            navdata: base,
            video: base.wrapping_add(1),
            at: base.wrapping_add(2),
        }
    }
}
