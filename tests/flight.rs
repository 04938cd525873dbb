//! The emulator, the station and closed-loop flights: the flight model, the
//! emulated protocol, the pilot's safety rules, lock-step determinism, real
//! flights over loopback with faults on the wire, and node-ar-drone's
//! client flying the emulator.

use groundseg::avoid::FloorProfile;
use groundseg::drone::at::{AtCommand, AtSender};
use groundseg::drone::navdata::{self, ControlState, DroneState, Navdata};
use groundseg::drone::Ports;
use groundseg::emulator::net::{received_between, Faults, Server};
use groundseg::emulator::{
    Camera, Control, Emulator, EmulatorConfig, ModelParams, Phase, Quadrotor,
};
use groundseg::flight::latency::EngineLatency;
use groundseg::flight::live::{demo, DemoSpec};
use groundseg::flight::{fly, start_pose, Eyes, FlightLog, FlightSpec, LinkModel};
use groundseg::nav::Decision;
use groundseg::scene::geometry::World;
use groundseg::scene::path::Pose;
use groundseg::scene::room::Room;
use groundseg::station::net::Quiet;
use groundseg::station::record::mcap::McapRecorder;
use groundseg::station::vision::Vision;
use groundseg::station::{FlightPhase, FrameUse, FrontResult, Pilot, PilotParams, PlannerKind};
use groundseg::{BackendChoice, Engine, Method, Params};
use std::net::{IpAddr, Ipv4Addr};
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub fn demo_room() -> Room {
    toml::from_str(include_str!("../fixtures/flight/demo-room.toml")).unwrap()
}

fn cpu(method: &str) -> Vision {
    let engine = Engine::open(&BackendChoice::Reference, Params::default()).unwrap();
    Vision::new(engine, Method::parse(method).unwrap())
}

fn at(pose: [f64; 3], yaw: f64) -> Pose {
    Pose {
        x: pose[0],
        y: pose[1],
        height: pose[2],
        yaw_deg: yaw,
        attitude: Default::default(),
    }
}

fn flying(room: &Room, pose: Pose) -> (Quadrotor, World) {
    let world = World::new(room);
    let mut q = Quadrotor::new(ModelParams::default(), &pose);
    q.take_off();
    while q.phase != Phase::Flying {
        q.step(0.03, Control::Hover, &world);
    }
    (q, world)
}

fn forward(pitch: f64) -> Control {
    Control::Move {
        roll: 0.0,
        pitch,
        gaz: 0.0,
        yaw: 0.0,
    }
}

#[test]
fn held_tilt_gives_the_documented_steady_speed_and_hover_brakes() {
    let (mut q, world) = flying(&demo_room(), at([1.0, 1.0, 0.0], 90.0));
    assert!((q.position[2] - 0.8).abs() < 1e-9, "take-off height");
    for _ in 0..200 {
        q.step(0.03, forward(-0.5), &world); // 6 s along +x
        if q.position[0] > 5.5 {
            break;
        }
    }
    let p = ModelParams::default();
    let steady = 9.81 * (0.5 * p.tilt_max).tan() / p.drag;
    let v = q.velocity[0];
    assert!(
        v > 0.8 * steady && v <= steady + 1e-9,
        "speed {v} vs steady {steady}"
    );
    assert!(q.velocity[1].abs() < 1e-6, "heading 90 moves along +x only");
    for _ in 0..100 {
        q.step(0.03, Control::Hover, &world);
    }
    let [vx, vy, _] = q.velocity;
    assert!(vx.hypot(vy) < 0.01, "hover brakes to a stop: {vx} {vy}");
    assert!((q.position[2] - 0.8).abs() < 0.01, "height held");
}

