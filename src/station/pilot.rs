//! The station's flight logic, free of I/O and of the clock (times are
//! seconds on the station's clock, passed in): the phases of a flight,
//! which camera each frame came from, when to refresh the bottom
//! reference, and the commands of each 30 ms tick
//! (docs/SPEC.md, "The station's pilot").
//!
//! Safety rules, each enforced here and tested: forward motion only from a
//! decision whose frame arrived at most `fresh` seconds ago (else hover);
//! hover while the camera is switched or the reference refreshed; land
//! when asked and when navdata has been silent for `link_timeout`.

use super::avoidance::Avoidance;
use super::steer::{Motion, SteerParams, Steering, Stick};
use crate::avoid::{FloorProfile, PlannerParams};
use crate::drone::at::AtCommand;
use crate::drone::navdata::{ControlState, DroneState, Navdata};
use crate::nav::Decision;
use serde::{Deserialize, Serialize};

/// When the bottom reference is refreshed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefreshParams {
    /// Refresh right after take-off.
    pub at_takeoff: bool,
    /// Refresh every this many seconds of flight (0: never on a timer).
    pub every: f64,
    /// Refresh when the floor share of the mask's bottom eighth stays under this ...
    pub near_floor_below: f64,
    /// ... for this many results in a row ...
    pub for_results: u32,
    /// ... and the last refresh is at least this many seconds ago.
    pub min_gap: f64,
    /// Bottom frames taken per refresh (1..=64).
    pub frames: u32,
    /// Seconds after a switch command before an IDR is trusted to come from the new camera.
    pub settle: f64,
    /// Seconds to wait for a switch before asking again.
    pub retry: f64,
    /// A due refresh waits, flying on, until the planner's clearance along
    /// the heading is at least this many metres (the vfh planner; the
    /// columns rule has no range and does not wait) ...
    pub clear_ahead: f64,
    /// ... or until it has waited this many seconds ...
    pub wait_at_most: f64,
    /// ... and then hovers, the front camera still on, until navdata's
    /// horizontal speed is under this (m/s) before it switches cameras.
    pub still_below: f64,
}

impl Default for RefreshParams {
    fn default() -> Self {
        RefreshParams {
            at_takeoff: true,
            every: 30.0,
            near_floor_below: 0.25,
            for_results: 8,
            min_gap: 10.0,
            frames: 3,
            settle: 1.5,
            retry: 4.0,
            clear_ahead: 1.5,
            wait_at_most: 8.0,
            still_below: 0.1,
        }
    }
}

/// Longest hover before a refresh's camera switch, seconds: about six of
/// the hover brake's time constants (0.35 s), so a drone still moving by
/// then is not slowing (navdata's velocity is biased, or it drifts).
const BRAKE_AT_MOST: f64 = 2.0;

/// How the pilot turns results into steering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlannerKind {
    /// The thesis's rule: the column with most floor, voted over frames.
    Columns,
    /// Ranged scans into a local map and a VFH+-style planner with speed control.
    #[default]
    Vfh,
}

impl PlannerKind {
    /// Its name, as the pilot file and `--planner` spell it.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Columns => "columns",
            PlannerKind::Vfh => "vfh",
        }
    }

    /// The kind of a name.
    pub fn parse(s: &str) -> Result<PlannerKind, String> {
        match s {
            "columns" => Ok(PlannerKind::Columns),
            "vfh" => Ok(PlannerKind::Vfh),
            _ => Err(format!("`{s}` is not a planner: columns or vfh")),
        }
    }
}

/// Everything the pilot is told.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PilotParams {
    /// Which planner steers.
    pub planner: PlannerKind,
    /// The vfh planner's constants.
    pub vfh: PlannerParams,
    /// Seconds a front frame stays fresh enough to fly forward on.
    pub fresh: f64,
    /// Seconds of navdata silence that count as a lost link (land).
    pub link_timeout: f64,
    /// Seconds of forward commands with no forward speed (under 0.05 m/s
    /// in navdata) before the drone counts as blocked (0: never).
    pub blocked_after: f64,
    /// Seconds a blocked drone backs off and turns.
    pub escape: f64,
    /// Steering.
    pub steer: SteerParams,
    /// Bottom reference refreshes.
    pub refresh: RefreshParams,
}

impl Default for PilotParams {
    fn default() -> Self {
        PilotParams {
            planner: PlannerKind::default(),
            vfh: PlannerParams::default(),
            fresh: 0.3,
            link_timeout: 1.5,
            blocked_after: 1.0,
            escape: 1.5,
            steer: SteerParams::default(),
            refresh: RefreshParams::default(),
        }
    }
}

