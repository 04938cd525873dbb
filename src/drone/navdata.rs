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

use std::fmt;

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
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NavdataError {
    /// Shorter than the 16-byte header, or longer than `MAX_PACKET`.
    Length {
        /// The datagram's length.
        found: usize,
    },
    /// The first word is not `MAGIC`.
    Magic {
        /// The word found.
        found: u32,
    },
    /// An option's size is below 4 or runs past the datagram's end.
    OptionSize {
        /// Offset of the option's tag.
        offset: usize,
        /// Its tag.
        tag: u16,
        /// Its size field.
        size: u16,
    },
    /// The datagram ends without a checksum option.
    NoChecksum,
    /// The checksum option's size is not 8.
    ChecksumSize {
        /// Offset of the option.
        offset: usize,
        /// Its size field.
        size: u16,
    },
    /// The sum does not match.
    Checksum {
        /// The sum of the bytes before the option.
        expected: u32,
        /// The value in the option.
        found: u32,
    },
    /// Bytes after the checksum option.
    Trailing {
        /// Offset of the first.
        offset: usize,
    },
    /// A typed view of an option shorter than its fields.
    OptionTooShort {
        /// The tag.
        tag: u16,
        /// Bytes the fields need.
        need: usize,
        /// Bytes the option holds.
        have: usize,
    },
}

impl fmt::Display for NavdataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NavdataError::Length { found } => write!(
                f,
                "navdata: datagram of {found} bytes, expected 16..={MAX_PACKET}"
            ),
            NavdataError::Magic { found } => write!(
                f,
                "navdata: header {found:#010x} at byte 0, expected {MAGIC:#010x}"
            ),
            NavdataError::OptionSize { offset, tag, size } => write!(
                f,
                "navdata: option {tag} at byte {offset}: size {size} is below 4 or runs past the end"
            ),
            NavdataError::NoChecksum => write!(f, "navdata: no checksum option"),
            NavdataError::ChecksumSize { offset, size } => write!(
                f,
                "navdata: checksum option at byte {offset}: size {size}, expected 8"
            ),
            NavdataError::Checksum { expected, found } => write!(
                f,
                "navdata: checksum {found:#010x}, expected {expected:#010x}"
            ),
            NavdataError::Trailing { offset } => {
                write!(f, "navdata: bytes after the checksum option, from byte {offset}")
            }
            NavdataError::OptionTooShort { tag, need, have } => write!(
                f,
                "navdata: option {tag} holds {have} bytes, its fields need {need}"
            ),
        }
    }
}

impl std::error::Error for NavdataError {}

/// The drone state word, bit by bit (ARDrone SDK 2.0, config.h).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DroneState(pub u32);

/// The names of the 32 state bits, bit 0 first.
pub const STATE_BITS: [&str; 32] = [
    "flying",
    "video_enabled",
    "vision_enabled",
    "angular_speed_control",
    "altitude_control_active",
    "start_button",
    "control_command_ack",
    "camera_ready",
    "travelling_enabled",
    "usb_ready",
    "navdata_demo",
    "navdata_bootstrap",
    "motor_problem",
    "communication_lost",
    "software_fault",
    "low_battery",
    "user_emergency_landing",
    "timer_elapsed",
    "magnetometer_needs_calibration",
    "angles_out_of_range",
    "too_much_wind",
    "ultrasonic_deaf",
    "cutout_detected",
    "pic_version_ok",
    "at_codec_thread_on",
    "navdata_thread_on",
    "video_thread_on",
    "acquisition_thread_on",
    "control_watchdog_delay",
    "adc_watchdog_delay",
    "com_watchdog_problem",
    "emergency",
];

impl DroneState {
    /// Whether bit `k` is set.
    pub fn bit(self, k: u32) -> bool {
        self.0 >> k & 1 == 1
    }

    /// Bit 0: flying.
    pub fn flying(self) -> bool {
        self.bit(0)
    }

    /// Bit 10: only the demo option is sent.
    pub fn navdata_demo(self) -> bool {
        self.bit(10)
    }

    /// Bit 11: bootstrap mode, no options until configured.
    pub fn navdata_bootstrap(self) -> bool {
        self.bit(11)
    }

