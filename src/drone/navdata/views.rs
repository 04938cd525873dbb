//! The typed views of navdata options: packed structs of the SDK, decoded
//! on request from an option's raw bytes (docs/PROTOCOL.md, "Navdata").
//! A view refuses an option shorter than its fields; bytes after them are
//! left alone.

use super::state::ControlState;
use super::{tag, NavOption, Navdata, NavdataError};

impl Navdata {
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

/// The demo option (tag 0): what the station steers by.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Demo {
    /// Control state: the major state in the high 16 bits
    /// (`ControlState`: 2 landed, 3 flying, 4 hovering, 6 taking off,
    /// 8 landing ...), the minor in the low.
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
    pub fn control_state(&self) -> ControlState {
        ControlState::from_code((self.ctrl_state >> 16) as u16)
    }

    /// The minor (fly) state (low 16 bits).
    pub fn fly_state(&self) -> u16 {
        self.ctrl_state as u16
    }

    /// Decodes the option's data.
    pub fn decode(b: &[u8]) -> Result<Demo, NavdataError> {
        let mut r = Fields::new(tag::DEMO, b, Demo::SIZE)?;
        let demo = Demo {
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
        };
        demo.check()?;
        Ok(demo)
    }

    /// The fields the station flies by (angles, velocities, altitude)
    /// finite and within what the drone reports: ±180° of pitch and
    /// roll, ±360° of heading, ±20 m/s, ±100 m. A NaN here once reached
    /// the AT encoder and ended a flight.
    pub fn check(&self) -> Result<(), NavdataError> {
        let out = |field: &'static str, value: String, range: &'static str| {
            Err(NavdataError::OutOfRange {
                tag: tag::DEMO,
                field,
                value,
                range,
            })
        };
        let within = |v: f32, limit: f32| v.is_finite() && v.abs() <= limit;
        for (field, v, limit, range) in [
            ("theta", self.theta, 180_000.0, "±180000 millidegrees"),
            ("phi", self.phi, 180_000.0, "±180000 millidegrees"),
            ("psi", self.psi, 360_000.0, "±360000 millidegrees"),
            ("vx", self.velocity[0], 20_000.0, "±20000 mm/s"),
            ("vy", self.velocity[1], 20_000.0, "±20000 mm/s"),
            ("vz", self.velocity[2], 20_000.0, "±20000 mm/s"),
        ] {
            if !within(v, limit) {
                return out(field, v.to_string(), range);
            }
        }
        if self.altitude.unsigned_abs() > 100_000 {
            return out("altitude", self.altitude.to_string(), "±100000 mm");
        }
        Ok(())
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
