//! Reading navdata: the header, the walk of the options to the checksum
//! option, the checksum, and the scan of a recording that holds datagrams
//! one after another (`groundseg probe`), which judges every packet's
//! checksum and goes on past one it cannot read.

use super::state::DroneState;
use super::{NavOption, Navdata, NavdataError, CHECKSUM_TAG, MAGIC, MAX_PACKET};

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

/// The u32 sum (mod 2^32) of bytes.
pub fn checksum(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0u32, |s, &b| s.wrapping_add(b as u32))
}

/// A packet's checksum: the sum of its bytes before the checksum option
/// and the value the option holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChecksumVerdict {
    /// The sum of the bytes before the option.
    pub expected: u32,
    /// The value in the option.
    pub found: u32,
}

impl ChecksumVerdict {
    /// Whether the two agree.
    pub fn ok(self) -> bool {
        self.expected == self.found
    }
}

/// Reads the header and the options up to the checksum option, checking
/// every size; returns the datagram, its checksum verdict and the end of
/// the checksum option. The sum itself and what follows the option are
/// left to the caller.
fn walk(b: &[u8]) -> Result<(Navdata, ChecksumVerdict, usize), NavdataError> {
    if b.len() < 16 || b.len() > MAX_PACKET {
        return Err(NavdataError::Length { found: b.len() });
    }
    let magic = u32_at(b, 0);
    if magic != MAGIC {
        return Err(NavdataError::Magic { found: magic });
    }
    let mut nav = Navdata {
        state: DroneState(u32_at(b, 4)),
        sequence: u32_at(b, 8),
        vision_flag: u32_at(b, 12),
        options: Vec::new(),
    };
    let mut at = 16;
    while at + 4 <= b.len() {
        let (tag, size) = (u16_at(b, at), u16_at(b, at + 2));
        let end = at + size as usize;
        if size < 4 || end > b.len() {
            return Err(NavdataError::OptionSize {
                offset: at,
                tag,
                size,
            });
        }
        if tag == CHECKSUM_TAG {
            if size != 8 {
                return Err(NavdataError::ChecksumSize { offset: at, size });
            }
            let verdict = ChecksumVerdict {
                expected: checksum(&b[..at]),
                found: u32_at(b, at + 4),
            };
            return Ok((nav, verdict, end));
        }
        nav.options.push(NavOption {
            tag,
            data: b[at + 4..end].to_vec(),
        });
        at = end;
    }
    Err(NavdataError::NoChecksum)
}

/// Parses and checks one datagram.
pub fn parse(b: &[u8]) -> Result<Navdata, NavdataError> {
    let (nav, verdict, end) = walk(b)?;
    if !verdict.ok() {
        return Err(NavdataError::Checksum {
            expected: verdict.expected,
            found: verdict.found,
        });
    }
    if end != b.len() {
        return Err(NavdataError::Trailing { offset: end });
    }
    Ok(nav)
}

/// One packet of a recording, as `scan_concatenated` found it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScannedPacket {
    /// Offset of its first byte in the recording.
    pub offset: usize,
    /// Its bytes: up to the end of its checksum option, or, for one that
    /// cannot be read, up to the next magic number (or the end).
    pub length: usize,
    /// The datagram and its checksum verdict (read even when the sum is
    /// wrong), or why the bytes are not a datagram.
    pub outcome: Result<(Navdata, ChecksumVerdict), NavdataError>,
}

impl ScannedPacket {
    /// Whether it failed: unreadable, or read with a wrong checksum.
    pub fn failed(&self) -> bool {
        !matches!(&self.outcome, Ok((_, v)) if v.ok())
    }
}

/// Where the packet at the start of `rest` ends: the end of its checksum
/// option, found by walking the option sizes (None: no checksum option).
fn packet_end(rest: &[u8]) -> Option<usize> {
    let mut at = 16;
    while at + 4 <= rest.len() {
        let (tag, size) = (u16_at(rest, at), u16_at(rest, at + 2));
        if size < 4 {
            return None;
        }
        if tag == CHECKSUM_TAG {
            return Some((at + size as usize).min(rest.len()));
        }
        at += size as usize;
    }
    None
}

