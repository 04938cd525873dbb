use super::*;
use crate::engine::BackendChoice;
use crate::params::Params;

fn spec(rooms: u32, seconds: f64, eyes: &str) -> SuiteSpec {
    SuiteSpec {
        suite: None,
        rooms,
        first_seed: 101,
        seconds,
        engine_latency: EngineLatency::Drawn(vec![0.02, 0.05, 0.07]),
        size: (160, 90),
        pilot: PilotParams::default(),
        eyes: SuiteEyes::parse(eyes).unwrap(),
        link: LinkModel::wifi(),
        shard: Shard::WHOLE,
        workers: 1,
        layouts: MIXED[..3].to_vec(),
        walkers: true,
    }
}

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-suite-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn open_fast() -> Result<Engine> {
    Engine::open(&BackendChoice::Fast, Params::default())
}

fn run(s: &SuiteSpec, out: &Path) -> SuiteResult {
    run_suite(s, out, &open_fast, &|_| {}).unwrap()
}

#[test]
fn a_spec_out_of_range_is_refused_naming_the_field() {
    assert!(spec(2, 1.0, "truth").check().is_ok());
    let field = |s: SuiteSpec| match s.check() {
        Err(Error::Param { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(spec(0, 1.0, "truth")), "rooms");
    assert_eq!(field(spec(MAX_ROOMS + 1, 1.0, "truth")), "rooms");
    let last = SuiteSpec {
        first_seed: u64::MAX,
        ..spec(1, 1.0, "truth")
    };
    assert!(last.check().is_ok());
    assert_eq!(field(SuiteSpec { rooms: 2, ..last }), "seed");
    for bad in [-1.0, f64::NAN, 2.5] {
        let s = SuiteSpec {
            engine_latency: EngineLatency::Fixed(bad),
            ..spec(1, 1.0, "truth")
        };
        assert_eq!(field(s), "engine_ms");
    }
    assert!(SuiteEyes::parse("no-such-method").is_err());
}

#[test]
fn shards_and_suites_parse_and_name_their_errors() {
    assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
    for bad in ["5/5", "1/0", "x/2", "1", "1/1001", "-1/3"] {
        let e = Shard::parse(bad).unwrap_err().to_string();
        assert!(e.contains("shard"), "{bad}: {e}");
    }
    let s = Shard { index: 1, count: 3 };
    let held: Vec<u32> = (0..8).filter(|&k| s.holds(k)).collect();
    assert_eq!(held, [1, 4, 7]);
    let standard = NamedSuite::find("standard").unwrap();
    assert!(standard.rooms >= 50 && standard.seconds >= 300);
    for n in SUITES {
        assert!(
            n.first_seed + n.rooms as u64 <= 1000,
            "tuning seeds are below 1000"
        );
    }
    let e = NamedSuite::find("easy").unwrap_err().to_string();
    assert!(e.contains("quick, standard, hard"), "{e}");
}

#[test]
fn the_total_counts_distance_per_collision_kinds_and_causes() {
    let row = |room: u32, distance: f64, kinds: &[&str]| RoomRow {
        room,
        seed: room as u64,
        layout: "classic".into(),
        floor: "wood".into(),
        obstacles: 3,
        summary: Summary {
            flight_time: 10.0,
            distance,
            collisions: kinds.len(),
            stopped_share: 0.5,
            capture_to_command_p50: Some(0.1 * (room + 1) as f64),
            ..Summary::default()
        },
        collisions: kinds
            .iter()
            .map(|k| CollisionRecord {
                time: 1.0,
                what: format!("{k} 0"),
                at: [0.0; 2],
                speed: 0.3,
                kind: k.to_string(),
                cause: Some(super::super::cause::Cause::Pilot),
            })
            .collect(),
    };
    let t = SuiteTotal::of(&[
        row(0, 4.0, &["wall", "table"]),
        row(1, 2.0, &[]),
        row(2, 6.0, &["wall"]),
    ]);
    assert_eq!((t.rooms, t.collisions, t.collision_free_rooms), (3, 3, 1));
    assert_eq!(t.distance_per_collision, Some(4.0));
    assert!((t.mean_speed - 0.4).abs() < 1e-12 && (t.stopped_share - 0.5).abs() < 1e-12);
    assert_eq!(t.median_room_distance, 4.0);
    assert_eq!(
        t.hit_kinds,
        BTreeMap::from([("table".into(), 1), ("wall".into(), 2)])
    );
    assert_eq!(t.causes, BTreeMap::from([("pilot".into(), 3)]));
    assert_eq!(t.capture_to_command_p50, Some(0.2));
    assert_eq!(SuiteTotal::of(&[]).distance_per_collision, None);
}

#[test]
fn parallel_equals_serial_and_merged_shards_equal_the_whole_set() {
    let whole_dir = temp("whole");
    let serial = run(&spec(3, 5.0, "hsv-outlier"), &whole_dir);
    assert_eq!(serial.rooms.len() + serial.skipped.len(), 3);
    assert!(serial.processed() > 0);
    let par_dir = temp("parallel");
    let parallel = run(
        &SuiteSpec {
            workers: 3,
            ..spec(3, 5.0, "hsv-outlier")
        },
        &par_dir,
    );
    assert_eq!(parallel.without_wall_clock(), serial.without_wall_clock());
    // Two shards, merged from their files.
    let mut parts = Vec::new();
    for index in 0..2 {
        let dir = temp(&format!("shard{index}"));
        let s = SuiteSpec {
            shard: Shard { index, count: 2 },
            ..spec(3, 5.0, "hsv-outlier")
        };
        let r = run(&s, &dir);
        write_suite(&r, &dir).unwrap();
        let back = SuiteResult::load(&dir.join("sim.json")).unwrap();
        assert_eq!(
            back.without_wall_clock(),
            r.without_wall_clock(),
            "sim.json reads back"
        );
        parts.push((dir.display().to_string(), back));
    }
    let merged = merge(&parts).unwrap();
    assert_eq!(merged.without_wall_clock(), serial.without_wall_clock());
    assert_eq!(
        merged.without_wall_clock().markdown(),
        serial.without_wall_clock().markdown()
    );
    // A shard twice, a shard missing, a shard of another flight: refused.
    let twice = [parts[0].clone(), parts[0].clone(), parts[1].clone()];
    assert!(merge(&twice)
        .unwrap_err()
        .to_string()
        .contains("two shards"));
    assert!(merge(&parts[..1])
        .unwrap_err()
        .to_string()
        .contains("in no shard"));
    let mut other = parts[1].clone();
    other.1.seconds = 6.0;
    let e = merge(&[parts[0].clone(), other]).unwrap_err().to_string();
    assert!(e.contains("another set"), "{e}");
    // Shards flown by other planners are other flights; a sim.json from
    // before the planner choice names none and flew the columns rule.
    assert_eq!(serial.planner, "vfh");
    let mut columns = parts[1].clone();
    columns.1.planner = "columns".into();
    assert!(merge(&[parts[0].clone(), columns]).is_err());
    let mut old: serde_json::Value = serde_json::from_str(&serial.json().unwrap()).unwrap();
    old.as_object_mut().unwrap().remove("planner");
    let old: SuiteResult = serde_json::from_value(old).unwrap();
    assert_eq!(old.planner, "columns");
    for d in [whole_dir, par_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
    for (d, _) in parts {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn the_oracle_flies_on_the_label_without_an_engine() {
    let out = temp("truth");
    let never = || -> Result<Engine> { panic!("the oracle opens no engine") };
    let r = run_suite(&spec(1, 5.0, "truth"), &out, &never, &|_| {}).unwrap();
    assert_eq!(r.method, "truth");
    assert!(r.processed() > 10, "{:?}", r.rooms[0].summary);
    assert_eq!(
        r.rooms[0].summary.refreshes, 0,
        "no bottom reference needed"
    );
    assert!(out.join("room-000/summary.json").is_file());
    let _ = std::fs::remove_dir_all(out);
}
