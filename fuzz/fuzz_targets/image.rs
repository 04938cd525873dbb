//! Image files of arbitrary bytes, through the loader's own path: the
//! header's size checked against the engine's bounds before decoding, the
//! decoder's allocations bounded, grey labels checked for their values. No
//! panic, no abort, and nothing decoded past the bounds.
#![no_main]
use groundseg::dataset::check_label_values;
use groundseg::frame::{check_size, decode_from, Frame};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let fits = |w, h| check_size(w, h).map_err(|e| e.to_string());
    if let Ok(img) = decode_from(std::io::Cursor::new(data), fits) {
        assert!(check_size(img.width(), img.height()).is_ok());
        let frame = Frame::from_rgb(&img.to_rgb8());
        assert_eq!(frame.pixels.len(), (frame.width * frame.height) as usize);
        if let image::DynamicImage::ImageLuma8(grey) = img {
            let _ = check_label_values(grey.as_raw());
        }
    }
});
