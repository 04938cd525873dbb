use groundseg::flight::{fly, start_pose, FlightSpec};
use groundseg::scene::room::Room;
use groundseg::station::PilotParams;
use groundseg::{BackendChoice, Engine, Method, Params};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).map_or(1, |s| s.parse().unwrap());
    let method = Method::parse(args.get(2).map_or("hsv-outlier", |s| s.as_str())).unwrap();
    let secs: f64 = args.get(3).map_or(30.0, |s| s.parse().unwrap());
    let room = Room::from_seed(seed);
    let start = start_pose(&room).unwrap();
    let spec = FlightSpec { room, seed, start, seconds: secs, size: (320, 180), engine_latency: 0.066, pilot: PilotParams::default() };
    let engine = Engine::open(&BackendChoice::Cpu, Params::default()).unwrap();
    let log = fly(&spec, engine, method, |_, _| {}).unwrap();
    println!("{}", serde_json::to_string_pretty(&log.summary).unwrap());
    println!("{:?}", log.collisions);
    for c in log.commands.iter().step_by(33) { println!("{:6.2} {:10} {:?} {:?} {:?}", c.time, c.phase, c.decision, c.reason, c.stick.map(|s| (s.pitch, s.yaw))); }
}
