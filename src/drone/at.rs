//! AT commands, the drone's control channel on UDP 5556 (docs/PROTOCOL.md,
//! "AT commands"). Each command is `AT*NAME=<seq>[,<arg>...]\r`; sequence
//! numbers start at 1 and grow by one a command; several commands share a
//! datagram, none is split across two, and no command is over 1024 bytes.
//! Floats travel as their IEEE-754 bits printed as a signed 32-bit integer
//! (−0.8 is −1085485875); strings in double quotes.
//!
//! `AtSender` numbers and packs commands into datagrams; `decode` reads a
//! datagram back into commands (the emulator's side) and names the byte
//! where a bad one starts.

/// AT*REF's fixed bits (18, 20, 22, 24 and 28), which the drone expects set.
pub const REF_BASE: u32 = 0x1154_0000;
/// AT*REF bit 9: take off (set) or land (clear).
pub const REF_TAKEOFF: u32 = 1 << 9;
/// AT*REF bit 8: emergency (toggles the emergency state).
pub const REF_EMERGENCY: u32 = 1 << 8;
/// AT*PCMD flag bit 0: use the roll and pitch values (else hover).
pub const PCMD_PROGRESSIVE: i32 = 1;
/// The longest command, and the largest datagram the sender makes.
pub const MAX_COMMAND: usize = 1024;

/// One command.
#[derive(Clone, Debug, PartialEq)]
pub enum AtCommand {
    /// AT*REF: take off or land, and the emergency bit.
    Ref {
        /// Bit 9.
        takeoff: bool,
        /// Bit 8.
        emergency: bool,
    },
    /// AT*PCMD: move. Values in −1..=1: roll (left −, right +), pitch
    /// (forward −, back +), gaz (down −, up +), yaw (left −, right +).
    Pcmd {
        /// Flags (bit 0: progressive; 0 means hover).
        flags: i32,
        /// Roll.
        roll: f32,
        /// Pitch.
        pitch: f32,
        /// Vertical speed.
        gaz: f32,
        /// Yaw rate.
        yaw: f32,
    },
    /// AT*PCMD_MAG: PCMD with the magnetometer heading and its accuracy.
    PcmdMag {
        /// Flags.
        flags: i32,
        /// Roll.
        roll: f32,
        /// Pitch.
        pitch: f32,
        /// Vertical speed.
        gaz: f32,
        /// Yaw rate.
        yaw: f32,
        /// Heading ψ, −1..=1.
        psi: f32,
        /// Heading accuracy, −1..=1.
        psi_accuracy: f32,
    },
    /// AT*FTRIM: flat trim (on the ground).
    Ftrim,
    /// AT*CONFIG: set a configuration key.
    Config {
        /// The key, e.g. `video:video_channel`.
        key: String,
        /// The value.
        value: String,
    },
    /// AT*CONFIG_IDS: the session, user and application ids the next
    /// AT*CONFIG applies to.
    ConfigIds {
        /// Session id.
        session: String,
        /// User id.
        user: String,
        /// Application id.
        application: String,
    },
    /// AT*COMWDG: reset the communication watchdog.
    Comwdg,
    /// AT*CTRL: control mode (e.g. 4 = send the configuration, 5 = ack).
    Ctrl {
        /// Mode.
        mode: i32,
        /// Second argument.
        other: i32,
    },
}

