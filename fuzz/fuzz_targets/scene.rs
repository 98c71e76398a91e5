//! libFuzzer target: arbitrary bytes as a scene file (cel3d::fuzzing::scene_text).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(finding) = cel3d::fuzzing::scene_text(text) {
            panic!("{finding}");
        }
    }
});