#[test]
fn a_doorway_is_flown_through_and_its_wall_stops_the_drone() {
    // A partition across the room at y = 5 with a 1 m doorway at x 2.5..3.5
    // (its lintel above 2 m): flown straight at, the gap lets the body through.
    let mut room = demo_room();
    room.obstacles.clear();
    let part = |x0: f64, x1: f64, kind, z: f64| groundseg::scene::room::Obstacle {
        kind,
        at: [(x0 + x1) / 2.0, 5.05],
        size: [x1 - x0, 0.1, z],
        colour: [0.8, 0.8, 0.8],
        facing: Default::default(),
    };
    use groundseg::scene::room::ObstacleKind::{Doorway, Partition};
    let w = room.size[0];
    room.obstacles.push(part(0.0, 2.5, Partition, room.size[2]));
    room.obstacles.push(part(3.5, w, Partition, room.size[2]));
    room.obstacles.push(part(2.5, 3.5, Doorway, 2.05));
    assert_eq!(room.validate(), Ok(()));
    let (mut q, world) = flying(&room, at([3.0, 1.5, 0.0], 0.0)); // north, centred on the gap
    for _ in 0..300 {
        q.step(0.03, forward(-0.3), &world);
        if q.position[1] > 7.0 {
            break;
        }
    }
    assert!(q.collisions.is_empty(), "{:?}", q.collisions);
    assert!(q.position[1] > 7.0, "through the doorway: {:?}", q.position);
    // Off the gap's line, the same flight ends on the partition.
    let (mut q, world) = flying(&room, at([1.5, 1.5, 0.0], 0.0));
    for _ in 0..300 {
        q.step(0.03, forward(-0.3), &world);
    }
    assert_eq!(q.collisions.len(), 1, "{:?}", q.collisions);
    assert!(
        q.position[1] < 5.0 - 0.25,
        "stopped before the partition: {:?}",
        q.position
    );
}

#[test]
fn a_wall_stops_the_drone_and_counts_once() {
    let (mut q, world) = flying(&demo_room(), at([1.0, 1.0, 0.0], 270.0)); // west
    for _ in 0..400 {
        q.step(0.03, forward(-0.6), &world);
    }
    assert_eq!(q.collisions.len(), 1, "{:?}", q.collisions);
    assert_eq!(
        q.collisions[0].contact,
        groundseg::scene::geometry::Contact::Wall(3)
    );
    assert!(
        q.position[0] >= 0.2585 - 1e-9,
        "never inside the wall: {}",
        q.position[0]
    );
    assert!(q.collisions[0].speed > 0.3);
}

fn send(e: &mut Emulator, sender: &mut AtSender, commands: &[AtCommand]) {
    for d in sender.datagrams(commands).unwrap() {
        e.receive(&d);
    }
}

fn last_navdata(e: &mut Emulator) -> Navdata {
    navdata::parse(&e.navdata()).unwrap()
}

#[test]
fn the_emulator_obeys_the_protocol() {
    let room = demo_room();
    let mut config = EmulatorConfig::new(room.clone(), 1, start_pose(&room).unwrap());
    config.size = (64, 36);
    let mut e = Emulator::new(config).unwrap();
    let mut s = AtSender::new();
    // Bootstrap until navdata_demo is set; the config raises the ack bit until AT*CTRL 5.
    assert!(last_navdata(&mut e).state.navdata_bootstrap());
    assert!(last_navdata(&mut e).demo().is_none());
    send(
        &mut e,
        &mut s,
        &[AtCommand::Config {
            key: "general:navdata_demo".into(),
            value: "TRUE".into(),
        }],
    );
    let n = last_navdata(&mut e);
    assert!(n.state.navdata_demo() && n.state.bit(6));
    assert_eq!(
        n.demo().unwrap().unwrap().control_state(),
        ControlState::Landed
    );
    send(&mut e, &mut s, &[AtCommand::Ctrl { mode: 5, other: 0 }]);
    assert!(!last_navdata(&mut e).state.bit(6));
    // Take off; commands keep the watchdog quiet.
    let keep = |e: &mut Emulator, s: &mut AtSender, ticks: u32, takeoff: bool| {
        for _ in 0..ticks {
            send(
                e,
                s,
                &[
                    AtCommand::Ref {
                        takeoff,
                        emergency: false,
                    },
                    AtCommand::hover(),
                ],
            );
            e.tick().unwrap();
        }
    };
    keep(&mut e, &mut s, 80, true);
    assert_eq!(e.quad().phase, Phase::Flying);
    assert_eq!(
        last_navdata(&mut e)
            .demo()
            .unwrap()
            .unwrap()
            .control_state(),
        ControlState::Hovering
    );
    // Camera switch: not before the delay, then at an IDR.
    send(
        &mut e,
        &mut s,
        &[AtCommand::Config {
            key: "video:video_channel".into(),
            value: "1".into(),
        }],
    );
    let asked = e.time();
    let mut switched = None;
    for _ in 0..120 {
        send(
            &mut e,
            &mut s,
            &[
                AtCommand::Ref {
                    takeoff: true,
                    emergency: false,
                },
                AtCommand::hover(),
            ],
        );
        let out = e.tick().unwrap();
        if let Some(v) = out.video {
            if v.camera == Camera::Bottom && switched.is_none() {
                assert_eq!(
                    v.pave.header.frame_type,
                    groundseg::drone::pave::FrameType::Idr
                );
                switched = Some(v.time);
            }
        }
    }
    let t = switched.expect("the camera switched");
    assert!(
        t >= asked + 1.0 && t < asked + 1.0 + 0.03 * 2.0 * 8.0 + 0.1,
        "switched at {t}, asked at {asked}"
    );
    // An out-of-order command is logged and ignored.
    let stale = AtCommand::Ref {
        takeoff: false,
        emergency: false,
    }
    .encode(3)
    .unwrap();
    e.receive(stale.as_bytes());
    assert!(!e.log().last().unwrap().obeyed);
    e.tick().unwrap();
    assert_eq!(e.quad().phase, Phase::Flying, "the stale land was ignored");
    // Silence: bit 30 after the watchdog, landing after 2 s.
    for _ in 0..10 {
        e.tick().unwrap();
    }
    assert!(DroneState(e.state().0).com_watchdog());
    for _ in 0..200 {
        e.tick().unwrap();
    }
    assert_eq!(
        e.quad().phase,
        Phase::Landed,
        "landed itself after 2 s of silence"
    );
}