/// A command that cannot be encoded, or a datagram's bad command.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AtError {
    /// A float argument is not finite or outside −1..=1.
    #[error("AT*{command}: {field} = {value} is not a finite value in -1..=1")]
    Float {
        /// The command.
        command: &'static str,
        /// The argument's name.
        field: &'static str,
        /// The value, printed.
        value: String,
    },
    /// A string argument holds `"`, `\r`, `\n` or a NUL.
    #[error("AT*{command}: {field} holds a quote, CR, LF or NUL")]
    Text {
        /// The command.
        command: &'static str,
        /// The argument's name.
        field: &'static str,
    },
    /// The encoded command is over `MAX_COMMAND` bytes.
    #[error("AT command of {length} bytes, over {max}", max = MAX_COMMAND)]
    TooLong {
        /// Its length.
        length: usize,
    },
    /// A datagram's command that does not parse.
    #[error("AT datagram, byte {offset}: {reason}")]
    Bad {
        /// Offset of its first byte in the datagram.
        offset: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A float as the drone reads it: its IEEE-754 bits as a signed integer.
pub fn float_arg(v: f32) -> i32 {
    v.to_bits() as i32
}

/// The float an argument stands for.
pub fn arg_float(v: i32) -> f32 {
    f32::from_bits(v as u32)
}

impl AtCommand {
    /// The command's name after `AT*`.
    pub fn name(&self) -> &'static str {
        match self {
            AtCommand::Ref { .. } => "REF",
            AtCommand::Pcmd { .. } => "PCMD",
            AtCommand::PcmdMag { .. } => "PCMD_MAG",
            AtCommand::Ftrim => "FTRIM",
            AtCommand::Config { .. } => "CONFIG",
            AtCommand::ConfigIds { .. } => "CONFIG_IDS",
            AtCommand::Comwdg => "COMWDG",
            AtCommand::Ctrl { .. } => "CTRL",
        }
    }

    /// Hover: PCMD with flags 0.
    pub fn hover() -> AtCommand {
        AtCommand::Pcmd {
            flags: 0,
            roll: 0.0,
            pitch: 0.0,
            gaz: 0.0,
            yaw: 0.0,
        }
    }

    /// The arguments after the sequence number, checked.
    fn args(&self) -> Result<Vec<String>, AtError> {
        let name = self.name();
        let float = |field: &'static str, v: f32| {
            if v.is_finite() && (-1.0..=1.0).contains(&v) {
                Ok(float_arg(v).to_string())
            } else {
                Err(AtError::Float {
                    command: name,
                    field,
                    value: format!("{v}"),
                })
            }
        };
        let text = |field: &'static str, s: &str| {
            if s.contains(['"', '\r', '\n', '\0']) {
                Err(AtError::Text {
                    command: name,
                    field,
                })
            } else {
                Ok(format!("\"{s}\""))
            }
        };
        Ok(match self {
            AtCommand::Ref { takeoff, emergency } => {
                let mut v = REF_BASE;
                if *takeoff {
                    v |= REF_TAKEOFF;
                }
                if *emergency {
                    v |= REF_EMERGENCY;
                }
                vec![v.to_string()]
            }
            AtCommand::Pcmd {
                flags,
                roll,
                pitch,
                gaz,
                yaw,
            } => vec![
                flags.to_string(),
                float("roll", *roll)?,
                float("pitch", *pitch)?,
                float("gaz", *gaz)?,
                float("yaw", *yaw)?,
            ],
            AtCommand::PcmdMag {
                flags,
                roll,
                pitch,
                gaz,
                yaw,
                psi,
                psi_accuracy,
            } => vec![
                flags.to_string(),
                float("roll", *roll)?,
                float("pitch", *pitch)?,
                float("gaz", *gaz)?,
                float("yaw", *yaw)?,
                float("psi", *psi)?,
                float("psi_accuracy", *psi_accuracy)?,
            ],
            AtCommand::Ftrim | AtCommand::Comwdg => vec![],
            AtCommand::Config { key, value } => vec![text("key", key)?, text("value", value)?],
            AtCommand::ConfigIds {
                session,
                user,
                application,
            } => vec![
                text("session", session)?,
                text("user", user)?,
                text("application", application)?,
            ],
            AtCommand::Ctrl { mode, other } => vec![mode.to_string(), other.to_string()],
        })
    }

    /// The command with sequence number `seq`, ending in `\r`.
    pub fn encode(&self, seq: u32) -> Result<String, AtError> {
        let mut s = format!("AT*{}={seq}", self.name());
        for a in self.args()? {
            s.push(',');
            s.push_str(&a);
        }
        s.push('\r');
        if s.len() > MAX_COMMAND {
            return Err(AtError::TooLong { length: s.len() });
        }
        Ok(s)
    }
}

