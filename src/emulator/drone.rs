//! The emulated AR.Drone 2 as the protocol sees it, free of I/O and of
//! the clock: AT datagrams in, navdata datagrams and PaVE frames out, one
//! tick at a time. The network server (`net`) and the lock-step
//! simulation (`crate::flight`) both drive it.
//!
//! What it obeys (docs/PROTOCOL.md, "The emulator"): AT*REF take-off,
//! landing and emergency; AT*PCMD (flag bit 0: move, else hover);
//! AT*CONFIG `general:navdata_demo` and `video:video_channel` (the switch
//! takes effect at the first IDR frame at least `switch_delay` after the
//! command); AT*CTRL 5 (clears the command acknowledgement); AT*COMWDG;
//! AT*FTRIM. Commands numbered below the newest are ignored, except a 1,
//! which restarts the count (a new client). Without commands for
//! `watchdog` seconds it hovers and raises state bit 30 until an
//! AT*COMWDG; after `land_after` seconds it lands itself.

use super::link::{Delivery, SensorNoise, SensorState, VideoLink, VideoLinkState};
use super::model::{Control, ModelParams, Phase, Quadrotor};
use crate::drone::at::{self, AtCommand, PCMD_PROGRESSIVE};
use crate::drone::navdata::{ControlState, Demo, DroneState, NavOption, Navdata};
use crate::drone::pave::{self, PaveFrame};
use crate::drone::video::{VideoEncoder, VideoError};
use crate::scene::geometry::World;
use crate::scene::path::Pose;
use crate::scene::render::{render_bottom, render_front};
use crate::scene::room::Room;

/// Which camera streams.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Camera {
    /// The front camera (`video:video_channel` 0).
    Front,
    /// The bottom camera (1).
    Bottom,
}

/// The largest stream the emulator renders (the AR.Drone 2's 720p mode, rounded up).
pub const MAX_STREAM: (u32, u32) = (1280, 720);

/// The emulator's settings.
#[derive(Clone, Debug)]
pub struct EmulatorConfig {
    /// The room flown in.
    pub room: Room,
    /// Seed of the room's textures and the sensor noise.
    pub seed: u64,
    /// Where the drone stands at the start.
    pub start: Pose,
    /// Stream size (both cameras; the AR.Drone 2 streams 640x360).
    pub size: (u32, u32),
    /// Seconds a tick lasts (the AT commands' 30 ms period).
    pub tick: f64,
    /// A video frame every this many ticks (2: 16.7 frames per second).
    pub video_every: u32,
    /// A navdata datagram every this many ticks (2: 16.7 Hz, the demo mode's rate).
    pub navdata_every: u32,
    /// An IDR frame every this many frames.
    pub idr_period: u32,
    /// Seconds from a camera-switch command until the switch may happen.
    pub switch_delay: f64,
    /// Seconds without commands before it hovers and raises bit 30.
    pub watchdog: f64,
    /// Seconds without commands before it lands itself.
    pub land_after: f64,
    /// The flight model.
    pub model: ModelParams,
    /// The Wi-Fi video link's latency and losses (None: every frame
    /// arrives as it is captured, as the network server sends them).
    pub link: Option<VideoLink>,
    /// The navdata sensors' noise, bias and drift (None: exact).
    pub sensors: Option<SensorNoise>,
    /// Whether each front frame carries the renderer's floor label (the
    /// simulation's `truth` oracle).
    pub labels: bool,
}

impl EmulatorConfig {
    /// Defaults for a room and a start pose.
    pub fn new(room: Room, seed: u64, start: Pose) -> EmulatorConfig {
        EmulatorConfig {
            room,
            seed,
            start,
            size: (640, 360),
            tick: 0.03,
            video_every: 2,
            navdata_every: 2,
            idr_period: 8,
            switch_delay: 1.0,
            watchdog: 0.25,
            land_after: 2.0,
            model: ModelParams::default(),
            link: None,
            sensors: None,
            labels: false,
        }
    }
}

/// Commands the emulator's log keeps at least (it holds up to twice as
/// many, then forgets the oldest half): a client sending 64 KB datagrams
/// as fast as it can once took an unbounded log to 3.5 GB.
pub const LOG_KEPT: usize = 8192;

/// Counts of the commands received.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CommandCounts {
    /// Every command decoded.
    pub received: u64,
    /// Those obeyed (not out of order).
    pub obeyed: u64,
    /// Those obeyed that move the drone forward.
    pub forward_obeyed: u64,
}