impl PilotParams {
    /// Checks every field's range, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        let r = &self.refresh;
        let within = crate::params::check_range;
        within("fresh", self.fresh, 0.03, 2.0)?;
        within("link_timeout", self.link_timeout, 0.3, 10.0)?;
        within("blocked_after", self.blocked_after, 0.0, 10.0)?;
        within("escape", self.escape, 0.0, 10.0)?;
        within("refresh.every", r.every, 0.0, 3600.0)?;
        within("refresh.near_floor_below", r.near_floor_below, 0.0, 1.0)?;
        within("refresh.min_gap", r.min_gap, 0.0, 3600.0)?;
        within("refresh.settle", r.settle, 0.0, 10.0)?;
        within("refresh.retry", r.retry, 0.5, 30.0)?;
        within("refresh.clear_ahead", r.clear_ahead, 0.0, 10.0)?;
        within("refresh.wait_at_most", r.wait_at_most, 0.0, 600.0)?;
        within("refresh.still_below", r.still_below, 0.01, 5.0)?;
        if !(1..=64).contains(&r.frames) {
            return Err(format!("refresh.frames = {}: 1..64", r.frames));
        }
        self.vfh.validate()?;
        self.steer.validate()
    }

    /// Parses a pilot file's TOML text (absent fields keep their defaults)
    /// and validates it; errors name `origin` and the field.
    pub fn parse(text: &str, origin: &std::path::Path) -> crate::error::Result<PilotParams> {
        let bad = |reason: String| crate::error::Error::PilotFile {
            path: origin.to_path_buf(),
            reason,
        };
        let params = PilotParams::deserialize(toml::Deserializer::new(text))
            .map_err(|e| bad(e.to_string().trim().replace('\n', " ")))?;
        params.validate().map_err(bad)?;
        Ok(params)
    }

    /// Reads and parses a pilot file (`--pilot`).
    pub fn load(path: &std::path::Path) -> crate::error::Result<PilotParams> {
        PilotParams::parse(&crate::files::read_text(path)?, path)
    }
}

/// Which camera a frame came from, as far as the station can tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameUse {
    /// The front camera: segment it.
    Front,
    /// The bottom camera: add it to the reference.
    Bottom,
    /// During a switch (either camera): drop it.
    Discard,
}

/// A front frame's result from the engine.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FrontResult {
    /// Station seconds when the frame arrived.
    pub arrival: f64,
    /// Station seconds when it was captured (estimated from its PaVE
    /// timestamp); the frame's age counts from here.
    pub captured: f64,
    /// Its PaVE frame number.
    pub frame: u32,
    /// Its frame was decoded with concealed areas: it may turn and brake
    /// the drone but never move it forward or sideways, nor mark the map.
    pub concealed: bool,
    /// Its navigation decision.
    pub decision: Decision,
    /// Floor share of the mask's bottom eighth of rows.
    pub near_floor: f64,
    /// The free region's share of the image.
    pub region: f64,
    /// The free region's reach per bearing, for the scan.
    #[serde(skip)]
    pub profile: FloorProfile,
}

/// The flight's phase.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlightPhase {
    /// Waiting for navdata in demo mode.
    Connecting,
    /// Taking off.
    TakingOff,
    /// Switching to the bottom camera (asked at this time).
    ToBottom(f64),
    /// Taking bottom frames (this many so far).
    Sampling(u32),
    /// Switching back to the front camera (asked at this time).
    ToFront(f64),
    /// Flying on the masks.
    Flying,
    /// Landing.
    Landing,
    /// On the ground, done.
    Landed,
}

impl FlightPhase {
    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            FlightPhase::Connecting => "connecting",
            FlightPhase::TakingOff => "taking-off",
            FlightPhase::ToBottom(_) => "to-bottom",
            FlightPhase::Sampling(_) => "sampling",
            FlightPhase::ToFront(_) => "to-front",
            FlightPhase::Flying => "flying",
            FlightPhase::Landing => "landing",
            FlightPhase::Landed => "landed",
        }
    }
}

/// What a tick decided, for the log and the live view.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TickRecord {
    /// Station seconds.
    pub time: f64,
    /// Phase name.
    pub phase: &'static str,
    /// The voted decision steered by (none while hovering for a reason).
    pub decision: Option<Decision>,
    /// The stick sent; none means hover (AT*PCMD flags 0).
    pub stick: Option<Stick>,
    /// Age of the newest front result's frame, seconds.
    pub frame_age: Option<f64>,
    /// Why it hovers, when it does.
    pub reason: Option<&'static str>,
}