    /// Bit 15: battery too low.
    pub fn low_battery(self) -> bool {
        self.bit(15)
    }

    /// Bit 30: the communication watchdog fired (send AT*COMWDG).
    pub fn com_watchdog(self) -> bool {
        self.bit(30)
    }

    /// Bit 31: emergency.
    pub fn emergency(self) -> bool {
        self.bit(31)
    }

    /// The names of the bits set.
    pub fn names(self) -> Vec<&'static str> {
        (0..32)
            .filter(|&k| self.bit(k))
            .map(|k| STATE_BITS[k as usize])
            .collect()
    }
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

/// Parses and checks one datagram.
pub fn parse(b: &[u8]) -> Result<Navdata, NavdataError> {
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
            let (expected, found) = (checksum(&b[..at]), u32_at(b, at + 4));
            if expected != found {
                return Err(NavdataError::Checksum { expected, found });
            }
            if end != b.len() {
                return Err(NavdataError::Trailing { offset: end });
            }
            return Ok(nav);
        }
        nav.options.push(NavOption {
            tag,
            data: b[at + 4..end].to_vec(),
        });
        at = end;
    }
    Err(NavdataError::NoChecksum)
}

/// The packets of a recording that holds datagrams one after another: each
/// ends at its checksum option. Stops at the first packet that does not
/// parse and returns its error with the offset where it starts.
pub fn parse_concatenated(b: &[u8]) -> (Vec<Navdata>, Option<(usize, NavdataError)>) {
    let mut out = Vec::new();
    let mut start = 0;
    while start < b.len() {
        let rest = &b[start..];
        // The packet's end: walk the options to the checksum's.
        let mut at = 16;
        let mut end = None;
        while at + 4 <= rest.len() {
            let (tag, size) = (u16_at(rest, at), u16_at(rest, at + 2));
            if size < 4 {
                break;
            }
            if tag == CHECKSUM_TAG {
                end = Some((at + size as usize).min(rest.len()));
                break;
            }
            at += size as usize;
        }
        let packet = &rest[..end.unwrap_or(rest.len())];
        match parse(packet) {
            Ok(n) => out.push(n),
            Err(e) => return (out, Some((start, e))),
        }
        start += packet.len();
    }
    (out, None)
}

impl Navdata {
    /// The datagram's bytes, with its checksum.
    pub fn encode(&self) -> Vec<u8> {
        let mut b =
            Vec::with_capacity(24 + self.options.iter().map(|o| 4 + o.data.len()).sum::<usize>());
        for w in [MAGIC, self.state.0, self.sequence, self.vision_flag] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        for o in &self.options {
            b.extend_from_slice(&o.tag.to_le_bytes());
            b.extend_from_slice(&((o.data.len() + 4) as u16).to_le_bytes());
            b.extend_from_slice(&o.data);
        }
        let sum = checksum(&b);
        b.extend_from_slice(&CHECKSUM_TAG.to_le_bytes());
        b.extend_from_slice(&8u16.to_le_bytes());
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// The first option with a tag.
    pub fn option(&self, tag: u16) -> Option<&NavOption> {
        self.options.iter().find(|o| o.tag == tag)
    }

    /// The demo option, decoded, if the packet has one.
    pub fn demo(&self) -> Option<Result<Demo, NavdataError>> {
        self.option(tag::DEMO).map(|o| Demo::decode(&o.data))
    }

    /// The time option, decoded.
    pub fn time(&self) -> Option<Result<DroneTime, NavdataError>> {
        self.option(tag::TIME).map(|o| DroneTime::decode(&o.data))
    }

    /// The raw measures option, decoded.
    pub fn raw_measures(&self) -> Option<Result<RawMeasures, NavdataError>> {
        self.option(tag::RAW_MEASURES)
            .map(|o| RawMeasures::decode(&o.data))
    }

    /// The physical measures option, decoded.
    pub fn phys_measures(&self) -> Option<Result<PhysMeasures, NavdataError>> {
        self.option(tag::PHYS_MEASURES)
            .map(|o| PhysMeasures::decode(&o.data))
    }

    /// The vision detection option, decoded.
    pub fn vision_detect(&self) -> Option<Result<VisionDetect, NavdataError>> {
        self.option(tag::VISION_DETECT)
            .map(|o| VisionDetect::decode(&o.data))
    }
}

/// A little-endian reader over an option's data that checks its length first.
struct Fields<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Fields<'a> {
    fn new(tag: u16, b: &'a [u8], need: usize) -> Result<Fields<'a>, NavdataError> {
        if b.len() < need {
            return Err(NavdataError::OptionTooShort {
                tag,
                need,
                have: b.len(),
            });
        }
        Ok(Fields { b, at: 0 })
    }

    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&self.b[self.at..self.at + N]);
        self.at += N;
        a
    }

    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }

    fn i16(&mut self) -> i16 {
        i16::from_le_bytes(self.take())
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }

    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take())
    }

    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }

    fn f32s<const N: usize>(&mut self) -> [f32; N] {
        std::array::from_fn(|_| self.f32())
    }

    fn u32s<const N: usize>(&mut self) -> [u32; N] {
        std::array::from_fn(|_| self.u32())
    }
}

