//! The layout reader on arbitrary bytes: it returns a layout or an error, never panics or hangs,
//! and whatever it accepts passes validation and writes back to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use placement::LensLayout;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(layout) = LensLayout::from_bytes(bytes, std::path::Path::new("fuzz.lens")) {
        layout.validate().expect("an accepted layout is valid");
        assert_eq!(layout.to_bytes(), bytes, "an accepted layout round-trips");
    }
});