impl TickRecord {
    /// Whether it moves the drone forward.
    pub fn forward(&self) -> bool {
        self.stick.is_some_and(|s| s.pitch < 0.0)
    }
}

/// Counters for the summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PilotStats {
    /// Bottom reference refreshes completed.
    pub refreshes: u32,
    /// Bottom frames taken.
    pub bottom_frames: u32,
    /// Frames dropped during camera switches.
    pub discarded: u32,
    /// Ticks that hovered because the newest result was stale.
    pub stale_ticks: u64,
    /// Ticks steered on a concealed frame's result (no forward motion).
    pub concealed_ticks: u64,
    /// Ticks that flew on a decision.
    pub steered_ticks: u64,
    /// Times the drone was found blocked (pushing without moving) and backed off.
    pub escapes: u32,
    /// Why the flight came down (None: it has not).
    pub landing: Option<LandingCause>,
}

/// Why a flight came down.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LandingCause {
    /// It was asked to (the end of the flight, Ctrl-C, an engine failure).
    Asked,
    /// No good navdata for `link_timeout`.
    LinkLost,
    /// The drone reported an emergency (state bit 31: motors cut).
    Emergency,
}

impl LandingCause {
    /// Whether the flight ended as planned (the exit code's question).
    pub fn planned(self) -> bool {
        self == LandingCause::Asked
    }

    /// What it says in a summary.
    pub fn describe(self, link_timeout: f64) -> String {
        match self {
            LandingCause::Asked => "landed as asked".into(),
            LandingCause::LinkLost => {
                format!("landed for link loss: no good navdata for {link_timeout} s")
            }
            LandingCause::Emergency => "the drone reported an emergency (motors cut)".into(),
        }
    }
}

/// The pilot.
#[derive(Clone, Debug)]
pub struct Pilot {
    params: PilotParams,
    needs_bottom: bool,
    phase: FlightPhase,
    steering: Steering,
    state: DroneState,
    major: Option<ControlState>,
    motion: Motion,
    battery: Option<u32>,
    navdata_at: Option<f64>,
    latest: Option<FrontResult>,
    low_streak: u32,
    last_refresh: f64,
    /// Since when a due refresh has waited for clearance ...
    refresh_waiting: Option<f64>,
    /// ... and since when it has hovered to stop.
    refresh_braking: Option<f64>,
    asked_demo: Option<f64>,
    land: bool,
    pushing_since: Option<f64>,
    escape_until: Option<f64>,
    stats: PilotStats,
    avoidance: Option<Avoidance>,
}

impl Pilot {
    /// A pilot for masks split into `columns`; `needs_bottom` when the
    /// methods need a bottom reference (Ulrich's do not).
    pub fn new(params: PilotParams, columns: u32, needs_bottom: bool) -> Pilot {
        let avoidance =
            (params.planner == PlannerKind::Vfh).then(|| Avoidance::new(params.vfh.clone()));
        let mut steer = params.steer.clone();
        if avoidance.is_some() {
            steer.height = params.vfh.height;
        }
        Pilot {
            steering: Steering::new(steer, columns),
            params,
            needs_bottom,
            phase: FlightPhase::Connecting,
            state: DroneState(0),
            major: None,
            motion: Motion::default(),
            battery: None,
            navdata_at: None,
            latest: None,
            low_streak: 0,
            refresh_waiting: None,
            refresh_braking: None,
            last_refresh: 0.0,
            asked_demo: None,
            land: false,
            pushing_since: None,
            escape_until: None,
            stats: PilotStats::default(),
            avoidance,
        }
    }

    /// The phase.
    pub fn phase(&self) -> FlightPhase {
        self.phase
    }

    /// Counters so far.
    pub fn stats(&self) -> PilotStats {
        self.stats
    }

    /// Battery percent from the newest navdata.
    pub fn battery(&self) -> Option<u32> {
        self.battery
    }

    /// Motion from the newest navdata.
    pub fn motion(&self) -> Motion {
        self.motion
    }

    /// The cameras' pitch and roll from the newest navdata with them (None
    /// before the first demo packet).
    pub fn attitude(&self) -> Option<crate::camera::Attitude> {
        self.major.map(|_| self.motion.attitude)
    }