/// A writer for the encoders of the typed options.
#[derive(Default)]
struct Out(Vec<u8>);

impl Out {
    fn put(&mut self, b: &[u8]) -> &mut Out {
        self.0.extend_from_slice(b);
        self
    }
    fn u32(&mut self, v: u32) -> &mut Out {
        self.put(&v.to_le_bytes())
    }
    fn i32(&mut self, v: i32) -> &mut Out {
        self.put(&v.to_le_bytes())
    }
    fn f32s(&mut self, v: &[f32]) -> &mut Out {
        for x in v {
            self.put(&x.to_le_bytes());
        }
        self
    }
}

/// The demo option (tag 0): what the station steers by.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Demo {
    /// Control state: the major state in the high 16 bits (2 landed,
    /// 3 flying, 4 hovering, 6 taking off, 8 landing ...), the minor in the low.
    pub ctrl_state: u32,
    /// Battery, percent.
    pub battery: u32,
    /// Pitch θ, millidegrees.
    pub theta: f32,
    /// Roll φ, millidegrees.
    pub phi: f32,
    /// Yaw ψ, millidegrees.
    pub psi: f32,
    /// Altitude, millimetres.
    pub altitude: i32,
    /// Velocities x, y, z, mm/s.
    pub velocity: [f32; 3],
    /// Streamed frame index.
    pub frame_index: u32,
    /// Detection camera rotation (3x3, row-major), translation, tag index, camera type.
    pub detection_rotation: [f32; 9],
    /// Detection camera translation.
    pub detection_translation: [f32; 3],
    /// Detection tag index.
    pub detection_tag_index: u32,
    /// Detection camera type.
    pub detection_camera_type: u32,
    /// Drone camera rotation (3x3, row-major).
    pub drone_rotation: [f32; 9],
    /// Drone camera translation.
    pub drone_translation: [f32; 3],
}

impl Demo {
    /// Bytes of its fields.
    pub const SIZE: usize = 144;

    /// The major control state (high 16 bits).
    pub fn control_state(&self) -> u16 {
        (self.ctrl_state >> 16) as u16
    }

    /// The minor (fly) state (low 16 bits).
    pub fn fly_state(&self) -> u16 {
        self.ctrl_state as u16
    }

    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<Demo, NavdataError> {
        let mut r = Fields::new(tag::DEMO, b, Demo::SIZE)?;
        Ok(Demo {
            ctrl_state: r.u32(),
            battery: r.u32(),
            theta: r.f32(),
            phi: r.f32(),
            psi: r.f32(),
            altitude: r.i32(),
            velocity: r.f32s(),
            frame_index: r.u32(),
            detection_rotation: r.f32s(),
            detection_translation: r.f32s(),
            detection_tag_index: r.u32(),
            detection_camera_type: r.u32(),
            drone_rotation: r.f32s(),
            drone_translation: r.f32s(),
        })
    }

    /// The option carrying it.
    pub fn to_option(&self) -> NavOption {
        let mut o = Out::default();
        o.u32(self.ctrl_state).u32(self.battery);
        o.f32s(&[self.theta, self.phi, self.psi]).i32(self.altitude);
        o.f32s(&self.velocity).u32(self.frame_index);
        o.f32s(&self.detection_rotation)
            .f32s(&self.detection_translation);
        o.u32(self.detection_tag_index)
            .u32(self.detection_camera_type);
        o.f32s(&self.drone_rotation).f32s(&self.drone_translation);
        NavOption {
            tag: tag::DEMO,
            data: o.0,
        }
    }
}