/// Numbers commands from 1 and packs them into datagrams.
#[derive(Clone, Debug)]
pub struct AtSender {
    next: u32,
}

impl Default for AtSender {
    fn default() -> Self {
        AtSender { next: 1 }
    }
}

impl AtSender {
    /// A sender whose first command is number 1.
    pub fn new() -> AtSender {
        AtSender::default()
    }

    /// The number the next command gets.
    pub fn next_sequence(&self) -> u32 {
        self.next
    }

    /// Starts the numbering over at 1 (the drone does so on a new client).
    pub fn restart(&mut self) {
        self.next = 1;
    }

    /// The commands as datagrams of at most `MAX_COMMAND` bytes each, in
    /// order, none split. A command that cannot be encoded is an error and
    /// takes no number.
    pub fn datagrams(&mut self, commands: &[AtCommand]) -> Result<Vec<Vec<u8>>, AtError> {
        let mut encoded = Vec::with_capacity(commands.len());
        for (k, c) in commands.iter().enumerate() {
            // u32 sequence numbers wrap after 2^32 commands (four years at 30 ms).
            encoded.push(c.encode(self.next.wrapping_add(k as u32))?);
        }
        self.next = self.next.wrapping_add(commands.len() as u32);
        let mut out: Vec<Vec<u8>> = Vec::new();
        for e in encoded {
            match out.last_mut() {
                Some(d) if d.len() + e.len() <= MAX_COMMAND => d.extend_from_slice(e.as_bytes()),
                _ => out.push(e.into_bytes()),
            }
        }
        Ok(out)
    }
}

/// A datagram read back: its commands with their sequence numbers, and the
/// bad ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decoded {
    /// Good commands, in order.
    pub commands: Vec<(u32, AtCommand)>,
    /// Bad commands, each naming its first byte.
    pub errors: Vec<AtError>,
}

fn int(s: &str) -> Result<i32, String> {
    s.parse::<i32>()
        .map_err(|_| format!("`{s}` is not a 32-bit integer"))
}

fn quoted(s: &str) -> Result<String, String> {
    s.strip_prefix('"')
        .and_then(|t| t.strip_suffix('"'))
        .filter(|t| !t.contains('"'))
        .map(str::to_string)
        .ok_or_else(|| format!("`{s}` is not a quoted string"))
}

