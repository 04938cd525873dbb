//! The two state words of navdata: the header's drone state bits
//! (`DroneState`) and the demo option's major control state
//! (`ControlState`), both as the ARDrone SDK 2.0 numbers them.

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

/// The major control state: the high 16 bits of the demo option's
/// `ctrl_state` (the SDK's CTRL_STATES, control_states.h). A value the SDK
/// does not name is kept as `Other`, so that nothing read is lost.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControlState {
    /// 0, CTRL_DEFAULT.
    Default,
    /// 1, CTRL_INIT.
    Init,
    /// 2, CTRL_LANDED: on the ground.
    Landed,
    /// 3, CTRL_FLYING: in the air, moving.
    Flying,
    /// 4, CTRL_HOVERING: in the air, holding its place.
    Hovering,
    /// 5, CTRL_TEST.
    Test,
    /// 6, CTRL_TRANS_TAKEOFF: taking off.
    TransTakeoff,
    /// 7, CTRL_TRANS_GOTOFIX: in the air, going to a fixed point.
    TransGotofix,
    /// 8, CTRL_TRANS_LANDING: landing.
    TransLanding,
    /// 9, CTRL_TRANS_LOOPING: in the air, flipping.
    TransLooping,
    /// Any other value (10 and above; `from_code` never gives it for a
    /// named value).
    Other(u16),
}

impl ControlState {
    /// The state of a major control state value.
    pub fn from_code(code: u16) -> ControlState {
        match code {
            0 => ControlState::Default,
            1 => ControlState::Init,
            2 => ControlState::Landed,
            3 => ControlState::Flying,
            4 => ControlState::Hovering,
            5 => ControlState::Test,
            6 => ControlState::TransTakeoff,
            7 => ControlState::TransGotofix,
            8 => ControlState::TransLanding,
            9 => ControlState::TransLooping,
            other => ControlState::Other(other),
        }
    }

    /// Its value, as navdata carries it.
    pub fn code(self) -> u16 {
        match self {
            ControlState::Default => 0,
            ControlState::Init => 1,
            ControlState::Landed => 2,
            ControlState::Flying => 3,
            ControlState::Hovering => 4,
            ControlState::Test => 5,
            ControlState::TransTakeoff => 6,
            ControlState::TransGotofix => 7,
            ControlState::TransLanding => 8,
            ControlState::TransLooping => 9,
            ControlState::Other(code) => code,
        }
    }

    /// Whether the drone is up and steerable: flying, hovering, going to
    /// a fixed point or looping (not taking off or landing).
    pub fn is_airborne(self) -> bool {
        matches!(
            self,
            ControlState::Flying
                | ControlState::Hovering
                | ControlState::TransGotofix
                | ControlState::TransLooping
        )
    }

    /// The demo option's `ctrl_state` word of this major state and a minor
    /// (fly) state: the major in the high 16 bits, the minor in the low.
    pub fn ctrl_state(self, fly_state: u16) -> u32 {
        u32::from(self.code()) << 16 | u32::from(fly_state)
    }
}

impl From<u16> for ControlState {
    fn from(code: u16) -> ControlState {
        ControlState::from_code(code)
    }
}

impl From<ControlState> for u16 {
    fn from(state: ControlState) -> u16 {
        state.code()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_states_keep_every_value() {
        for code in 0..=u16::MAX {
            assert_eq!(ControlState::from_code(code).code(), code);
        }
        assert_eq!(ControlState::from(2), ControlState::Landed);
        assert_eq!(ControlState::from(9), ControlState::TransLooping);
        assert_eq!(ControlState::from(10), ControlState::Other(10));
        assert_eq!(u16::from(ControlState::TransTakeoff), 6);
    }

    #[test]
    fn airborne_is_3_4_7_and_9() {
        let airborne: Vec<u16> = (0..=20)
            .filter(|&c| ControlState::from_code(c).is_airborne())
            .collect();
        assert_eq!(airborne, [3, 4, 7, 9]);
    }

    #[test]
    fn ctrl_state_word_puts_the_major_state_high() {
        assert_eq!(ControlState::Landed.ctrl_state(0), 2 << 16);
        assert_eq!(ControlState::Hovering.ctrl_state(5), 4 << 16 | 5);
        assert_eq!(ControlState::Other(0xffff).ctrl_state(0xffff), u32::MAX);
    }

    #[test]
    fn drone_state_names_its_bits() {
        let s = DroneState(1 | 1 << 10 | 1 << 31);
        assert!(s.flying() && s.navdata_demo() && s.emergency());
        assert!(!s.navdata_bootstrap() && !s.low_battery() && !s.com_watchdog());
        assert_eq!(s.names(), ["flying", "navdata_demo", "emergency"]);
    }
}
