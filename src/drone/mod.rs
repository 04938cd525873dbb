//! The AR.Drone 2 protocol, without I/O: every parser is fed bytes and gives
//! whole items or "need more", never blocks, and never allocates more than
//! its documented bounds; every parser has an encoder, because the emulator
//! speaks the drone's side. Layouts, units, bounds and their sources are in
//! docs/PROTOCOL.md.
//!
//! - `pave`: the video stream's framing (TCP 5555), PaVE headers and payloads;
//! - `video`: H.264 decoding of PaVE payloads to engine frames (and encoding);
//! - `yuv`: the integer BT.601 conversion between YUV 4:2:0 and RGB;
//! - `navdata`: navdata datagrams (UDP 5554), options, checksum, sequence filter;
//! - `at`: AT commands (UDP 5556), encoder and datagram decoder;
//! - `probe`: what a recording holds, in words (`groundseg probe`).
//!
//! Nothing here opens a socket; the link and the station (next issue) own them.

pub mod at;
pub mod navdata;
pub mod pave;
pub mod probe;
pub mod video;
pub mod yuv;