/// The offset of the first magic number at or after `from`, if any.
fn next_magic(b: &[u8], from: usize) -> Option<usize> {
    let magic = MAGIC.to_le_bytes();
    b.get(from..)?
        .windows(4)
        .position(|w| w == magic)
        .map(|i| from + i)
}

/// The packets of a recording that holds datagrams one after another, each
/// ending at its checksum option, in order. A packet whose sum is wrong is
/// still read (its verdict says so) and the scan goes on after it; bytes
/// that are not a datagram are one item with the error, and the scan
/// resynchronises at the next magic number.
pub fn scan_concatenated(b: &[u8]) -> Vec<ScannedPacket> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < b.len() {
        let rest = &b[start..];
        let packet = &rest[..packet_end(rest).unwrap_or(rest.len())];
        let (length, outcome) = match walk(packet) {
            Ok((nav, verdict, _)) => (packet.len(), Ok((nav, verdict))),
            Err(e) => {
                let next = next_magic(b, start + 1).unwrap_or(b.len());
                (next - start, Err(e))
            }
        };
        out.push(ScannedPacket {
            offset: start,
            length,
            outcome,
        });
        start += length;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drone::navdata::{ControlState, Demo};

    fn packet() -> Navdata {
        Navdata {
            state: DroneState(1 << 10 | 1 << 30),
            sequence: 7,
            vision_flag: 1,
            options: vec![
                Demo {
                    ctrl_state: 2 << 16,
                    battery: 87,
                    theta: -1500.5,
                    altitude: 730,
                    ..Demo::default()
                }
                .to_option(),
                NavOption {
                    tag: 99,
                    data: vec![1, 2, 3],
                },
            ],
        }
    }

    fn numbered(sequence: u32) -> Navdata {
        Navdata {
            sequence,
            ..packet()
        }
    }

    #[test]
    fn round_trip_and_every_refusal() {
        let p = packet();
        let b = p.encode();
        let q = parse(&b).unwrap();
        assert_eq!(q, p);
        let d = q.demo().unwrap().unwrap();
        assert_eq!(
            (d.control_state(), d.battery, d.theta, d.altitude),
            (ControlState::Landed, 87, -1500.5, 730)
        );
        assert!(q.state.navdata_demo() && q.state.com_watchdog() && !q.state.flying());
        let mut bad = b.clone();
        bad[20] ^= 1;
        assert!(matches!(parse(&bad), Err(NavdataError::Checksum { .. })));
        assert!(matches!(
            parse(&b[..10]),
            Err(NavdataError::Length { found: 10 })
        ));
        let mut magic = b.clone();
        magic[0] = 0;
        assert!(matches!(parse(&magic), Err(NavdataError::Magic { .. })));
        assert!(matches!(
            parse(&b[..b.len() - 8]),
            Err(NavdataError::NoChecksum)
        ));
        let mut size = b.clone();
        size[18..20].copy_from_slice(&2u16.to_le_bytes());
        assert!(matches!(
            parse(&size),
            Err(NavdataError::OptionSize {
                offset: 16,
                tag: 0,
                size: 2
            })
        ));
        let mut checksum_size = b.clone();
        let at = b.len() - 8;
        checksum_size[at + 2..at + 4].copy_from_slice(&4u16.to_le_bytes());
        assert_eq!(
            parse(&checksum_size),
            Err(NavdataError::ChecksumSize {
                offset: at,
                size: 4
            })
        );
        let mut trailing = b.clone();
        trailing.push(0);
        assert!(matches!(
            parse(&trailing),
            Err(NavdataError::Trailing { .. })
        ));
        // A wrong sum is told before bytes after the option.
        bad.push(0);
        assert!(matches!(parse(&bad), Err(NavdataError::Checksum { .. })));
        let short = Navdata {
            options: vec![NavOption {
                tag: 0,
                data: vec![0; 10],
            }],
            ..packet()
        };
        let e = parse(&short.encode()).unwrap().demo().unwrap().unwrap_err();
        assert!(e.to_string().contains("holds 10 bytes"), "{e}");
    }

    #[test]
    fn a_scan_reads_every_packet_and_judges_every_checksum() {
        let packets: Vec<Vec<u8>> = (1..=3).map(|s| numbered(s).encode()).collect();
        let all = packets.concat();
        let scanned = scan_concatenated(&all);
        assert_eq!(scanned.len(), 3);
        let mut offset = 0;
        for (k, s) in scanned.iter().enumerate() {
            assert_eq!((s.offset, s.length), (offset, packets[k].len()));
            let (nav, verdict) = s.outcome.as_ref().unwrap();
            assert_eq!(nav, &numbered(k as u32 + 1));
            assert!(verdict.ok() && !s.failed());
            assert_eq!(verdict.found, checksum(&packets[k][..packets[k].len() - 8]));
            offset += s.length;
        }
        assert!(scan_concatenated(&[]).is_empty());
    }

    #[test]
    fn a_bad_checksum_in_the_middle_is_told_and_the_scan_goes_on() {
        let mut packets: Vec<Vec<u8>> = (1..=3).map(|s| numbered(s).encode()).collect();
        let expected = checksum(&packets[1][..packets[1].len() - 8]);
        let at = packets[1].len() - 4;
        packets[1][at..].copy_from_slice(&(expected ^ 0x100).to_le_bytes());
        let scanned = scan_concatenated(&packets.concat());
        assert_eq!(scanned.len(), 3);
        assert_eq!(scanned.iter().filter(|s| s.failed()).count(), 1);
        let (nav, verdict) = scanned[1].outcome.as_ref().unwrap();
        assert!(scanned[1].failed());
        assert_eq!(
            *verdict,
            ChecksumVerdict {
                expected,
                found: expected ^ 0x100
            }
        );
        assert_eq!(nav.sequence, 2, "the packet is still read");
        let (nav, verdict) = scanned[2].outcome.as_ref().unwrap();
        assert!(verdict.ok() && nav.sequence == 3);
        assert_eq!(scanned[2].offset, packets[0].len() + packets[1].len());
    }

    #[test]
    fn bytes_that_are_no_packet_are_skipped_to_the_next_magic() {
        let (a, b) = (numbered(1).encode(), numbered(2).encode());
        // Garbage between two packets, then a packet whose option size is
        // broken, then a good one, then a tail too short for a header.
        let mut broken = numbered(9).encode();
        broken[18..20].copy_from_slice(&2u16.to_le_bytes());
        let garbage = b"no navdata here".to_vec();
        let all = [
            a.clone(),
            garbage.clone(),
            broken.clone(),
            b.clone(),
            vec![0x88, 0x77],
        ]
        .concat();
        let scanned = scan_concatenated(&all);
        let summary: Vec<(usize, usize, bool)> = scanned
            .iter()
            .map(|s| (s.offset, s.length, s.failed()))
            .collect();
        let g = a.len();
        let k = g + garbage.len();
        let n = k + broken.len();
        assert_eq!(
            summary,
            [
                (0, a.len(), false),
                (g, garbage.len(), true),
                (k, broken.len(), true),
                (n, b.len(), false),
                (n + b.len(), 2, true),
            ]
        );
        assert!(matches!(
            scanned[1].outcome,
            Err(NavdataError::Magic { .. })
        ));
        assert!(matches!(
            scanned[2].outcome,
            Err(NavdataError::OptionSize { offset: 16, .. })
        ));
        assert_eq!(scanned[3].outcome.as_ref().unwrap().0.sequence, 2);
        assert!(matches!(
            scanned[4].outcome,
            Err(NavdataError::Length { found: 2 })
        ));
    }
}
