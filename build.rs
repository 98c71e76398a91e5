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
    let out = env::var_os("CEL3D_INCLUDE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate_dir.join("include"));
    std::fs::create_dir_all(&out).unwrap();
    // Only the FFI layer goes into the header (cbindgen follows its `mod` declarations).
    let builder = cbindgen::Builder::new().with_config(config).with_src(crate_dir.join("src/ffi/mod.rs"));
    match builder.generate()
    {
        Ok(b) => {
            b.write_to_file(out.join("cel3d.h"));
        }
        Err(e) => println!("cargo:warning=cbindgen failed: {e}"),
    }
}