fn navdata_with(state: u32, major: u32, altitude: i32) -> Navdata {
    let demo = groundseg::drone::navdata::Demo {
        ctrl_state: major << 16,
        battery: 90,
        altitude,
        ..Default::default()
    };
    Navdata {
        state: DroneState(state),
        sequence: 1,
        vision_flag: 0,
        options: vec![demo.to_option()],
    }
}

fn pcmd_of(commands: &[AtCommand]) -> &AtCommand {
    commands
        .iter()
        .find(|c| matches!(c, AtCommand::Pcmd { .. }))
        .expect("every tick sends a PCMD")
}

fn is_forward(c: &AtCommand) -> bool {
    matches!(c, AtCommand::Pcmd { flags: 1, pitch, .. } if *pitch < 0.0)
}

/// A pilot with the columns planner brought to the flying phase
/// (Ulrich-like: no bottom reference).
fn airborne_pilot() -> Pilot {
    airborne_pilot_with(PlannerKind::Columns)
}

/// A pilot with `planner` brought to the flying phase.
fn airborne_pilot_with(planner: PlannerKind) -> Pilot {
    let params = PilotParams {
        planner,
        ..Default::default()
    };
    let mut p = Pilot::new(params, 3, false);
    p.on_navdata(&navdata_with(1 << 10, 2, 0), 0.0);
    p.tick(0.0);
    assert_eq!(p.phase(), FlightPhase::TakingOff);
    p.on_navdata(&navdata_with(1 << 10 | 1, 4, 800), 0.03);
    p.tick(0.03);
    assert_eq!(p.phase(), FlightPhase::Flying);
    p
}

fn result(arrival: f64, decision: Decision) -> FrontResult {
    FrontResult {
        arrival,
        captured: arrival,
        frame: 0,
        concealed: false,
        decision,
        near_floor: 1.0,
        region: 0.3,
        // Floor everywhere: the scan is open to its largest range.
        profile: FloorProfile::of_region(&[255; 64 * 36], 64, 36),
    }
}

#[test]
fn the_pilot_never_moves_forward_on_a_stale_frame() {
    for planner in [PlannerKind::Columns, PlannerKind::Vfh] {
        never_forward_on_a_stale_frame(planner);
    }
}

