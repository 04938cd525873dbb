//! The reliability issue's defects, each as a test that failed before its
//! fix: non-finite values at the protocol's edges, a station that never
//! abandons a flying drone, exit verdicts that tell the truth, freshness
//! by capture time, and memory bounded by design.

use crate::flight::demo_room;
use groundseg::drone::at::{AtCommand, AtSender};
use groundseg::drone::navdata::{Demo, DroneState, Navdata};
use groundseg::drone::pave;
use groundseg::drone::Ports;
use groundseg::emulator::{Emulator, EmulatorConfig, Phase, LOG_KEPT};
use groundseg::flight::start_pose;
use groundseg::station::net::{fly, verdict, LinkConfig, LiveReport, Quiet};
use groundseg::station::vision::Vision;
use groundseg::station::{
    FlightPhase, LandingCause, LinkStats, Pilot, PilotParams, PilotStats, PlannerKind, Station,
};
use groundseg::{BackendChoice, Engine, Method, Params};
use std::net::{IpAddr, Ipv4Addr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// A navdata datagram: demo mode (bit 10) plus `bits`, the major control
/// state, altitude in mm and the forward velocity in mm/s.
fn datagram(sequence: u32, bits: u32, major: u32, altitude: i32, vx: f32) -> Vec<u8> {
    let demo = Demo {
        ctrl_state: major << 16,
        battery: 80,
        altitude,
        velocity: [vx, 0.0, 0.0],
        ..Default::default()
    };
    Navdata {
        state: DroneState(1 << 10 | bits),
        sequence,
        vision_flag: 0,
        options: vec![demo.to_option()],
    }
    .encode()
}

/// A station (columns planner, no bottom reference) brought to the flying
/// phase by navdata datagrams 1 and 2.
fn flying_station() -> Station {
    let params = PilotParams {
        planner: PlannerKind::Columns,
        ..Default::default()
    };
    let mut s = Station::new(Pilot::new(params, 3, false)).unwrap();
    s.on_navdata(&datagram(1, 0, 2, 0, 0.0), 0.0);
    s.tick(0.0).unwrap();
    s.on_navdata(&datagram(2, 1, 4, 800, 0.0), 0.03);
    s.tick(0.03).unwrap();
    assert_eq!(s.pilot().phase(), FlightPhase::Flying);
    s
}

/// Every AT*PCMD of a tick's datagrams, decoded again.
fn pcmds(datagrams: &[Vec<u8>]) -> Vec<AtCommand> {
    datagrams
        .iter()
        .flat_map(|d| groundseg::drone::at::decode(d).commands)
        .map(|(_, c)| c)
        .filter(|c| matches!(c, AtCommand::Pcmd { .. }))
        .collect()
}

#[test]
fn a_nan_in_navdata_is_dropped_and_the_flight_goes_on() {
    let mut s = flying_station();
    let before = s.pilot().motion();
    for (k, vx) in [f32::NAN, f32::INFINITY, 1e9].into_iter().enumerate() {
        s.on_navdata(&datagram(3 + k as u32, 1, 3, 800, vx), 0.06);
    }
    assert_eq!(s.stats().navdata_dropped, 3, "each bad packet is counted");
    assert_eq!(s.pilot().motion(), before, "the last good state is held");
    // The tick that once ended the process ("roll = NaN") sends a hover.
    let (datagrams, record) = s.tick(0.09).expect("a tick never fails in flight");
    assert_eq!(pcmds(&datagrams).len(), 1);
    assert_eq!(record.phase, "flying");
    // Bad navdata for link_timeout is silence: the drone is landed.
    let mut t = 0.09;
    let mut seq = 10;
    while t < 2.0 {
        s.on_navdata(&datagram(seq, 1, 3, 800, f32::NAN), t);
        s.tick(t).unwrap();
        seq += 1;
        t += 0.03;
    }
    assert_eq!(s.pilot().phase(), FlightPhase::Landing);
    assert_eq!(s.pilot().stats().landing, Some(LandingCause::LinkLost));
}

#[test]
fn an_emulator_refuses_nan_stick_values() {
    let room = demo_room();
    let config = EmulatorConfig::new(room.clone(), 3, start_pose(&room).unwrap());
    let mut e = Emulator::new(config).unwrap();
    let mut sender = AtSender::new();
    let take_off = [AtCommand::Ref {
        takeoff: true,
        emergency: false,
    }];
    for _ in 0..150 {
        for g in sender.datagrams(&take_off).unwrap() {
            e.receive(&g);
        }
        e.tick().unwrap();
    }
    assert_eq!(e.quad().phase, Phase::Flying);
    let heading = e.quad().yaw_deg;
    // Quiet and signalling NaN bit patterns as a client could send them.
    for (k, bits) in [2143289344i64, 2147483647, -4194304].iter().enumerate() {
        let text = format!("AT*PCMD={},1,0,0,0,{bits}\r", 1000 + k);
        e.receive(text.as_bytes());
        e.tick().unwrap();
    }
    assert!(e.quad().yaw_deg.is_finite(), "heading {}", e.quad().yaw_deg);
    assert!((e.quad().yaw_deg - heading).abs() < 1.0);
    assert!(e.quad().collisions.is_empty(), "no false collision");
    assert_eq!(
        e.counts().received,
        150,
        "the NaN commands were never decoded"
    );
}

#[test]
fn the_emulators_command_log_is_bounded() {
    let room = demo_room();
    let config = EmulatorConfig::new(room.clone(), 3, start_pose(&room).unwrap());
    let mut e = Emulator::new(config).unwrap();
    // A datagram of 1024 bytes holds about 60 COMWDG commands.
    let mut seq = 1u32;
    let mut sent = 0u64;
    while sent < 10 * LOG_KEPT as u64 {
        let mut d = String::new();
        while d.len() < 1000 {
            seq += 1;
            d.push_str(&format!("AT*COMWDG={seq}\r"));
            sent += 1;
        }
        e.receive(d.as_bytes());
    }
    assert_eq!(e.counts().received, sent);
    assert!(e.log().len() <= 2 * LOG_KEPT, "{} kept", e.log().len());
    assert!(e.log().len() >= LOG_KEPT);
    assert_eq!(e.log().last().unwrap().sequence, seq, "the newest are kept");
}

#[test]
fn the_emergency_bit_ends_the_flight_on_the_ground() {
    let mut s = flying_station();
    s.on_navdata(&datagram(3, 1 | 1 << 31, 3, 800, 0.0), 0.06);
    let (datagrams, _) = s.tick(0.06).unwrap();
    assert_eq!(s.pilot().phase(), FlightPhase::Landed);
    assert_eq!(s.pilot().stats().landing, Some(LandingCause::Emergency));
    let refs: Vec<AtCommand> = datagrams
        .iter()
        .flat_map(|d| groundseg::drone::at::decode(d).commands)
        .map(|(_, c)| c)
        .filter(|c| matches!(c, AtCommand::Ref { .. }))
        .collect();
    assert!(refs
        .iter()
        .all(|c| matches!(c, AtCommand::Ref { takeoff: false, .. })));
}

fn report(processed: u64, landing: Option<LandingCause>) -> LiveReport {
    LiveReport {
        commands: Vec::new(),
        pilot: PilotStats {
            landing,
            ..Default::default()
        },
        link: LinkStats::default(),
        processed,
        dropped: 0,
        video_connections: 0,
        engine_ms: Vec::new(),
    }
}

#[test]
fn a_flight_that_segmented_nothing_or_came_down_unplanned_is_an_error() {
    assert!(verdict(&report(120, Some(LandingCause::Asked)), 1.5).is_ok());
    let none = verdict(&report(0, Some(LandingCause::Asked)), 1.5).unwrap_err();
    assert!(none.to_string().contains("no front frame"), "{none}");
    let lost = verdict(&report(120, Some(LandingCause::LinkLost)), 1.5).unwrap_err();
    assert!(lost.to_string().contains("link loss"), "{lost}");
    let cut = verdict(&report(120, Some(LandingCause::Emergency)), 1.5).unwrap_err();
    assert!(cut.to_string().contains("emergency"), "{cut}");
}

#[test]
fn garbage_on_the_navdata_port_is_silence() {
    // A "drone" that answers every datagram with invalid navdata: wrong
    // magic, truncated, option sizes 0 and 65535.
    let drone = UdpSocket::bind("127.0.0.1:0").unwrap();
    drone
        .set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    let port = drone.local_addr().unwrap().port();
    let stop = Arc::new(AtomicBool::new(false));
    let stopped = stop.clone();
    let good = datagram(1, 0, 2, 0, 0.0);
    let mut wrong_magic = good.clone();
    wrong_magic[0] ^= 0xff;
    let mut size0 = good.clone();
    size0[18..20].copy_from_slice(&0u16.to_le_bytes());
    let mut size_max = good.clone();
    size_max[18..20].copy_from_slice(&u16::MAX.to_le_bytes());
    let bad = [wrong_magic, good[..20].to_vec(), size0, size_max];
    let peer = std::thread::spawn(move || {
        let mut buf = [0u8; 2048];
        let mut client = None;
        let mut k = 0;
        while !stopped.load(Ordering::SeqCst) {
            if let Ok((_, from)) = drone.recv_from(&mut buf) {
                client = Some(from);
            }
            if let Some(c) = client {
                let _ = drone.send_to(&bad[k % bad.len()], c);
                k += 1;
            }
        }
        k
    });
    let localhost = IpAddr::V4(Ipv4Addr::LOCALHOST);
    let mut link = LinkConfig::new(
        localhost,
        Ports {
            navdata: port,
            video: free_tcp_port(),
            at: port,
        },
    );
    link.connect_timeout = 1.0;
    let engine = Engine::open(&BackendChoice::Reference, Params::default()).unwrap();
    let vision = Vision::new(engine, Method::parse("ulrich").unwrap());
    let out = fly(
        &link,
        PilotParams::default(),
        vision,
        Some(5.0),
        Arc::new(AtomicBool::new(false)),
        &mut Quiet,
    );
    stop.store(true, Ordering::SeqCst);
    let sent = peer.join().unwrap();
    assert!(sent > 10, "the peer sent {sent} bad datagrams");
    let e = out.expect_err("no valid navdata is a failed flight");
    assert!(e.to_string().contains("no navdata"), "{e}");
}

/// A localhost TCP port with nothing listening on it.
fn free_tcp_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// A station on the ground and the first `n` video frames of the
/// emulator in the demo room (160x90).
fn station_and_frames(n: usize) -> (Station, Vec<groundseg::emulator::SentFrame>) {
    let room = demo_room();
    let mut config = EmulatorConfig::new(room.clone(), 3, start_pose(&room).unwrap());
    config.size = (160, 90);
    let mut e = Emulator::new(config).unwrap();
    let station = Station::new(Pilot::new(PilotParams::default(), 3, false)).unwrap();
    let mut frames = Vec::new();
    while frames.len() < n {
        if let Some(v) = e.tick().unwrap().video {
            frames.push(v);
        }
    }
    (station, frames)
}

#[test]
fn a_frame_dripped_slowly_is_aged_from_its_capture() {
    let (mut station, frames) = station_and_frames(10);
    // The station's clock is 100 s behind the drone's; frames arrive 50 ms
    // after capture, the last one dripped over 2.7 s.
    let on_station = |t: f64| t - 100.0 + 0.05;
    let mut last = None;
    for f in &frames[..9] {
        let bytes = pave::encode(&f.pave.header, &f.pave.payload);
        for job in station.on_video(&bytes, on_station(f.time)) {
            last = Some(job);
        }
    }
    let Some(groundseg::station::Job::Front { stamp, .. }) = last else {
        panic!("the first frames are front frames");
    };
    assert!(
        (stamp.arrival - stamp.captured).abs() < 1e-6,
        "the fastest is the reference"
    );
    let f = &frames[9];
    let bytes = pave::encode(&f.pave.header, &f.pave.payload);
    let chunks: Vec<&[u8]> = bytes.chunks(bytes.len().div_ceil(27)).collect();
    let mut jobs = Vec::new();
    for (k, c) in chunks.iter().enumerate() {
        jobs.extend(station.on_video(c, on_station(f.time) + 0.1 * k as f64));
    }
    let [groundseg::station::Job::Front { stamp, .. }] = jobs.as_slice() else {
        panic!("one front frame at its last byte: {}", jobs.len());
    };
    let age = stamp.arrival - stamp.captured;
    assert!(age > 2.5, "aged {age} s from capture");
    assert!(age > PilotParams::default().fresh, "stale on arrival");
}

#[test]
fn a_lost_frame_marks_the_station_s_frames_concealed_until_the_next_idr() {
    let (mut station, frames) = station_and_frames(40);
    let idrs: Vec<usize> = frames
        .iter()
        .enumerate()
        .filter(|(_, f)| f.pave.header.frame_type == pave::FrameType::Idr)
        .map(|(k, _)| k)
        .collect();
    assert!(idrs.len() >= 2, "IDRs at {idrs:?}");
    let lost = idrs[0] + 3;
    let mut marks = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        if k == lost {
            continue;
        }
        let bytes = pave::encode(&f.pave.header, &f.pave.payload);
        for job in station.on_video(&bytes, f.time) {
            if let groundseg::station::Job::Front { stamp, .. } = job {
                marks.push((k, stamp.concealed));
            }
        }
    }
    let next_idr = idrs[1];
    for &(k, concealed) in &marks {
        assert_eq!(
            concealed,
            k > lost && k < next_idr,
            "frame {k} (lost {lost}, IDR {next_idr})"
        );
    }
    assert!(
        marks.iter().any(|m| m.1),
        "the frames after the loss reach the engine, marked"
    );
    assert_eq!(station.stats().concealed as usize, next_idr - lost - 1);
}

