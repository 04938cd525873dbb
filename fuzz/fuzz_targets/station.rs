//! The whole station driven by arbitrary events: navdata datagrams (raw
//! bytes, or well-formed packets whose fields are anything, NaN included),
//! video bytes, engine results of any age, and ticks at arbitrary times.
//! Invariants: no panic; a tick never fails (the live loop's only way out
//! of the air is a landing, and a failing tick once ended the process);
//! every AT*PCMD sent is finite and in -1..=1; never forward on a frame
//! older than the pilot's `fresh` bound, nor on a concealed one.
#![no_main]
use groundseg::avoid::FloorProfile;
use groundseg::drone::at::{decode, AtCommand};
use groundseg::drone::navdata::{Demo, DroneState, Navdata};
use groundseg::nav::Decision;
use groundseg::station::{FrontResult, Pilot, PilotParams, PlannerKind, Station};
use libfuzzer_sys::fuzz_target;

/// Reads the fuzzer's bytes as a stream of small values.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> Option<u8> {
        let (&b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(b)
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes([self.u8()?, self.u8()?, self.u8()?, self.u8()?]))
    }
    fn f32(&mut self) -> Option<f32> {
        self.u32().map(f32::from_bits)
    }
    fn take(&mut self, n: usize) -> &[u8] {
        let n = n.min(self.0.len());
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        head
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let Some(first) = b.u8() else { return };
    let params = PilotParams {
        planner: if first & 1 == 0 { PlannerKind::Vfh } else { PlannerKind::Columns },
        ..Default::default()
    };
    let fresh = params.fresh;
    let needs_bottom = first & 2 != 0;
    let Ok(mut station) = Station::new(Pilot::new(params, 3, needs_bottom)) else { return };
    let mut now = 0.0f64;
    let mut sequence = 0u32;
    // Whether the newest result the pilot took came from a concealed frame.
    let mut concealed_newest = false;
    while let Some(op) = b.u8() {
        match op % 6 {
            0 => {
                // A raw datagram.
                let n = b.u8().unwrap_or(0) as usize;
                let d = b.take(n).to_vec();
                station.on_navdata(&d, now);
            }
            1 => {
                // A well-formed packet with fields of any value.
                let state = b.u32().unwrap_or(0) | 1 << 10;
                let major = b.u8().unwrap_or(0) as u32 % 10;
                let demo = Demo {
                    ctrl_state: major << 16,
                    battery: 50,
                    theta: b.f32().unwrap_or(0.0),
                    phi: b.f32().unwrap_or(0.0),
                    psi: b.f32().unwrap_or(0.0),
                    altitude: b.u32().unwrap_or(800) as i32,
                    velocity: [b.f32().unwrap_or(0.0), b.f32().unwrap_or(0.0), 0.0],
                    ..Default::default()
                };
                sequence = sequence.wrapping_add(1 + b.u8().unwrap_or(0) as u32 % 3);
                let packet = Navdata {
                    state: DroneState(state),
                    sequence,
                    vision_flag: 0,
                    options: vec![demo.to_option()],
                };
                station.on_navdata(&packet.encode(), now);
            }
            2 => {
                let n = b.u8().unwrap_or(0) as usize * 4;
                let bytes = b.take(n).to_vec();
                let _ = station.on_video(&bytes, now);
            }
            3 => {
                // An engine result captured `age` before now (a late one too).
                let age = b.u8().unwrap_or(0) as f64 * 0.01;
                let mut mask: Vec<u8> = b.take(16 * 9).iter().map(|v| if v & 1 == 1 { 255 } else { 0 }).collect();
                mask.resize(16 * 9, 255);
                let decision = match b.u8().unwrap_or(0) % 4 {
                    3 => Decision::Stop,
                    k => Decision::Column(k as u32),
                };
                let concealed = b.u8().unwrap_or(0) & 1 == 1;
                if station.pilot().phase() == groundseg::station::FlightPhase::Flying {
                    concealed_newest = concealed;
                }
                station.pilot_mut().on_result(FrontResult {
                    arrival: now,
                    captured: now - age,
                    frame: sequence,
                    concealed,
                    decision,
                    near_floor: b.u8().unwrap_or(0) as f64 / 255.0,
                    region: b.u8().unwrap_or(0) as f64 / 255.0,
                    profile: FloorProfile::of_region(&mask, 16, 9),
                });
            }
            4 => station.pilot_mut().land(),
            _ => {
                now += b.u8().unwrap_or(3) as f64 * 0.01;
                let (datagrams, record) = station
                    .tick(now)
                    .expect("a tick never fails: no error may end a flight");
                for d in &datagrams {
                    let decoded = decode(d);
                    assert!(decoded.errors.is_empty(), "{:?}", decoded.errors);
                    for (_, c) in decoded.commands {
                        if let AtCommand::Pcmd { roll, pitch, gaz, yaw, .. } = c {
                            for v in [roll, pitch, gaz, yaw] {
                                assert!(v.is_finite() && (-1.0..=1.0).contains(&v), "{v}");
                            }
                        }
                    }
                }
                if record.forward() {
                    let age = record.frame_age.expect("forward on no frame");
                    assert!(age <= fresh + 1e-9, "forward on a frame {age} s old");
                    assert!(!concealed_newest, "forward on a concealed frame");
                }
            }
        }
    }
});
