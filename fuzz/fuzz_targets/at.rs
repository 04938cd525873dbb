//! The AT decoder on arbitrary datagrams: no panic; every error names a
//! byte inside the datagram; every command decoded encodes again (floats
//! in range) and decodes to itself.
#![no_main]
use groundseg::drone::at;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let d = at::decode(data);
    for e in &d.errors {
        if let at::AtError::Bad { offset, .. } = e {
            assert!(*offset < data.len());
        }
    }
    for (seq, c) in &d.commands {
        if let Ok(text) = c.encode(*seq) {
            let back = at::decode(text.as_bytes());
            assert!(back.errors.is_empty());
            let (s2, c2) = &back.commands[0];
            assert_eq!(s2, seq);
            // NaN payloads compare unequal; compare the encoded text instead.
            assert_eq!(c2.encode(*s2).unwrap(), text);
        }
    }
});