#[test]
fn a_front_frame_carries_the_attitude_navdata_gave_last() {
    let (mut station, frames) = station_and_frames(4);
    let first = |station: &mut Station, f: &groundseg::emulator::SentFrame| {
        let bytes = pave::encode(&f.pave.header, &f.pave.payload);
        station
            .on_video(&bytes, f.time)
            .into_iter()
            .find_map(|j| match j {
                groundseg::station::Job::Front { frame, .. } => Some(frame),
                _ => None,
            })
    };
    let before = first(&mut station, &frames[0]).expect("a front frame");
    assert_eq!(before.attitude, None, "no navdata yet: no attitude");
    // Nose down 8 degrees, right side down 3 (navdata's millidegrees).
    let demo = Demo {
        ctrl_state: 4 << 16,
        battery: 80,
        altitude: 800,
        theta: -8000.0,
        phi: 3000.0,
        ..Default::default()
    };
    let packet = Navdata {
        state: DroneState(1 << 10 | 1),
        sequence: 1,
        vision_flag: 0,
        options: vec![demo.to_option()],
    };
    station.on_navdata(&packet.encode(), frames[1].time);
    let after = first(&mut station, &frames[1]).expect("a front frame");
    let a = after.attitude.expect("navdata's attitude");
    assert!((a.pitch - (-8f64).to_radians()).abs() < 1e-9, "{a:?}");
    assert!((a.roll - 3f64.to_radians()).abs() < 1e-9, "{a:?}");
}
