//! The committed C header matches what cbindgen generates from src/ffi (regenerate with
//! `CEL3D_UPDATE_HEADER=1 cargo build`), and every header function has a Fortran interface.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn header_functions(h: &str) -> Vec<String> {
    let mut v = Vec::new();
    for line in h.lines() {
        let l = line.trim_start();
        if l.starts_with("//")
            || l.starts_with('#')
            || l.starts_with("typedef")
            || l.starts_with('*')
            || l.starts_with("/*")
        {
            continue;
        }
        if let Some(p) = l.find('(') {
            let name = l[..p].split_whitespace().last().unwrap_or("").trim_start_matches('*');
            if name.starts_with("cel_") {
                v.push(name.to_string());
            }
        }
    }
    v
}

#[test]
fn committed_header_has_not_drifted() {
    let committed = std::fs::read_to_string(root().join("include/cel3d.h")).unwrap();
    assert!(
        committed == cel3d::GENERATED_HEADER,
        "include/cel3d.h differs from the header cbindgen generates from src/ffi: run `CEL3D_UPDATE_HEADER=1 cargo build` and commit it"
    );
}

#[test]
fn every_header_function_has_a_fortran_interface() {
    let h = std::fs::read_to_string(root().join("include/cel3d.h")).unwrap();
    let f = std::fs::read_to_string(root().join("include/cel3d.f90")).unwrap().to_lowercase();
    let funcs = header_functions(&h);
    assert!(funcs.len() >= 30, "parsed only {} functions", funcs.len());
    let missing: Vec<&String> = funcs.iter().filter(|n| !f.contains(&format!("name=\"{n}\""))).collect();
    assert!(missing.is_empty(), "no Fortran bind(C) interface for: {missing:?}");
}

/// Issue 8: the misuse program (c-examples/bad_input.c, ctest label `misuse`, also run under
/// valgrind and AddressSanitizer) calls every function the header exports, so a new export
/// without a misuse case fails here.
#[test]
fn every_export_has_a_misuse_case() {
    let header = std::fs::read_to_string(root().join("include/cel3d.h")).unwrap();
    let misuse = std::fs::read_to_string(root().join("c-examples/bad_input.c")).unwrap();
    let exports = header_functions(&header);
    assert!(exports.len() > 40, "parsed only {} exports", exports.len());
    let missing: Vec<&String> = exports.iter().filter(|n| !misuse.contains(&format!("{n}("))).collect();
    assert!(missing.is_empty(), "exports without a misuse case in c-examples/bad_input.c: {missing:?}");
}