/// One command as received, for the log.
#[derive(Clone, Debug, PartialEq)]
pub struct Received {
    /// Emulator seconds.
    pub time: f64,
    /// Its sequence number.
    pub sequence: u32,
    /// The command.
    pub command: AtCommand,
    /// Whether it was obeyed (not out of order).
    pub obeyed: bool,
}

impl Received {
    /// Whether this is a move with a forward (negative) pitch.
    pub fn forward(&self) -> bool {
        matches!(self.command, AtCommand::Pcmd { flags, pitch, .. }
            if flags & PCMD_PROGRESSIVE != 0 && pitch < 0.0)
    }
}

/// A frame the emulator sent, with the truth about it.
#[derive(Clone, Debug)]
pub struct SentFrame {
    /// The frame.
    pub pave: PaveFrame,
    /// The camera it came from.
    pub camera: Camera,
    /// Emulator seconds at capture.
    pub time: f64,
    /// Emulator seconds when it reaches the station (the capture time
    /// without a link model).
    pub arrival: f64,
    /// The front frame's floor label (255 floor), when the config asks.
    pub label: Option<Vec<u8>>,
}

/// What one tick produced.
#[derive(Clone, Debug, Default)]
pub struct TickOutput {
    /// A navdata datagram, when due (and the navdata stream is wanted).
    pub navdata: Option<Vec<u8>>,
    /// A video frame, when due.
    pub video: Option<SentFrame>,
}

/// The emulated drone.
pub struct Emulator {
    config: EmulatorConfig,
    /// The room as it is now (its walkers where they are).
    scene: Room,
    world: World,
    quad: Quadrotor,
    encoder: VideoEncoder,
    frames: u64,
    sent: [u64; 2],
    camera: Camera,
    pending: Option<(Camera, f64)>,
    demo: bool,
    ack: bool,
    watchdog_bit: bool,
    emergency: bool,
    last_command: Option<f64>,
    pcmd: Control,
    newest_sequence: Option<u32>,
    navdata_sequence: u32,
    ticks: u64,
    log: Vec<Received>,
    counts: CommandCounts,
    configs: Vec<(String, String)>,
    link: Option<VideoLinkState>,
    sensors: Option<SensorState>,
}

impl Emulator {
    /// A landed drone at the config's start.
    pub fn new(config: EmulatorConfig) -> Result<Emulator, VideoError> {
        let (w, h) = config.size;
        if !(16..=MAX_STREAM.0).contains(&w)
            || !(16..=MAX_STREAM.1).contains(&h)
            || w % 2 == 1
            || h % 2 == 1
        {
            return Err(VideoError::Encode(format!(
                "stream size {w}x{h}: even sides, 16..{} x 16..{}",
                MAX_STREAM.0, MAX_STREAM.1
            )));
        }
        Ok(Emulator {
            world: World::new(&config.room.at(0.0)),
            scene: config.room.at(0.0),
            quad: Quadrotor::new(config.model.clone(), &config.start),
            encoder: VideoEncoder::new(config.idr_period)?,
            frames: 0,
            sent: [0; 2],
            camera: Camera::Front,
            pending: None,
            demo: false,
            ack: false,
            watchdog_bit: false,
            emergency: false,
            last_command: None,
            pcmd: Control::Hover,
            newest_sequence: None,
            navdata_sequence: 0,
            ticks: 0,
            log: Vec::new(),
            counts: CommandCounts::default(),
            configs: Vec::new(),
            link: config
                .link
                .clone()
                .map(|l| VideoLinkState::new(l, config.seed)),
            sensors: config
                .sensors
                .clone()
                .map(|n| SensorState::new(n, config.seed)),
            config,
        })
    }

    /// The settings.
    pub fn config(&self) -> &EmulatorConfig {
        &self.config
    }

    /// The flight state.
    pub fn quad(&self) -> &Quadrotor {
        &self.quad
    }

    /// The room made ready for collisions and rendering.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Emulator seconds.
    pub fn time(&self) -> f64 {
        self.quad.time
    }

    /// The camera now streaming.
    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// The newest commands received, in order: at least the last
    /// [`LOG_KEPT`] (all of them while fewer have come). The counts of
    /// every command are in [`Emulator::counts`].
    pub fn log(&self) -> &[Received] {
        &self.log
    }

    /// Counts of every command received since the start.
    pub fn counts(&self) -> CommandCounts {
        self.counts
    }

    /// Frames captured by the front and the bottom camera.
    pub fn frames_by_camera(&self) -> [u64; 2] {
        self.sent
    }