/// Splits arguments at commas outside quotes.
fn split_args(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// Parses one command (without its `\r`).
fn decode_one(text: &str) -> Result<(u32, AtCommand), String> {
    let rest = text
        .strip_prefix("AT*")
        .ok_or_else(|| "does not start with AT*".to_string())?;
    let (name, args) = rest
        .split_once('=')
        .ok_or_else(|| format!("AT*{rest}: no `=`"))?;
    let a = split_args(args);
    let seq: u32 = a[0]
        .parse()
        .map_err(|_| format!("AT*{name}: sequence `{}` is not a number", a[0]))?;
    let want = |n: usize| {
        if a.len() == n + 1 {
            Ok(())
        } else {
            Err(format!(
                "AT*{name}: {} arguments, expected {n}",
                a.len() - 1
            ))
        }
    };
    // A stick value: finite and in -1..=1, as the encoder requires; a NaN
    // or an out-of-range value refuses the whole command (it is counted,
    // not obeyed).
    let stick = |field: &str, s: &str| {
        let v = arg_float(int(s)?);
        if v.is_finite() && (-1.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(format!(
                "AT*{name}: {field} = {v} is not a finite value in -1..=1"
            ))
        }
    };
    let finite = |field: &str, s: &str| {
        let v = arg_float(int(s)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("AT*{name}: {field} = {v} is not finite"))
        }
    };
    let cmd = match name {
        "REF" => {
            want(1)?;
            let v = int(a[1])? as u32;
            AtCommand::Ref {
                takeoff: v & REF_TAKEOFF != 0,
                emergency: v & REF_EMERGENCY != 0,
            }
        }
        "PCMD" => {
            want(5)?;
            AtCommand::Pcmd {
                flags: int(a[1])?,
                roll: stick("roll", a[2])?,
                pitch: stick("pitch", a[3])?,
                gaz: stick("gaz", a[4])?,
                yaw: stick("yaw", a[5])?,
            }
        }
        "PCMD_MAG" => {
            want(7)?;
            AtCommand::PcmdMag {
                flags: int(a[1])?,
                roll: stick("roll", a[2])?,
                pitch: stick("pitch", a[3])?,
                gaz: stick("gaz", a[4])?,
                yaw: stick("yaw", a[5])?,
                psi: stick("psi", a[6])?,
                psi_accuracy: finite("psi_accuracy", a[7])?,
            }
        }
        "FTRIM" => {
            want(0)?;
            AtCommand::Ftrim
        }
        "COMWDG" => {
            want(0)?;
            AtCommand::Comwdg
        }
        "CONFIG" => {
            want(2)?;
            AtCommand::Config {
                key: quoted(a[1])?,
                value: quoted(a[2])?,
            }
        }
        "CONFIG_IDS" => {
            want(3)?;
            AtCommand::ConfigIds {
                session: quoted(a[1])?,
                user: quoted(a[2])?,
                application: quoted(a[3])?,
            }
        }
        "CTRL" => {
            want(2)?;
            AtCommand::Ctrl {
                mode: int(a[1])?,
                other: int(a[2])?,
            }
        }
        other => return Err(format!("unknown command AT*{other}")),
    };
    Ok((seq, cmd))
}

