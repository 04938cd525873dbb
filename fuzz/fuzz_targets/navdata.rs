//! Navdata of arbitrary bytes: no panic; an accepted packet re-encodes to
//! exactly its bytes, and every typed view decodes or says why not.
#![no_main]
use groundseg::drone::navdata;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(nav) = navdata::parse(data) {
        assert_eq!(nav.encode(), data);
        let _ = nav.demo();
        let _ = nav.time();
        let _ = nav.raw_measures();
        let _ = nav.phys_measures();
        let _ = nav.vision_detect();
        let _ = nav.state.names();
    }
});