    /// The planner's state (None with the columns planner).
    pub fn avoidance(&self) -> Option<&Avoidance> {
        self.avoidance.as_ref()
    }

    /// The newest front result.
    pub fn latest(&self) -> Option<FrontResult> {
        self.latest
    }

    /// Asks for a landing (end of the flight, Ctrl-C).
    pub fn land(&mut self) {
        self.land = true;
    }

    /// Takes one navdata packet (already judged fresh by sequence).
    pub fn on_navdata(&mut self, navdata: &Navdata, now: f64) {
        self.state = navdata.state;
        self.navdata_at = Some(now);
        if let Some(Ok(demo)) = navdata.demo() {
            self.major = Some(demo.control_state());
            self.battery = Some(demo.battery);
            self.motion = Motion {
                velocity: [
                    demo.velocity[0] as f64 / 1000.0,
                    demo.velocity[1] as f64 / 1000.0,
                ],
                altitude: demo.altitude as f64 / 1000.0,
                heading_deg: demo.psi as f64 / 1000.0,
                attitude: crate::camera::Attitude {
                    pitch: (demo.theta as f64 / 1000.0).to_radians(),
                    roll: (demo.phi as f64 / 1000.0).to_radians(),
                },
            };
            if let Some(a) = self.avoidance.as_mut() {
                a.on_navdata(now, &self.motion);
            }
        }
    }

