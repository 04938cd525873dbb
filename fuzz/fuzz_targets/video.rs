//! PaVE framing and H.264 decoding of arbitrary bytes: no panic, no hang;
//! every picture has the display size it claims.
#![no_main]
use groundseg::drone::pave::PaveParser;
use groundseg::drone::video::VideoDecoder;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut p = PaveParser::new();
    p.feed(data);
    let Ok(mut dec) = VideoDecoder::new() else {
        return;
    };
    let mut n = 0;
    while let Ok(Some(f)) = p.next() {
        n += 1;
        if n > 64 {
            break;
        }
        if let Ok(Some(pic)) = dec.push(&f) {
            let (w, h) = (pic.yuv.width as usize, pic.yuv.height as usize);
            assert_eq!(pic.yuv.y.len(), w * h);
            assert_eq!(pic.yuv.u.len(), w.div_ceil(2) * h.div_ceil(2));
            let _ = pic.to_frame();
        }
    }
});