    /// Video frames the link lost.
    pub fn frames_lost(&self) -> u64 {
        self.link.as_ref().map_or(0, |l| l.lost())
    }

    /// Every AT*CONFIG obeyed: key and value.
    pub fn configs(&self) -> &[(String, String)] {
        &self.configs
    }

    /// Takes one AT datagram.
    pub fn receive(&mut self, datagram: &[u8]) {
        let decoded = at::decode(datagram);
        for (sequence, command) in decoded.commands {
            let obeyed = match self.newest_sequence {
                Some(n) => sequence > n || sequence == 1,
                None => true,
            };
            if obeyed {
                self.newest_sequence = Some(sequence);
                self.obey(&command);
            }
            let received = Received {
                time: self.time(),
                sequence,
                command,
                obeyed,
            };
            self.counts.received += 1;
            self.counts.obeyed += obeyed as u64;
            self.counts.forward_obeyed += (obeyed && received.forward()) as u64;
            if self.log.len() >= 2 * LOG_KEPT {
                // Memory is bounded by design: the oldest half goes.
                self.log.drain(..LOG_KEPT);
            }
            self.log.push(received);
        }
    }

    fn obey(&mut self, command: &AtCommand) {
        let now = self.time();
        self.last_command = Some(now);
        match command {
            AtCommand::Ref { takeoff, emergency } => {
                if *emergency != self.emergency {
                    // The emergency bit toggles: cut the motors, or clear it.
                    self.emergency = *emergency;
                    if *emergency && self.quad.phase != Phase::Landed {
                        self.quad.cut();
                    }
                }
                if !self.emergency {
                    if *takeoff {
                        self.quad.take_off();
                    } else {
                        self.quad.land();
                    }
                }
            }
            AtCommand::Pcmd {
                flags,
                roll,
                pitch,
                gaz,
                yaw,
            }
            | AtCommand::PcmdMag {
                flags,
                roll,
                pitch,
                gaz,
                yaw,
                ..
            } => {
                self.pcmd = if flags & PCMD_PROGRESSIVE != 0 {
                    Control::Move {
                        roll: *roll as f64,
                        pitch: *pitch as f64,
                        gaz: *gaz as f64,
                        yaw: *yaw as f64,
                    }
                } else {
                    Control::Hover
                };
            }
            AtCommand::Config { key, value } => {
                match key.as_str() {
                    "general:navdata_demo" => self.demo = value.eq_ignore_ascii_case("TRUE"),
                    "video:video_channel" => {
                        let camera = if value.trim() == "1" {
                            Camera::Bottom
                        } else {
                            Camera::Front
                        };
                        self.pending = Some((camera, now + self.config.switch_delay));
                    }
                    _ => {}
                }
                self.configs.push((key.clone(), value.clone()));
                self.ack = true;
            }
            AtCommand::Ctrl { mode: 5, .. } => self.ack = false,
            AtCommand::Comwdg => self.watchdog_bit = false,
            AtCommand::Ftrim | AtCommand::Ctrl { .. } | AtCommand::ConfigIds { .. } => {}
        }
    }

    /// The state word as navdata sends it.
    pub fn state(&self) -> DroneState {
        let mut s = 0u32;
        let mut set = |bit: u32, on: bool| {
            if on {
                s |= 1 << bit;
            }
        };
        set(0, self.quad.phase != Phase::Landed);
        set(1, true);
        set(4, self.quad.phase != Phase::Landed);
        set(6, self.ack);
        set(7, true);
        set(10, self.demo);
        set(11, !self.demo);
        set(13, self.silence() > self.config.land_after);
        set(15, self.quad.battery < 20.0);
        set(24, true);
        set(25, true);
        set(26, true);
        set(30, self.watchdog_bit);
        set(31, self.emergency);
        DroneState(s)
    }

    fn silence(&self) -> f64 {
        self.last_command.map_or(0.0, |t| self.time() - t)
    }

