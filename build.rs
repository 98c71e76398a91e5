//! Generates `include/cel3d.h` from the `src/ffi` exports with cbindgen.
use std::{env, path::PathBuf};

fn main() {
    let crate_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    println!("cargo:rerun-if-changed=src/ffi");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-env-changed=CEL3D_INCLUDE_DIR");
    // Rust cdylibs have no SONAME; without one ld bakes the absolute build path into DT_NEEDED.
    if env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libcel3d.so");
    }
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    // The header is always generated into OUT_DIR (the drift test compares it with the
    // committed include/cel3d.h); include/ is rewritten only on request:
    //   CEL3D_UPDATE_HEADER=1 cargo build
    println!("cargo:rerun-if-env-changed=CEL3D_UPDATE_HEADER");
    let out_dir = PathBuf::from(env::var("OUT_DIR").unwrap());
    let update = env::var_os("CEL3D_UPDATE_HEADER").is_some_and(|v| v == "1");
    // Only the FFI layer goes into the header (cbindgen follows its `mod` declarations).
    let builder = cbindgen::Builder::new().with_config(config).with_src(crate_dir.join("src/ffi/mod.rs"));
    match builder.generate() {
        Ok(b) => {
            b.write_to_file(out_dir.join("cel3d.h"));
            if update {
                b.write_to_file(crate_dir.join("include/cel3d.h"));
            }
            if let Some(dir) = env::var_os("CEL3D_INCLUDE_DIR") {
                std::fs::create_dir_all(&dir).unwrap();
                b.write_to_file(PathBuf::from(dir).join("cel3d.h"));
            }
        }
        Err(e) => {
            // Keep building (the committed header stays valid); the drift test will fail.
            println!("cargo:warning=cbindgen failed: {e}");
            std::fs::write(out_dir.join("cel3d.h"), format!("cbindgen failed: {e}")).unwrap();
        }
    }
}