    /// What to do with a video frame that arrived now (within a phase).
    fn use_frame(&mut self, idr: bool, now: f64) -> FrameUse {
        let settled = |asked: f64| idr && now >= asked + self.params.refresh.settle;
        let r#use = match self.phase {
            FlightPhase::ToBottom(asked) if settled(asked) => {
                self.phase = FlightPhase::Sampling(0);
                FrameUse::Bottom
            }
            FlightPhase::ToBottom(_) | FlightPhase::ToFront(_) => FrameUse::Discard,
            FlightPhase::Sampling(_) => FrameUse::Bottom,
            _ => FrameUse::Front,
        };
        if r#use == FrameUse::Discard {
            self.stats.discarded += 1;
        }
        r#use
    }

    /// Whether a frame that arrived now ends a switch back to the front camera.
    fn front_settled(&self, idr: bool, now: f64) -> bool {
        matches!(self.phase, FlightPhase::ToFront(asked) if idr && now >= asked + self.params.refresh.settle)
    }

    /// What to do with a video frame (an IDR or not) that arrived now.
    pub fn classify(&mut self, idr: bool, now: f64) -> FrameUse {
        if self.front_settled(idr, now) {
            self.phase = FlightPhase::Flying;
            self.last_refresh = now;
            self.stats.refreshes += 1;
            self.steering.reset();
            if let Some(a) = self.avoidance.as_mut() {
                a.resume();
            }
            self.latest = None;
            self.low_streak = 0;
            return FrameUse::Front;
        }
        self.use_frame(idr, now)
    }

    /// A bottom frame was added to the reference.
    pub fn on_bottom_used(&mut self) {
        self.stats.bottom_frames += 1;
        if let FlightPhase::Sampling(n) = self.phase {
            self.phase = FlightPhase::Sampling(n + 1);
        }
    }

    /// Takes a front frame's result.
    pub fn on_result(&mut self, result: FrontResult) {
        if self.phase != FlightPhase::Flying {
            return;
        }
        if self.latest.is_some_and(|l| l.arrival > result.arrival) {
            return; // an older frame's result than the one held
        }
        self.steering.vote(result.decision);
        if let Some(a) = self.avoidance.as_mut().filter(|_| !result.concealed) {
            a.on_profile(&result.profile, result.captured);
        }
        self.low_streak = if result.near_floor < self.params.refresh.near_floor_below {
            self.low_streak + 1
        } else {
            0
        };
        self.latest = Some(result);
    }

    /// Whether a due refresh may begin braking: the planner sees at least
    /// `clear_ahead` along the heading (a refresh hovers blind for seconds;
    /// not next to what made the near floor vanish), or it has waited
    /// `wait_at_most`. Starts the wait.
    fn refresh_clear(&mut self, now: f64) -> bool {
        let r = &self.params.refresh;
        let since = *self.refresh_waiting.get_or_insert(now);
        // No planner: no range to wait for; a planner with no plan yet:
        // not known to be clear.
        let clear = match self.avoidance.as_ref() {
            None => true,
            Some(a) => a.plan().is_some_and(|p| p.clearance >= r.clear_ahead),
        };
        clear || now - since >= r.wait_at_most
    }

    fn refresh_due(&self, now: f64) -> bool {
        let r = &self.params.refresh;
        if !self.needs_bottom {
            return false;
        }
        let since = now - self.last_refresh;
        (r.every > 0.0 && since >= r.every)
            || (self.low_streak >= r.for_results && since >= r.min_gap)
    }

    /// Forward commands that do not move the drone (navdata's forward
    /// speed under 0.05 m/s) for `blocked_after` seconds: it is pressed
    /// against something the mask did not show. Back off for `escape`.
    fn watch_for_blocking(&mut self, stick: Stick, now: f64) {
        if self.params.blocked_after <= 0.0
            || stick.pitch > -0.01
            || self.motion.velocity[0] >= 0.05
        {
            self.pushing_since = None;
            return;
        }
        let since = *self.pushing_since.get_or_insert(now);
        if now - since >= self.params.blocked_after {
            self.pushing_since = None;
            self.escape_until = Some(now + self.params.escape);
            self.steering.reset();
            if let Some(a) = self.avoidance.as_mut() {
                a.bumped();
            }
            self.stats.escapes += 1;
        }
    }

    /// The decision and stick of a tick flying on a fresh result (a
    /// stick of None hovers to brake).
    fn steer(&mut self, now: f64) -> (Decision, Option<Stick>) {
        if let Some(a) = self.avoidance.as_mut() {
            if let Some(s) = a.tick(now, &self.motion, &self.steering) {
                return (s.decision, s.stick);
            }
        }
        let d = self.steering.decision().expect("a result was voted");
        (d, Some(self.steering.stick(d, &self.motion)))
    }

    fn airborne(&self) -> bool {
        self.major.is_some_and(ControlState::is_airborne)
    }

    /// The commands of one tick at `now`, and the record of what it decided.
    pub fn tick(&mut self, now: f64) -> (Vec<AtCommand>, TickRecord) {
        let mut out = Vec::new();
        if self.state.com_watchdog() {
            out.push(AtCommand::Comwdg);
        }
        if self.state.bit(6) {
            out.push(AtCommand::Ctrl { mode: 5, other: 0 });
        }
        let link_lost = self
            .navdata_at
            .is_some_and(|t| now - t > self.params.link_timeout);
        if self.state.emergency() && self.phase != FlightPhase::Landed {
            // The motors are cut (or were at connection): nothing to land,
            // and no take-off until the drone is reset by hand.
            self.phase = FlightPhase::Landed;
            self.stats.landing.get_or_insert(LandingCause::Emergency);
        }
        if (self.land || link_lost)
            && !matches!(self.phase, FlightPhase::Landing | FlightPhase::Landed)
        {
            self.phase = FlightPhase::Landing;
            self.stats.landing.get_or_insert(if link_lost {
                LandingCause::LinkLost
            } else {
                LandingCause::Asked
            });
        }
        let mut decision = None;
        let mut stick = None;
        let mut reason = None;
        let frame_age = self.latest.map(|r| now - r.captured);
        let takeoff = match self.phase {
            FlightPhase::Connecting => {
                reason = Some("connecting");
                if self.state.navdata_demo() && self.major.is_some() {
                    out.push(AtCommand::Ftrim);
                    self.phase = FlightPhase::TakingOff;
                } else if self.asked_demo.is_none_or(|t| now - t >= 1.0) {
                    self.asked_demo = Some(now);
                    out.push(config("general:navdata_demo", "TRUE"));
                }
                false
            }
            FlightPhase::TakingOff => {
                reason = Some("taking off");
                if self.airborne() && self.motion.altitude >= 0.5 * self.steering.height() {
                    self.last_refresh = now;
                    if self.needs_bottom && self.params.refresh.at_takeoff {
                        self.phase = FlightPhase::ToBottom(now);
                        out.push(config("video:video_channel", "1"));
                    } else {
                        self.phase = FlightPhase::Flying;
                    }
                }
                true
            }
            FlightPhase::ToBottom(asked) | FlightPhase::ToFront(asked) => {
                reason = Some("switching camera");
                if now - asked >= self.params.refresh.retry {
                    let (channel, again) = match self.phase {
                        FlightPhase::ToBottom(_) => ("1", FlightPhase::ToBottom(now)),
                        _ => ("0", FlightPhase::ToFront(now)),
                    };
                    out.push(config("video:video_channel", channel));
                    self.phase = again;
                }
                true
            }
            FlightPhase::Sampling(n) => {
                reason = Some("sampling the floor");
                if n >= self.params.refresh.frames {
                    self.phase = FlightPhase::ToFront(now);
                    out.push(config("video:video_channel", "0"));
                }
                true
            }
            FlightPhase::Flying => {
                let due = self.refresh_due(now);
                if !due {
                    self.refresh_waiting = None;
                    self.refresh_braking = None;
                }
                if due && self.refresh_clear(now) {
                    // Stop with the front camera on; switch when still (or
                    // after BRAKE_AT_MOST: a biased velocity never reads 0).
                    let braking = *self.refresh_braking.get_or_insert(now);
                    let [forward, right] = self.motion.velocity;
                    if forward.hypot(right) < self.params.refresh.still_below
                        || now - braking >= BRAKE_AT_MOST
                    {
                        self.refresh_waiting = None;
                        self.refresh_braking = None;
                        self.phase = FlightPhase::ToBottom(now);
                        out.push(config("video:video_channel", "1"));
                        reason = Some("refresh");
                    } else {
                        reason = Some("braking to refresh");
                    }
                } else if self.escape_until.is_some_and(|t| now < t) {
                    // Blocked: back off and turn, whatever the mask says.
                    stick = Some(self.steering.escape(&self.motion));
                    reason = Some("blocked");
                } else if frame_age.is_some_and(|a| a <= self.params.fresh) {
                    let (d, mut s) = self.steer(now);
                    if self.latest.is_some_and(|r| r.concealed) {
                        // Parts of the image are guesses: turn or brake, never
                        // move into what it shows.
                        s = s.map(Stick::without_advance);
                        reason = Some("concealed frame");
                        self.stats.concealed_ticks += 1;
                    }
                    decision = Some(d);
                    stick = s;
                    if s.is_none() {
                        reason = Some("braking");
                    }
                    self.stats.steered_ticks += 1;
                    if let Some(s) = s {
                        self.watch_for_blocking(s, now);
                    }
                } else {
                    reason = Some("stale");
                    self.stats.stale_ticks += 1;
                }
                true
            }
            FlightPhase::Landing => {
                reason = Some("landing");
                if self.major == Some(ControlState::Landed) && !link_lost {
                    self.phase = FlightPhase::Landed;
                }
                false
            }
            FlightPhase::Landed => {
                reason = Some("landed");
                false
            }
        };
        out.push(AtCommand::Ref {
            takeoff,
            emergency: false,
        });
        // A stick the encoder would refuse hovers instead: no error may
        // end a flight (navdata is checked where it is parsed; this is the
        // last guard).
        let stick = stick.filter(Stick::sendable);
        out.push(match stick {
            Some(s) => AtCommand::Pcmd {
                flags: crate::drone::at::PCMD_PROGRESSIVE,
                roll: s.roll,
                pitch: s.pitch,
                gaz: s.gaz,
                yaw: s.yaw,
            },
            None => AtCommand::hover(),
        });
        let record = TickRecord {
            time: now,
            phase: self.phase.name(),
            decision,
            stick,
            frame_age,
            reason,
        };
        (out, record)
    }
}