fn never_forward_on_a_stale_frame(planner: PlannerKind) {
    let mut p = airborne_pilot_with(planner);
    // No result yet: hover.
    let (c, r) = p.tick(0.06);
    assert!(!is_forward(pcmd_of(&c)) && r.reason == Some("stale"));
    p.on_result(result(0.05, Decision::Column(1)));
    let mut t = 0.09;
    let mut last_forward = 0.0;
    while t < 1.0 {
        p.on_navdata(&navdata_with(1 << 10 | 1, 3, 800), t);
        let (c, r) = p.tick(t);
        if is_forward(pcmd_of(&c)) {
            assert!(r.frame_age.unwrap() <= 0.3 + 1e-9);
            last_forward = t;
        }
        t += 0.03;
    }
    // Forward until the frame is 300 ms old, hover within one tick after.
    assert!(
        last_forward > 0.3 && last_forward <= 0.35 + 1e-9,
        "{planner:?}: {last_forward}"
    );
    // An older frame's result arriving late changes nothing.
    p.on_result(result(0.01, Decision::Column(1)));
    assert!(!is_forward(pcmd_of(&p.tick(1.0).0)));
}

#[test]
fn the_pilot_never_moves_forward_or_sideways_on_a_concealed_frame() {
    for planner in [PlannerKind::Columns, PlannerKind::Vfh] {
        let mut p = airborne_pilot_with(planner);
        p.on_result(result(0.05, Decision::Column(1)));
        p.on_navdata(&navdata_with(1 << 10 | 1, 3, 800), 0.06);
        let (c, _) = p.tick(0.06);
        assert!(
            is_forward(pcmd_of(&c)),
            "{planner:?}: an intact frame flies ahead"
        );
        // The next frames are concealed (a loss in the stream): the free
        // way ahead they show is a guess.
        let mut t = 0.09;
        while t < 0.3 {
            p.on_result(FrontResult {
                concealed: true,
                ..result(t - 0.01, Decision::Column(1))
            });
            p.on_navdata(&navdata_with(1 << 10 | 1, 3, 800), t);
            let (c, r) = p.tick(t);
            let AtCommand::Pcmd { roll, pitch, .. } = *pcmd_of(&c) else {
                unreachable!()
            };
            assert!(
                pitch >= 0.0 && roll == 0.0,
                "{planner:?}: {:?}",
                pcmd_of(&c)
            );
            assert!(matches!(
                r.reason,
                Some("concealed frame") | Some("braking")
            ));
            t += 0.03;
        }
        assert!(p.stats().concealed_ticks > 0);
        // An intact frame again: ahead.
        p.on_result(result(0.31, Decision::Column(1)));
        p.on_navdata(&navdata_with(1 << 10 | 1, 3, 800), 0.32);
        assert!(is_forward(pcmd_of(&p.tick(0.32).0)), "{planner:?}");
    }
}

#[test]
fn a_newest_stop_outvotes_older_frames_and_the_watchdog_is_answered() {
    let mut p = airborne_pilot();
    for k in 0..4 {
        p.on_result(result(0.05 + 0.01 * k as f64, Decision::Column(1)));
    }
    p.on_result(result(0.1, Decision::Stop));
    let (c, r) = p.tick(0.12);
    assert_eq!(r.decision, Some(Decision::Stop));
    assert!(!is_forward(pcmd_of(&c)));
    p.on_navdata(&navdata_with(1 << 10 | 1 | 1 << 30, 4, 800), 0.13);
    let (c, _) = p.tick(0.15);
    assert_eq!(c[0], AtCommand::Comwdg);
}

#[test]
fn the_pilot_lands_when_navdata_stops() {
    let mut p = airborne_pilot();
    p.on_result(result(0.05, Decision::Column(1)));
    let (c, _) = p.tick(1.6);
    assert_eq!(p.phase(), FlightPhase::Landing);
    assert!(c.contains(&AtCommand::Ref {
        takeoff: false,
        emergency: false
    }));
}