/// Reads a datagram into commands. Each command ends at a `\r`; a command
/// that does not parse (or is cut off at the end) is reported with the
/// offset of its first byte, and reading goes on after its `\r`.
pub fn decode(datagram: &[u8]) -> Decoded {
    let mut d = Decoded::default();
    let mut start = 0;
    while start < datagram.len() {
        let end = datagram[start..]
            .iter()
            .position(|&b| b == b'\r')
            .map(|i| start + i);
        let bad = |reason: String| AtError::Bad {
            offset: start,
            reason,
        };
        let Some(end) = end else {
            d.errors.push(bad("the command has no closing CR".into()));
            break;
        };
        let result = if end - start + 1 > MAX_COMMAND {
            Err(format!(
                "a command of {} bytes, over {MAX_COMMAND}",
                end - start + 1
            ))
        } else {
            std::str::from_utf8(&datagram[start..end])
                .map_err(|_| "not ASCII".to_string())
                .and_then(decode_one)
        };
        match result {
            Ok(c) => d.commands.push(c),
            Err(r) => d.errors.push(bad(r)),
        }
        start = end + 1;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_examples() {
        assert_eq!(float_arg(-0.8), -1085485875);
        let takeoff = AtCommand::Ref {
            takeoff: true,
            emergency: false,
        };
        assert_eq!(takeoff.encode(1).unwrap(), "AT*REF=1,290718208\r");
        let land = AtCommand::Ref {
            takeoff: false,
            emergency: false,
        };
        assert_eq!(land.encode(2).unwrap(), "AT*REF=2,290717696\r");
        let c = AtCommand::Config {
            key: "video:video_channel".into(),
            value: "1".into(),
        };
        assert_eq!(
            c.encode(5).unwrap(),
            "AT*CONFIG=5,\"video:video_channel\",\"1\"\r"
        );
        let bad = AtCommand::Pcmd {
            flags: 1,
            roll: f32::NAN,
            pitch: 0.0,
            gaz: 0.0,
            yaw: 0.0,
        };
        assert!(matches!(
            bad.encode(1),
            Err(AtError::Float { field: "roll", .. })
        ));
    }

    #[test]
    fn datagrams_pack_without_splitting_and_decode_back() {
        let mut s = AtSender::new();
        let cmds: Vec<AtCommand> = (0..200)
            .map(|k| AtCommand::Pcmd {
                flags: 1,
                roll: (k as f32 / 200.0) - 0.5,
                pitch: -0.25,
                gaz: 0.0,
                yaw: 1.0,
            })
            .collect();
        let grams = s.datagrams(&cmds).unwrap();
        assert!(grams.len() > 1);
        let mut back = Vec::new();
        for g in &grams {
            assert!(g.len() <= MAX_COMMAND && g.ends_with(b"\r"));
            let d = decode(g);
            assert!(d.errors.is_empty(), "{:?}", d.errors);
            back.extend(d.commands);
        }
        assert_eq!(back.len(), 200);
        for (k, (seq, c)) in back.iter().enumerate() {
            assert_eq!((*seq, c), (k as u32 + 1, &cmds[k]));
        }
        assert_eq!(s.next_sequence(), 201);
    }

    #[test]
    fn a_bad_command_is_named_by_its_first_byte() {
        let d = decode(b"AT*COMWDG=1\rAT*PCMD=2,1,x,0,0,0\rAT*FTRIM=3\rAT*REF=4");
        assert_eq!(d.commands.len(), 2);
        assert_eq!(d.commands[1], (3, AtCommand::Ftrim));
        assert!(
            matches!(&d.errors[0], AtError::Bad { offset: 12, .. }),
            "{:?}",
            d.errors
        );
        assert!(
            matches!(&d.errors[1], AtError::Bad { offset: 43, .. }),
            "{:?}",
            d.errors
        );
    }

    #[test]
    fn a_stick_value_that_is_nan_or_out_of_range_refuses_its_command() {
        // 2143289344 is a quiet NaN's bits, 2147483647 another NaN,
        // 1065353216 is 1.0, 1073741824 is 2.0, -1082130432 is -1.0.
        let d = decode(
            b"AT*PCMD=1,1,2143289344,0,0,0\rAT*PCMD=2,1,0,2147483647,0,0\r\
              AT*PCMD=3,1,0,0,1073741824,0\rAT*PCMD=4,1,1065353216,-1082130432,0,0\r\
              AT*PCMD_MAG=5,1,0,0,0,0,2143289344,0\r",
        );
        assert_eq!(
            d.commands,
            vec![(
                4,
                AtCommand::Pcmd {
                    flags: 1,
                    roll: 1.0,
                    pitch: -1.0,
                    gaz: 0.0,
                    yaw: 0.0
                }
            )]
        );
        assert_eq!(d.errors.len(), 4, "{:?}", d.errors);
        let text = d.errors[0].to_string();
        assert!(text.contains("AT*PCMD: roll = NaN"), "{text}");
        assert!(
            d.errors[2].to_string().contains("gaz = 2"),
            "{}",
            d.errors[2]
        );
        assert!(
            d.errors[3].to_string().contains("psi = NaN"),
            "{}",
            d.errors[3]
        );
    }

    #[test]
    fn error_messages_name_the_command_and_field() {
        let cases = [
            (
                AtError::Float {
                    command: "PCMD",
                    field: "roll",
                    value: "NaN".into(),
                },
                "AT*PCMD: roll = NaN is not a finite value in -1..=1",
            ),
            (
                AtError::Text {
                    command: "CONFIG",
                    field: "key",
                },
                "AT*CONFIG: key holds a quote, CR, LF or NUL",
            ),
            (
                AtError::TooLong { length: 2000 },
                "AT command of 2000 bytes, over 1024",
            ),
            (
                AtError::Bad {
                    offset: 12,
                    reason: "no =".into(),
                },
                "AT datagram, byte 12: no =",
            ),
        ];
        for (e, text) in cases {
            assert_eq!(e.to_string(), text);
        }
    }
}