    /// The navdata datagram for now: the demo option in demo mode, else the
    /// bootstrap packet (state, sequence and checksum only).
    pub fn navdata(&mut self) -> Vec<u8> {
        self.navdata_sequence = self.navdata_sequence.wrapping_add(1);
        let q = &self.quad;
        let mut options = Vec::new();
        if self.demo {
            let major = match q.phase {
                Phase::Landed => ControlState::Landed,
                Phase::TakingOff => ControlState::TransTakeoff,
                Phase::Flying if q.moving() => ControlState::Flying,
                Phase::Flying => ControlState::Hovering,
                Phase::Landing => ControlState::TransLanding,
            };
            let a = q.yaw_deg.to_radians();
            // Body-frame velocity: x forward, y right.
            let (mut vx, mut vy) = (
                q.velocity[0] * a.sin() + q.velocity[1] * a.cos(),
                q.velocity[0] * a.cos() - q.velocity[1] * a.sin(),
            );
            let (mut altitude, mut heading) = (q.position[2], q.yaw_deg);
            if let Some(sensors) = self.sensors.as_mut() {
                let r = sensors.read(q.time, [vx, vy], altitude, heading);
                ([vx, vy], altitude, heading) = (r.velocity, r.altitude, r.heading_deg);
            }
            let psi = if heading > 180.0 {
                heading - 360.0
            } else {
                heading
            };
            let demo = Demo {
                ctrl_state: major.ctrl_state(0),
                battery: q.battery.round() as u32,
                theta: (q.tilt[0].to_degrees() * 1000.0) as f32,
                phi: (q.tilt[1].to_degrees() * 1000.0) as f32,
                psi: (psi * 1000.0) as f32,
                altitude: (altitude * 1000.0).round() as i32,
                velocity: [
                    (vx * 1000.0) as f32,
                    (vy * 1000.0) as f32,
                    (q.velocity[2] * 1000.0) as f32,
                ],
                frame_index: self.frames as u32,
                ..Demo::default()
            };
            options.push(demo.to_option());
        }
        let options: Vec<NavOption> = options;
        Navdata {
            state: self.state(),
            sequence: self.navdata_sequence,
            vision_flag: 1,
            options,
        }
        .encode()
    }

    /// Advances one tick: the flight, then the navdata and video due.
    pub fn tick(&mut self) -> Result<TickOutput, VideoError> {
        let silence = self.silence();
        if self.last_command.is_some() && silence > self.config.watchdog {
            self.watchdog_bit = true;
        }
        if silence > self.config.land_after {
            self.quad.land();
        }
        let control = if self.watchdog_bit || self.emergency {
            Control::Hover
        } else {
            self.pcmd
        };
        if !self.config.room.walkers.is_empty() {
            // People walk: the world (and what is rendered) is the room now.
            self.scene = self.config.room.at(self.time());
            self.world = World::new(&self.scene);
        }
        self.quad.step(self.config.tick, control, &self.world);
        self.ticks += 1;
        let mut out = TickOutput::default();
        if self
            .ticks
            .is_multiple_of(self.config.navdata_every.max(1) as u64)
        {
            let lost = self.sensors.as_mut().is_some_and(|s| s.lost());
            let datagram = self.navdata();
            if !lost {
                out.navdata = Some(datagram);
            }
        }
        if self
            .ticks
            .is_multiple_of(self.config.video_every.max(1) as u64)
        {
            out.video = self.capture()?;
        }
        Ok(out)
    }

    /// Renders and encodes the next frame of the streaming camera, unless
    /// the link loses it (then it is neither rendered nor encoded).
    fn capture(&mut self) -> Result<Option<SentFrame>, VideoError> {
        let time = self.time();
        let arrival = match self.link.as_mut().map(|l| l.frame(time)) {
            Some(Delivery::Lost) => return Ok(None),
            Some(Delivery::At(t)) => t,
            None => time,
        };
        let idr = self
            .frames
            .is_multiple_of(self.config.idr_period.max(1) as u64);
        if let Some((camera, ready)) = self.pending {
            if idr && self.time() >= ready {
                self.camera = camera;
                self.pending = None;
            }
        }
        let pose = self.quad.pose();
        let frame_seed = self.config.seed ^ ((self.frames + 1) << 20);
        let c = &self.config;
        let (image, label) = match self.camera {
            Camera::Front => {
                let (image, label) =
                    render_front(&self.scene, &self.world, &pose, c.size, c.seed, frame_seed);
                (image, c.labels.then_some(label))
            }
            Camera::Bottom => (
                render_bottom(&self.scene, &self.world, &pose, c.size, c.seed, frame_seed),
                None,
            ),
        };
        let pave = self
            .encoder
            .encode(&image, (time * 1000.0).round() as u32)?;
        self.frames += 1;
        self.sent[(self.camera == Camera::Bottom) as usize] += 1;
        debug_assert_eq!(pave.header.frame_type == pave::FrameType::Idr, idr);
        Ok(Some(SentFrame {
            pave,
            camera: self.camera,
            time,
            arrival,
            label,
        }))
    }
}