#[test]
fn a_refresh_switches_samples_and_switches_back() {
    let mut params = PilotParams::default();
    params.refresh.frames = 2;
    let mut p = Pilot::new(params, 3, true);
    p.on_navdata(&navdata_with(1 << 10, 2, 0), 0.0);
    p.tick(0.0);
    p.on_navdata(&navdata_with(1 << 10 | 1, 4, 800), 0.03);
    let (c, _) = p.tick(0.03);
    assert!(c.contains(&AtCommand::Config {
        key: "video:video_channel".into(),
        value: "1".into()
    }));
    // Frames before the settle time are dropped, even IDRs; then the first IDR is the bottom camera's.
    assert_eq!(p.classify(true, 1.0), FrameUse::Discard);
    assert_eq!(p.classify(false, 1.6), FrameUse::Discard);
    assert_eq!(p.classify(true, 1.7), FrameUse::Bottom);
    p.on_bottom_used();
    assert_eq!(p.classify(false, 1.76), FrameUse::Bottom);
    p.on_bottom_used();
    p.on_navdata(&navdata_with(1 << 10 | 1, 4, 800), 1.79);
    let (c, r) = p.tick(1.8);
    assert!(c.contains(&AtCommand::Config {
        key: "video:video_channel".into(),
        value: "0".into()
    }));
    assert!(!is_forward(pcmd_of(&c)) && r.reason.is_some());
    assert_eq!(p.classify(true, 2.5), FrameUse::Discard);
    assert_eq!(p.classify(true, 3.4), FrameUse::Front);
    assert_eq!(p.phase(), FlightPhase::Flying);
    assert_eq!(p.stats().refreshes, 1);
}

/// A vfh pilot that needs the bottom camera, flying with a refresh due
/// every second (none at take-off).
fn pilot_due_for_refresh() -> Pilot {
    let mut params = PilotParams::default();
    params.refresh.at_takeoff = false;
    params.refresh.every = 1.0;
    let mut p = Pilot::new(params, 3, true);
    p.on_navdata(&navdata_with(1 << 10, 2, 0), 0.0);
    p.tick(0.0);
    p.on_navdata(&navdata_with(1 << 10 | 1, 4, 800), 0.03);
    p.tick(0.03);
    assert_eq!(p.phase(), FlightPhase::Flying);
    p
}

fn moving(speed_mm_s: f32) -> Navdata {
    let mut n = navdata_with(1 << 10 | 1, 3, 800);
    let mut demo = n.demo().unwrap().unwrap();
    demo.velocity = [speed_mm_s, 0.0, 0.0];
    n.options = vec![demo.to_option()];
    n
}

fn switches_to_bottom(c: &[AtCommand]) -> bool {
    c.contains(&AtCommand::Config {
        key: "video:video_channel".into(),
        value: "1".into(),
    })
}

#[test]
fn a_due_refresh_brakes_to_a_stop_before_it_blinds_the_drone() {
    let mut p = pilot_due_for_refresh();
    p.on_result(result(1.1, Decision::Column(1)));
    p.on_navdata(&moving(400.0), 1.15);
    p.tick(1.15);
    let (c, r) = p.tick(1.2);
    assert!(!switches_to_bottom(&c), "not at 0.4 m/s");
    assert_eq!(r.reason, Some("braking to refresh"));
    assert!(!is_forward(pcmd_of(&c)));
    p.on_navdata(&moving(50.0), 1.5);
    let (c, _) = p.tick(1.5);
    assert!(switches_to_bottom(&c), "still: switch");
    // A velocity that never reads still (a biased optical flow) brakes 2 s at most.
    let mut p = pilot_due_for_refresh();
    p.on_result(result(1.05, Decision::Column(1)));
    let mut t = 1.1;
    let mut switched_at = None;
    while t < 4.0 && switched_at.is_none() {
        p.on_navdata(&moving(300.0), t);
        if switches_to_bottom(&p.tick(t).0) {
            switched_at = Some(t);
        }
        t += 0.03;
    }
    let at = switched_at.expect("the refresh happens");
    assert!((3.0..3.3).contains(&at), "after 2 s of braking: {at}");
}

#[test]
fn a_due_refresh_waits_for_clearance_ahead_at_most_its_bound() {
    let mut p = pilot_due_for_refresh();
    // Nothing of the mask is floor: an obstacle fills the near view.
    let walled = FrontResult {
        profile: FloorProfile::of_region(&[0; 64 * 36], 64, 36),
        near_floor: 0.0,
        ..result(0.0, Decision::Stop)
    };
    let mut t = 1.1;
    while t < 1.1 + 7.9 {
        p.on_result(FrontResult {
            arrival: t - 0.02,
            captured: t - 0.02,
            ..walled
        });
        p.on_navdata(&moving(0.0), t);
        let (c, r) = p.tick(t);
        assert!(
            !switches_to_bottom(&c),
            "at {t:.2} s, next to the obstacle ({:?})",
            r.reason
        );
        assert_ne!(r.reason, Some("braking to refresh"));
        t += 0.03;
    }
    let mut switched = false;
    while t < 1.1 + 8.3 {
        p.on_navdata(&moving(0.0), t);
        switched |= switches_to_bottom(&p.tick(t).0);
        t += 0.03;
    }
    assert!(switched, "after 8 s of waiting it refreshes anyway");
}

