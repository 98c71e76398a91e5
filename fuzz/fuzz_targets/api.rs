//! libFuzzer target: the input's bytes choose a sequence of C API calls
//! (cel3d::fuzzing::api_sequence).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("cel3d_cargo_fuzz_{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    if let Err(finding) = cel3d::fuzzing::api_sequence(&mut cel3d::fuzzing::Bytes(data), &dir) {
        panic!("{finding}");
    }
});