/// The time option (tag 1): the drone's clock, 11 bits of seconds over
/// 21 bits of microseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DroneTime(pub u32);

impl DroneTime {
    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<DroneTime, NavdataError> {
        Ok(DroneTime(Fields::new(tag::TIME, b, 4)?.u32()))
    }

    /// Whole seconds.
    pub fn seconds(self) -> u32 {
        self.0 >> 21
    }

    /// Microseconds within the second.
    pub fn micros(self) -> u32 {
        self.0 & ((1 << 21) - 1)
    }

    /// The time in milliseconds.
    pub fn millis(self) -> f64 {
        self.seconds() as f64 * 1e3 + self.micros() as f64 / 1e3
    }
}

/// The raw measures option (tag 2), the fields of firmware 2.x in order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RawMeasures {
    /// Accelerometers x, y, z, LSB.
    pub accelerometers: [u16; 3],
    /// Gyroscopes x, y, z, LSB.
    pub gyroscopes: [i16; 3],
    /// Gyroscopes x, y at 110 °/s, LSB.
    pub gyroscopes_110: [i16; 2],
    /// Battery, millivolts.
    pub battery_mv: u32,
    /// Ultrasound echo start, end, association, distance.
    pub us_echo: [u16; 4],
    /// Ultrasound curve time, value, reference.
    pub us_curve: [u16; 3],
    /// Echo flag (ini) and count.
    pub echo_flag_ini: u16,
    /// Number of echoes.
    pub echo_count: u16,
    /// Sum of echoes.
    pub echo_sum: u32,
    /// Raw altitude, millimetres.
    pub alt_temp: i32,
}

impl RawMeasures {
    /// Bytes of its fields (the option may hold more).
    pub const SIZE: usize = 46;

    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<RawMeasures, NavdataError> {
        let mut r = Fields::new(tag::RAW_MEASURES, b, RawMeasures::SIZE)?;
        Ok(RawMeasures {
            accelerometers: [r.u16(), r.u16(), r.u16()],
            gyroscopes: [r.i16(), r.i16(), r.i16()],
            gyroscopes_110: [r.i16(), r.i16()],
            battery_mv: r.u32(),
            us_echo: [r.u16(), r.u16(), r.u16(), r.u16()],
            us_curve: [r.u16(), r.u16(), r.u16()],
            echo_flag_ini: r.u16(),
            echo_count: r.u16(),
            echo_sum: r.u32(),
            alt_temp: r.i32(),
        })
    }
}

/// The physical measures option (tag 3).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PhysMeasures {
    /// Accelerometer temperature, kelvin.
    pub accelerometer_temperature: f32,
    /// Gyroscope temperature, LSB.
    pub gyroscope_temperature: u16,
    /// Accelerations x, y, z, milli-g.
    pub accelerometers: [f32; 3],
    /// Angular rates x, y, z, °/s.
    pub gyroscopes: [f32; 3],
    /// The 3.3 V supply, LSB.
    pub alim_3v3: u32,
    /// The Epson reference, LSB.
    pub vref_epson: u32,
    /// The IDG reference, LSB.
    pub vref_idg: u32,
}

impl PhysMeasures {
    /// Bytes of its fields (packed).
    pub const SIZE: usize = 42;

    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<PhysMeasures, NavdataError> {
        let mut r = Fields::new(tag::PHYS_MEASURES, b, PhysMeasures::SIZE)?;
        Ok(PhysMeasures {
            accelerometer_temperature: r.f32(),
            gyroscope_temperature: r.u16(),
            accelerometers: r.f32s(),
            gyroscopes: r.f32s(),
            alim_3v3: r.u32(),
            vref_epson: r.u32(),
            vref_idg: r.u32(),
        })
    }
}