fn short_spec(seconds: f64) -> FlightSpec {
    let room = demo_room();
    FlightSpec {
        start: start_pose(&room).unwrap(),
        room,
        seed: 7,
        seconds,
        size: (160, 90),
        engine_latency: EngineLatency::Fixed(0.066),
        link: LinkModel::wifi(),
        pilot: PilotParams::default(),
    }
}

fn lockstep(spec: &FlightSpec, method: &str) -> FlightLog {
    let engine = Engine::open(&BackendChoice::Reference, Params::default()).unwrap();
    let eyes = Eyes::Engine(engine, Method::parse(method).unwrap());
    fly(spec, eyes, |_, _| {}).unwrap()
}

#[test]
fn a_lockstep_flight_is_deterministic_and_safe() {
    let spec = short_spec(12.0);
    let a = lockstep(&spec, "hsv-outlier");
    let b = lockstep(&spec, "hsv-outlier");
    assert_eq!(a.samples, b.samples, "same spec, same trajectory");
    assert_eq!(a.commands, b.commands);
    let s = &a.summary;
    assert!(s.refreshes >= 1, "the reference was refreshed at take-off");
    assert!(s.processed > 20, "{s:?}");
    assert_eq!(s.stale_forward, 0);
    assert!(s.flight_time > 8.0);
    assert!(s.steered_ticks > 0, "{s:?}");
    assert_eq!(
        a.samples.last().unwrap().position[2],
        0.0,
        "landed at the end"
    );
}

/// A real-time flight in the demo room: 160x90, the given faults.
pub fn demo_spec(faults: Faults, seconds: f64) -> DemoSpec {
    let room = demo_room();
    DemoSpec {
        start: start_pose(&room).unwrap(),
        room,
        seed: 3,
        seconds,
        size: (160, 90),
        pilot: PilotParams::default(),
        faults,
        ports: Ports::from_base(0),
    }
}

fn live(faults: Faults, seconds: f64) -> (FlightLog, groundseg::station::net::LiveReport) {
    let spec = demo_spec(faults, seconds);
    demo(
        &spec,
        cpu("ulrich"),
        Arc::new(AtomicBool::new(false)),
        &mut Quiet,
    )
    .unwrap()
}

#[test]
fn a_live_flight_over_loopback_steers_and_lands() {
    let (log, report) = live(Faults::default(), 8.0);
    assert!(report.processed > 30, "{:?}", log.summary);
    assert!(log.summary.steered_ticks > 0);
    assert_eq!(log.summary.stale_forward, 0);
    assert!(log.summary.latency_p50.is_some());
    assert_eq!(log.samples.last().unwrap().position[2], 0.0, "landed");
}

#[test]
fn lost_reordered_and_duplicated_datagrams_do_not_stop_the_flight() {
    let faults = Faults {
        drop: 0.2,
        duplicate: 0.2,
        reorder: 0.2,
        seed: 5,
        ..Faults::default()
    };
    let (log, report) = live(faults, 8.0);
    assert!(
        report.link.navdata_dropped > 0,
        "duplicates and late packets were dropped"
    );
    assert!(log.summary.steered_ticks > 0, "{:?}", log.summary);
    assert_eq!(log.summary.stale_forward, 0);
    assert_eq!(log.samples.last().unwrap().position[2], 0.0, "landed");
}

#[test]
fn a_video_cut_and_a_corrupt_frame_are_survived() {
    let faults = Faults {
        cut_video_at: Some(4.0),
        corrupt_frame: Some(40),
        ..Faults::default()
    };
    let (log, report) = live(faults, 9.0);
    assert!(
        report.video_connections >= 2,
        "reconnected: {}",
        report.video_connections
    );
    assert!(report.link.video_errors > 0 || report.link.pictures > 0);
    let after = log
        .commands
        .iter()
        .filter(|c| c.time > 6.0 && c.decision.is_some())
        .count();
    assert!(after > 0, "steering resumed after the cut");
    assert_eq!(log.summary.stale_forward, 0);
}

