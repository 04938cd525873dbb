//! The text files of a dataset and a run, of arbitrary bytes: the first
//! byte picks frames.csv, a room, a parameter file or a pilot file; the
//! rest is its text. No panic; whatever is accepted is within its ranges.
#![no_main]
use groundseg::dataset::parse_table;
use groundseg::scene::room::Room;
use groundseg::station::pilot::PilotParams;
use groundseg::Params;
use libfuzzer_sys::fuzz_target;
use serde::Deserialize;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match kind % 4 {
        0 => {
            if let Ok(Some(t)) = parse_table(text) {
                assert!(t.rows.iter().all(|r| r.len() == t.header.len()));
            }
        }
        1 => {
            if let Ok(room) = Room::parse(text) {
                assert!(room.validate().is_ok());
            }
        }
        2 => {
            if let Ok(p) = Params::parse(text) {
                assert!(p.validate().is_ok());
            }
        }
        _ => {
            if let Ok(p) = PilotParams::deserialize(toml::Deserializer::new(text)) {
                let _ = p.validate();
            }
        }
    }
});
