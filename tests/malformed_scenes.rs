//! Malformed scene files (issue 8): each is refused by `cel3d run` with a message that gives
//! the file, the line and the key, a non-zero exit status, and nothing written to the output
//! directory. The cases edit the shipped Sod scene.

use std::path::Path;
use std::process::Command;

const SOD: &str = include_str!("../scenes/verification/sod.toml");

/// (case, edited scene, key the message must name, line the message must give)
fn cases() -> Vec<(&'static str, String, &'static str, usize)> {
    // the line of the last occurrence of `needle` (edits append, so the last is the bad one)
    let line_of = |text: &str, needle: &str| {
        text.lines().collect::<Vec<_>>().iter().rposition(|l| l.contains(needle)).unwrap() + 1
    };
    let mut v = Vec::new();
    let mut add = |case, text: String, key, needle: &str| {
        let line = line_of(&text, needle);
        v.push((case, text, key, line));
    };
    add("syntax error", SOD.replace("gamma = 1.4", "gamma = "), "gamma", "gamma =");
    add("unknown key", SOD.replace("gamma = 1.4", "gama = 1.4"), "gama", "gama");
    add("missing required key", SOD.replace("end_time = 0.2", ""), "end_time", "[run]");
    add("wrong type", SOD.replace("cells = 100", "cells = \"ten\""), "cells", "\"ten\"");
    add("negative cell count", SOD.replace("cells = 100", "cells = -5"), "cells", "-5");
    add("negative axis length", SOD.replace("hi = 1.0, cells = 100", "hi = -1.0, cells = 100"), "grid.x", "hi = -1.0");
    add("negative density", SOD.replace("density = 0.125", "density = -0.125"), "density", "-0.125");
    add("NaN pressure", SOD.replace("pressure = 0.1", "pressure = nan"), "pressure", "nan");
    add(
        "region outside the grid (mm for m)",
        SOD.replace("lo = [0.0, 0.0, 0.0]\nhi = [0.5, 0.01, 0.01]", "lo = [0.0, 0.0, 0.0]\nhi = [500.0, 10.0, 10.0]")
            .replace("lo = [0.0, 0.0, 0.0]\nhi = [500.0", "lo = [2.0, 0.0, 0.0]\nhi = [500.0"),
        "regions[1]",
        "[[regions]]",
    );
    add(
        "duplicate material",
        format!("{SOD}\n[[materials]]\nname = \"gas\"\nmodel = \"ideal_gas\"\ngamma = 1.3\n"),
        "already declared",
        "name = \"gas\"",
    );
    add("duplicate table", format!("{SOD}\n[grid]\nx = {{ lo = 0.0, hi = 1.0, cells = 10 }}\n"), "grid", "[grid]");
    add(
        "two forms of one axis",
        SOD.replace("cells = 100 }", "cells = 100, segments = [[0.0, 1.0, 0.1, 0.1]] }"),
        "grid.x",
        "segments",
    );
    v
}

#[test]
fn malformed_scenes_are_refused_with_file_line_and_key() {
    let dir = std::env::temp_dir().join(format!("cel3d_malformed_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut failures = Vec::new();
    for (i, (case, text, key, line)) in cases().into_iter().enumerate() {
        let file = dir.join(format!("case{i}.toml"));
        std::fs::write(&file, &text).unwrap();
        let out_dir = dir.join(format!("out{i}"));
        let out = Command::new(env!("CARGO_BIN_EXE_cel3d"))
            .args(["run", "--quiet", "--threads", "1"])
            .arg(&file)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        let name = file.file_name().unwrap().to_str().unwrap();
        let has_line = err.contains(&format!("{name}:{line}:")) || err.contains(&format!("line {line},"));
        let ok = !out.status.success()
            && err.contains(name)
            && err.contains(key)
            && has_line
            && !Path::new(&out_dir).exists();
        if !ok {
            failures
                .push(format!("{case}: exit {:?}, want file, line {line} and '{key}', got: {err}", out.status.code()));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every scene shipped under scenes/ (the variants included) loads: a scene file that no test
/// runs would otherwise break unnoticed. Loading builds the materials, regions, rebar and
/// projectile definitions and checks them; it does not allocate the grid.
#[test]
fn every_shipped_scene_loads() {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"), &mut files);
    files.sort();
    assert!(files.len() >= 30, "found only {} scenes", files.len());
    let failed: Vec<String> = files
        .iter()
        .filter_map(|f| cel3d::scene::load_scaled(f, None).err().map(|e| format!("{}: {}", f.display(), e.message)))
        .collect();
    assert!(failed.is_empty(), "scenes that do not load:\n{}", failed.join("\n"));
}