/// The vision detection option (tag 16): up to four detected tags.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VisionDetect {
    /// Tags detected (0..=4).
    pub detected: u32,
    /// Per tag: type.
    pub kind: [u32; 4],
    /// Per tag: centre x (0..1000).
    pub xc: [u32; 4],
    /// Per tag: centre y (0..1000).
    pub yc: [u32; 4],
    /// Per tag: width.
    pub width: [u32; 4],
    /// Per tag: height.
    pub height: [u32; 4],
    /// Per tag: distance, cm.
    pub dist: [u32; 4],
    /// Per tag: orientation, degrees.
    pub orientation: [f32; 4],
    /// Per tag: rotation (3x3, row-major).
    pub rotation: [[f32; 9]; 4],
    /// Per tag: translation.
    pub translation: [[f32; 3]; 4],
    /// Per tag: the camera that saw it.
    pub camera_source: [u32; 4],
}

impl VisionDetect {
    /// Bytes of its fields.
    pub const SIZE: usize = 4 + 6 * 16 + 16 + 4 * 36 + 4 * 12 + 16;

    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<VisionDetect, NavdataError> {
        let mut r = Fields::new(tag::VISION_DETECT, b, VisionDetect::SIZE)?;
        Ok(VisionDetect {
            detected: r.u32(),
            kind: r.u32s(),
            xc: r.u32s(),
            yc: r.u32s(),
            width: r.u32s(),
            height: r.u32s(),
            dist: r.u32s(),
            orientation: r.f32s(),
            rotation: std::array::from_fn(|_| r.f32s()),
            translation: std::array::from_fn(|_| r.f32s()),
            camera_source: r.u32s(),
        })
    }
}

/// What became of a packet's sequence number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Newer than every packet before: use it.
    Fresh,
    /// Older than the newest seen (reordered or late): drop it.
    Stale,
    /// The same number as the newest: drop it.
    Repeated,
    /// Far below the newest: the drone restarted its count (a reconnect);
    /// use it and start over from it.
    Reset,
}

/// Keeps the newest sequence number and judges each packet against it.
#[derive(Clone, Debug, Default)]
pub struct SequenceFilter {
    newest: Option<u32>,
}

impl SequenceFilter {
    /// A drop of more than this many below the newest is a restart, not
    /// reordering (256 packets is over 1 s even at the full 200 Hz rate).
    pub const REORDER_WINDOW: u32 = 256;

    /// A filter that has seen nothing.
    pub fn new() -> SequenceFilter {
        SequenceFilter::default()
    }

    /// Forgets the newest number (call on a new handshake).
    pub fn reset(&mut self) {
        self.newest = None;
    }

    /// Judges `sequence` and, when the packet is used, remembers it.
    pub fn judge(&mut self, sequence: u32) -> Verdict {
        let verdict = match self.newest {
            None => Verdict::Fresh,
            Some(n) if sequence > n => Verdict::Fresh,
            Some(n) if sequence == n => Verdict::Repeated,
            Some(n) if n - sequence > Self::REORDER_WINDOW => Verdict::Reset,
            Some(_) => Verdict::Stale,
        };
        if matches!(verdict, Verdict::Fresh | Verdict::Reset) {
            self.newest = Some(sequence);
        }
        verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn round_trip_and_every_refusal() {
        let p = packet();
        let b = p.encode();
        let q = parse(&b).unwrap();
        assert_eq!(q, p);
        let d = q.demo().unwrap().unwrap();
        assert_eq!(
            (d.control_state(), d.battery, d.theta, d.altitude),
            (2, 87, -1500.5, 730)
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
        let mut trailing = b.clone();
        trailing.push(0);
        assert!(matches!(
            parse(&trailing),
            Err(NavdataError::Trailing { .. })
        ));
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
    fn sequence_filter() {
        let mut f = SequenceFilter::new();
        assert_eq!(f.judge(5), Verdict::Fresh);
        assert_eq!(f.judge(5), Verdict::Repeated);
        assert_eq!(f.judge(7), Verdict::Fresh);
        assert_eq!(f.judge(6), Verdict::Stale);
        assert_eq!(f.judge(8), Verdict::Fresh);
        assert_eq!(f.judge(100_000), Verdict::Fresh);
        assert_eq!(f.judge(1), Verdict::Reset);
        assert_eq!(f.judge(2), Verdict::Fresh);
        f.reset();
        assert_eq!(f.judge(1), Verdict::Fresh);
    }
}