#[test]
fn a_video_stall_hovers_the_drone_within_the_bound() {
    let stall = (4.0, 1.0);
    let room = demo_room();
    let mut config = EmulatorConfig::new(room.clone(), 3, start_pose(&room).unwrap());
    config.size = (160, 90);
    let faults = Faults {
        stall: Some(stall),
        ..Faults::default()
    };
    let localhost = IpAddr::V4(Ipv4Addr::LOCALHOST);
    let server = Server::start(config, localhost, Ports::from_base(0), faults).unwrap();
    let link = groundseg::station::net::LinkConfig::new(localhost, server.ports);
    groundseg::station::net::fly(
        &link,
        PilotParams::default(),
        cpu("ulrich"),
        Some(8.0),
        Arc::new(AtomicBool::new(false)),
        &mut Quiet,
    )
    .unwrap();
    let finished = server.stop().unwrap();
    let log = finished.emulator.log();
    // The last frame before the stall left at 4.0 s; 300 ms of freshness
    // and 50 ms for the hover to be sent and received.
    let during: Vec<_> = received_between(log, stall.0 + 0.35, stall.0 + stall.1)
        .filter(|r| r.obeyed && r.forward())
        .collect();
    assert!(
        during.is_empty(),
        "forward commands during the stall: {during:?}"
    );
    let before = received_between(log, 2.0, stall.0)
        .filter(|r| r.forward())
        .count();
    assert!(before > 0, "it flew forward before the stall");
}

#[test]
fn node_ar_drone_flies_the_emulator() {
    if crate::drone::package().is_none() {
        return;
    }
    let room = demo_room();
    let mut config = EmulatorConfig::new(room.clone(), 3, start_pose(&room).unwrap());
    config.size = (160, 90);
    let localhost = IpAddr::V4(Ipv4Addr::LOCALHOST);
    let server = Server::start(config, localhost, Ports::from_base(0), Faults::default()).unwrap();
    let p = server.ports;
    let out = crate::drone::node(
        "fly.js",
        &[
            &p.navdata.to_string(),
            &p.video.to_string(),
            &p.at.to_string(),
        ],
    )
    .unwrap();
    let finished = server.stop().unwrap();
    let seen: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The client decoded our navdata (demo option, states) and our video.
    assert!(seen["demo"].as_u64().unwrap() > 20, "{seen}");
    let states: Vec<&str> = seen["states"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v.as_str())
        .collect();
    for s in [
        "CTRL_LANDED",
        "CTRL_TRANS_TAKEOFF",
        "CTRL_HOVERING",
        "CTRL_TRANS_LANDING",
    ] {
        assert!(states.contains(&s), "{s} not in {states:?}");
    }
    assert!(seen["altitudeMax"].as_f64().unwrap() > 0.7, "{seen}");
    assert!(seen["paveFrames"].as_u64().unwrap() > 20, "{seen}");
    // The emulator received and obeyed the client's commands.
    let log = finished.emulator.log();
    let obeyed = |f: &dyn Fn(&AtCommand) -> bool| log.iter().any(|r| r.obeyed && f(&r.command));
    assert!(obeyed(&|c| matches!(
        c,
        AtCommand::Ref { takeoff: true, .. }
    )));
    assert!(obeyed(&|c| matches!(
        c,
        AtCommand::Ref { takeoff: false, .. }
    )));
    assert!(
        log.iter().any(|r| r.obeyed && r.forward()),
        "front(0.3) arrived as a forward PCMD"
    );
    assert!(finished
        .emulator
        .configs()
        .contains(&("video:video_channel".into(), "1".into())));
    assert!(finished
        .emulator
        .configs()
        .contains(&("general:navdata_demo".into(), "TRUE".into())));
    assert_eq!(finished.emulator.camera(), Camera::Bottom);
    assert_eq!(finished.emulator.quad().phase, Phase::Landed);
}