fn config(key: &str, value: &str) -> AtCommand {
    AtCommand::Config {
        key: key.into(),
        value: value.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pilot_file_is_parsed_validated_and_named_in_errors() {
        let path = std::path::Path::new("p.toml");
        let p = PilotParams::parse("fresh = 0.5\n[refresh]\nframes = 4\n", path).unwrap();
        assert_eq!((p.fresh, p.refresh.frames), (0.5, 4));
        assert_eq!(p.steer, PilotParams::default().steer);
        assert_eq!(p.planner, PlannerKind::Vfh, "the default planner");
        let columns = PilotParams::parse("planner = \"columns\"\n", path).unwrap();
        assert_eq!(columns.planner, PlannerKind::Columns);
        for (text, field) in [
            ("fresh = 9.0", "fresh"),
            ("frsh = 1", "frsh"),
            ("[refresh]\nframes = 0", "refresh.frames"),
            ("[vfh]\nradius = 9.0", "vfh.radius"),
            ("planner = \"wander\"", "wander"),
        ] {
            let e = PilotParams::parse(text, path).unwrap_err();
            assert!(matches!(e, crate::error::Error::PilotFile { .. }), "{e:?}");
            let m = e.to_string();
            assert!(m.starts_with("p.toml: ") && m.contains(field), "{m}");
        }
    }
}
