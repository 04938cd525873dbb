//! PaVE framing of arbitrary bytes, fed in chunks of arbitrary sizes: no
//! panic, no hang, the buffer bounded, every frame within the bounds, and
//! a frame re-encodes to the bytes it came from.
#![no_main]
use groundseg::drone::pave::{self, PaveParser, MAX_BUFFERED, MAX_PAYLOAD};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&split, rest)) = data.split_first() else {
        return;
    };
    let chunk = split as usize + 1;
    let mut p = PaveParser::new();
    for c in rest.chunks(chunk) {
        p.feed(c);
        loop {
            match p.next() {
                Ok(Some(f)) => {
                    assert!(f.header.payload_size <= MAX_PAYLOAD);
                    let again = pave::encode(&f.header, &f.payload);
                    let start = f.offset as usize;
                    assert_eq!(&rest[start..start + again.len()], &again[..]);
                }
                Ok(None) => break,
                Err(_) => {}
            }
        }
        assert!(p.buffered() <= MAX_BUFFERED + chunk);
    }
});