#[test]
fn a_recorded_flight_replays_to_the_same_bytes() {
    use groundseg::station::record::{read, replay, Header, Recorder};
    let dir = std::env::temp_dir().join(format!("groundseg-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("flight.rec");
    let spec = demo_spec(Faults::default(), 9.0);
    let method = groundseg::Method::parse("hsv-outlier").unwrap();
    let header = Header::new(method, Default::default(), PilotParams::default());
    let mut rec = Recorder::create(&path, &header).unwrap();
    demo(
        &spec,
        cpu("hsv-outlier"),
        Arc::new(AtomicBool::new(false)),
        &mut rec,
    )
    .unwrap();
    rec.finish().unwrap();
    let (header, records) = read(&path).unwrap();
    assert_eq!(header.method, "hsv-outlier");
    let report = replay(&records, PilotParams::default(), cpu("hsv-outlier")).unwrap();
    assert!(report.identical(), "{report:?}");
    assert!(
        report.ticks > 250 && report.at_datagrams >= report.ticks,
        "{report:?}"
    );
    assert!(report.results > 10, "{report:?}");
    // Another method flies differently: the replay says where.
    let other = replay(&records, PilotParams::default(), cpu("edges-outlier")).unwrap();
    assert!(!other.identical() && other.first_difference.is_some());
    // A cut recording is refused, naming the file.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
    let e = read(&path).unwrap_err().to_string();
    assert!(e.contains("flight.rec") && e.contains("cut short"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stream_sizes_outside_the_bounds_are_refused_before_any_work() {
    let room = demo_room();
    for size in [(0, 0), (2, 2), (161, 90), (99_999, 99_999), (1282, 720)] {
        let mut config = EmulatorConfig::new(room.clone(), 1, start_pose(&room).unwrap());
        config.size = size;
        let e = Emulator::new(config).err().expect("refused").to_string();
        assert!(
            e.contains("stream size") || e.contains("even sides"),
            "{size:?}: {e}"
        );
    }
}

/// A flight in the demo room (a box, a column, a table and a plant in the
/// way north) on the renderer's own labels, with `planner`.
fn oracle_flight(planner: PlannerKind, seconds: f64) -> FlightLog {
    let mut spec = short_spec(seconds);
    spec.pilot.planner = planner;
    fly(&spec, Eyes::Truth(Default::default()), |_, _| {}).unwrap()
}

#[test]
fn the_vfh_planner_flies_the_demo_room_further_and_faster_than_the_columns_rule() {
    let vfh = oracle_flight(PlannerKind::Vfh, 40.0).summary;
    let columns = oracle_flight(PlannerKind::Columns, 40.0).summary;
    println!(
        "vfh {:.1} m, {} collisions; columns {:.1} m, {} collisions",
        vfh.distance, vfh.collisions, columns.distance, columns.collisions
    );
    assert_eq!(vfh.stale_forward, 0);
    assert_eq!(vfh.collisions, 0, "{vfh:?}");
    assert!(vfh.distance > 10.0, "{vfh:?}");
    let per = |s: &groundseg::flight::log::Summary| s.distance / (s.collisions.max(1) as f64);
    assert!(per(&vfh) > per(&columns) && vfh.distance > columns.distance);
}

/// Whether Python has Foxglove's mcap reader; under CI=true its absence fails.
fn mcap_reader() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import mcap.reader"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        let msg = "Python's mcap package (Foxglove's reader) is missing: pip install mcap";
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("{msg}");
        }
        println!("SKIPPED: {msg}");
        eprintln!("SKIPPED: {msg}");
    }
    ok
}

#[test]
fn an_mcap_recording_reads_in_the_official_mcap_reader() {
    if !mcap_reader() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("groundseg-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("flight.mcap");
    let mut writer = McapRecorder::create(&path).unwrap();
    let spec = demo_spec(Faults::default(), 6.0);
    let stop = Arc::new(AtomicBool::new(false));
    let (log, _) = demo(&spec, cpu("ulrich"), stop, &mut writer).unwrap();
    writer.finish().unwrap();
    let out = Command::new("python3")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/mcap-check.py"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    println!("{report}");
    let count = |k: &str| report["counts"][k].as_u64().unwrap_or(0);
    assert!(report["library"].as_str().unwrap().starts_with("groundseg"));
    assert_eq!(report["problems"], serde_json::json!([]));
    assert!(count("/camera foxglove.CompressedImage") >= 10, "{report}");
    assert!(count("/scan foxglove.LaserScan") >= 10, "{report}");
    assert!(
        count("/pose foxglove.PoseInFrame") as f64 >= log.summary.flight_time * 20.0,
        "{report}"
    );
    assert!(count("/map foxglove.CompressedImage") >= 3, "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}
