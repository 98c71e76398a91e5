//! Issue 7 acceptance: the runner under `mpiexec` on 1, 2, 3 and 4 ranks (several box shapes)
//! and with 1 and 2 threads per rank writes the same bytes: every HDF5 dataset, history.csv,
//! and summary.json apart from its timing entries. Reduced cases of the Sedov octant, the Taylor
//! bar and the coarsest Forrestal scene (projectile, HJC, hourglass control, graded mesh).
//!
//! Needs an MPI launcher: `MPIEXEC` (default `mpiexec`). Runs more ranks than this machine's 2
//! cores; the library yields the core while it waits, so oversubscription costs little.
#![cfg(all(feature = "mpi", feature = "hdf5"))]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cel3d_mpi_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A repository scene with text replacements (smaller grid, earlier end time).
fn scene(dir: &Path, src: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join(src)).unwrap();
    for (a, b) in edits {
        assert!(text.contains(a), "{src} has no '{a}'");
        text = text.replace(a, b);
    }
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// One run: `ranks` ranks of `threads` threads, optional decomposition, extra runner args.
fn run(scene: &Path, out: &Path, ranks: usize, threads: usize, decomposition: Option<&str>, extra: &[&str]) {
    let mpiexec = std::env::var("MPIEXEC").unwrap_or_else(|_| "mpiexec".into());
    let mut cmd = Command::new(&mpiexec);
    cmd.args(["-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_cel3d"))
        .arg("run")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .args(["--threads", &threads.to_string(), "--quiet"])
        .args(extra)
        // Open MPI as root on a 2-core machine; MPICH ignores these
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    if let Some(d) = decomposition {
        cmd.args(["--decomposition", d]);
    }
    let o = cmd.output().unwrap_or_else(|e| panic!("cannot start {mpiexec}: {e}"));
    assert!(
        o.status.success(),
        "{ranks} ranks {decomposition:?}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every dataset of an HDF5 file by path, as raw bytes, and the root attributes.
fn datasets(file: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(g: &hdf5::Group, path: &str, out: &mut Vec<(String, Vec<u8>)>) {
        for name in g.member_names().unwrap() {
            let p = format!("{path}/{name}");
            if let Ok(sub) = g.group(&name) {
                walk(&sub, &p, out);
            } else {
                let d = g.dataset(&name).unwrap();
                let v: Vec<f64> = d.read_raw().unwrap();
                out.push((p, v.iter().flat_map(|x| x.to_le_bytes()).collect()));
            }
        }
    }
    let f = hdf5::File::open(file).unwrap();
    let mut out = Vec::new();
    for a in ["time", "cycle"] {
        let attr = f.attr(a).unwrap();
        let bytes = if a == "time" {
            attr.read_scalar::<f64>().unwrap().to_le_bytes().to_vec()
        } else {
            attr.read_scalar::<u64>().unwrap().to_le_bytes().to_vec()
        };
        out.push((format!("@{a}"), bytes));
    }
    walk(&f, "", &mut out);
    out.sort();
    out
}

/// summary.json without the entries that measure the run rather than its result.
fn summary(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "wall_seconds",
        "cell_updates_per_second",
        "kernel_time_share",
        "threads",
        "ranks",
        "decomposition",
        "halo_bytes_sent_by_rank0",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    if let Some(r) = v.get_mut("rebar") {
        r.as_object_mut().unwrap().remove("particles_held_by_rank0");
    }
    v
}

/// Asserts that two output directories hold the same results.
fn same(a: &Path, b: &Path, what: &str) {
    let files = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".h5"))
            .collect();
        v.sort();
        v
    };
    let (fa, fb) = (files(a), files(b));
    assert!(!fa.is_empty(), "{what}: no field files in {}", a.display());
    assert_eq!(fa, fb, "{what}: field files");
    for f in &fa {
        let (da, db) = (datasets(&a.join(f)), datasets(&b.join(f)));
        assert_eq!(da.len(), db.len(), "{what}: {f} dataset count");
        for ((na, va), (nb, vb)) in da.iter().zip(&db) {
            assert_eq!(na, nb, "{what}: {f}");
            assert!(va == vb, "{what}: {f} {na} differs from the single-rank run");
        }
    }
    let (ha, hb) = (
        std::fs::read_to_string(a.join("history.csv")).unwrap(),
        std::fs::read_to_string(b.join("history.csv")).unwrap(),
    );
    if ha != hb {
        let line = ha.lines().zip(hb.lines()).position(|(x, y)| x != y);
        panic!("{what}: history.csv differs from the single-rank run at line {line:?}");
    }
    assert_eq!(summary(a), summary(b), "{what}: summary.json");
    let xa = std::fs::read_to_string(a.join("fields.xmf")).unwrap();
    let xb = std::fs::read_to_string(b.join("fields.xmf")).unwrap();
    assert_eq!(xa, xb, "{what}: fields.xmf");
}

/// Runs the single-rank reference and each variant `(ranks, threads, decomposition)`.
fn compare(name: &str, scene_path: &Path, dir: &Path, extra: &[&str], variants: &[(usize, usize, Option<&str>)]) {
    let reference = dir.join("np1");
    run(scene_path, &reference, 1, 1, None, extra);
    for &(ranks, threads, d) in variants {
        let out = dir.join(format!("np{ranks}_t{threads}_{}", d.unwrap_or("auto")));
        run(scene_path, &out, ranks, threads, d, extra);
        same(&reference, &out, &format!("{name}, {ranks} ranks x {threads} threads, boxes {}", d.unwrap_or("auto")));
    }
}

#[test]
fn sedov_octant_is_bitwise_identical_on_1_to_4_ranks() {
    let dir = scratch("sedov");
    let s = scene(
        &dir,
        "scenes/verification/sedov.toml",
        &[("cells = 64", "cells = 20"), ("end_time = 1.0", "end_time = 0.3")],
    );
    compare(
        "sedov",
        &s,
        &dir,
        &[],
        &[(2, 1, None), (3, 1, None), (4, 1, None), (4, 1, Some("4x1x1")), (2, 2, Some("1x2x1"))],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The open faces' ledger on boxes that touch no open face: the Sedov octant with its x_hi face
/// `outflow` (a warm background so that the blast carries gas out), split along x so that the
/// low boxes touch only symmetry planes. Their runs' links at the internal faces must cancel the
/// neighbours' (`kernels::crossing::any_open`), so `through_open_faces` and the energy balance in
/// summary.json come out with the same bits as on one rank (the balance is 0 there).
#[test]
fn open_face_ledger_is_bitwise_identical_when_boxes_miss_the_open_face() {
    let dir = scratch("open_face");
    let s = scene(
        &dir,
        "scenes/verification/sedov.toml",
        &[
            ("cells = 64", "cells = 16"),
            ("default = \"symmetry\"", "default = \"symmetry\"\nx_hi = \"outflow\""),
            ("sie = 0.0", "sie = 1.0"),
            ("energy = 0.106384", "energy = 0.5"),
            ("end_time = 1.0", "end_time = 0.6"),
        ],
    );
    compare("sedov with an outflow x_hi", &s, &dir, &[], &[(2, 1, Some("2x1x1")), (4, 1, Some("4x1x1"))]);
    let energy = summary(&dir.join("np1"))["energy_relative_error"].as_f64().unwrap();
    assert!(energy.abs() < 1e-12, "single-rank balance with the ledger {energy}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn taylor_bar_is_bitwise_identical_for_every_split() {
    let dir = scratch("taylor");
    let s = scene(
        &dir,
        "scenes/validation/taylor_42crmo4.toml",
        &[("end_time = 1.0e-4", "end_time = 4.0e-6"), ("every_time = 2.0e-5", "every_time = 2.0e-6")],
    );
    compare(
        "taylor bar",
        &s,
        &dir,
        &[],
        &[(2, 1, Some("2x1x1")), (2, 1, Some("1x2x1")), (2, 1, Some("1x1x2")), (3, 1, None), (4, 1, Some("2x2x1"))],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn coarsest_forrestal_shot_is_bitwise_identical_on_1_to_4_ranks() {
    let dir = scratch("forrestal");
    let s = scene(
        &dir,
        "scenes/forrestal2003/v139.3.toml",
        &[("end_time = 0.03", "end_time = 0.0012"), ("every_time = 5.0e-4", "every_time = 6.0e-4")],
    );
    compare(
        "forrestal 139.3 m/s, 32 mm cells",
        &s,
        &dir,
        &["--cell", "0.032"],
        &[(2, 1, Some("1x1x2")), (2, 1, Some("2x1x1")), (3, 1, None), (4, 1, Some("2x2x1")), (2, 2, None)],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Rebar particles across box faces: the projectile striking a bar (10 mm cells, to 0.22 ms:
/// 40 us of contact) gives the same fields, particles (`/particles/*` of the field files),
/// history and summary on 1, 2, 3 and 4 ranks (each particle is updated by the box holding its
/// centre and sent to the boxes it reaches).
#[test]
fn rebar_strike_is_bitwise_identical_on_1_to_4_ranks() {
    let dir = scratch("rebar");
    let s = scene(
        &dir,
        "scenes/rebar/projectile_strikes_bar.toml",
        &[("end_time = 2.6e-4", "end_time = 2.2e-4"), ("every_time = 5.0e-5", "every_time = 1.1e-4")],
    );
    compare(
        "projectile strikes bar, 10 mm cells",
        &s,
        &dir,
        &["--cell", "0.01"],
        &[(2, 1, Some("1x1x2")), (2, 1, Some("2x1x1")), (3, 1, None), (4, 1, Some("2x2x1")), (2, 2, None)],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reinforced slab (seed section 5) reduced to 40 mm cells and its first 0.12 ms: the
/// projectile at 1500 m/s, 15,456 rebar particles in both mats, HJC concrete, the graded mesh;
/// the same bytes on 1, 2, 3 and 4 ranks and with 2 threads.
#[test]
fn rc_slab_is_bitwise_identical_on_1_to_4_ranks() {
    let dir = scratch("rc_slab");
    let s = scene(
        &dir,
        "scenes/rc-slab/v1500.toml",
        &[("end_time = 4.0e-3", "end_time = 1.2e-4"), ("every_time = 2.5e-4", "every_time = 6.0e-5")],
    );
    compare(
        "rc-slab 1500 m/s, 40 mm cells",
        &s,
        &dir,
        &["--cell", "0.04"],
        &[(2, 1, Some("1x1x2")), (2, 1, Some("2x1x1")), (3, 1, None), (4, 1, Some("2x2x1")), (2, 2, None)],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The alternative contact (half-cell band, the exclusion paid by the body: its impulses are
/// gathered by the nodes from their 8 cells after a halo fill) on the same reduced rc-slab:
/// the same bytes on 1, 2, 3 and 4 ranks and with 2 threads.
#[test]
fn half_cell_contact_is_bitwise_identical_on_1_to_4_ranks() {
    let dir = scratch("rc_slab_half");
    let s = scene(
        &dir,
        "scenes/rc-slab/v1500.toml",
        &[
            ("end_time = 4.0e-3", "end_time = 1.2e-4"),
            ("every_time = 2.5e-4", "every_time = 6.0e-5"),
            ("[run]", "[controls]\ncontact_band = 0.5\nexclusion_paid = 1\n\n[run]"),
        ],
    );
    compare(
        "rc-slab 1500 m/s, 40 mm cells, half-cell contact",
        &s,
        &dir,
        &["--cell", "0.04"],
        &[(2, 1, Some("1x1x2")), (3, 1, None), (4, 1, Some("2x2x1")), (2, 2, None)],
    );
    let one = summary(&dir.join("np1"));
    let paid = one["projectile"]["exclusion_paid_J"].as_f64().unwrap();
    assert!(paid > 0.0, "the body paid nothing: {paid} J");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Particle migration: a bar drifting diagonally through void at 700 m/s per axis crosses the
/// middle plane of every axis, so its particles leave the boxes that held them for their
/// neighbours'. Every split gives the single-rank bits (fields, particles, history, summary);
/// the bar ends sqrt(3) v t from where it started (exact translation, to round-off of the sums
/// of the steps: 1e-12 m), and rank 0's box, which held the bar at the start, holds none of
/// its particles at the end (with replication it would hold all of them).
#[test]
fn drifting_bar_migrates_between_boxes_bitwise() {
    let dir = scratch("drift");
    let s = root().join("scenes/rebar/bar_drifts_across_boxes.toml");
    compare(
        "bar drifting across boxes",
        &s,
        &dir,
        &[],
        &[
            (2, 1, Some("2x1x1")),
            (2, 1, Some("1x2x1")),
            (2, 1, Some("1x1x2")),
            (3, 1, None),
            (4, 1, Some("2x2x1")),
            (4, 1, Some("1x2x2")),
            (2, 2, Some("2x1x1")),
        ],
    );
    let one = summary(&dir.join("np1"));
    let travel = 3f64.sqrt() * 700.0 * one["time_s"].as_f64().unwrap();
    let moved = one["rebar"]["max_displacement_m"].as_f64().unwrap();
    assert!((moved - travel).abs() < 1e-12, "bar moved {moved} m, translation {travel} m");
    let text = std::fs::read_to_string(dir.join("np4_t1_2x2x1/summary.json")).unwrap();
    let four: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (held, total) = (&four["rebar"]["particles_held_by_rank0"], &four["rebar"]["particles"]);
    assert_eq!(held.as_u64(), Some(0), "rank 0 still holds {held} of {total} particles");
    assert!(total.as_u64().unwrap() > 1000);
    // the census of every step on 4 ranks (history.csv, one row per cycle): each particle
    // updated by exactly one box (the solver also checks the sum of the ids every step), and
    // the mass, summed exactly, the seeded mass to the last bit
    let total = total.as_u64().unwrap();
    for split in ["np4_t1_2x2x1", "np4_t1_1x2x2", "np3_t1_auto"] {
        let text = std::fs::read_to_string(dir.join(split).join("history.csv")).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| head.iter().position(|&h| h == name).unwrap_or_else(|| panic!("no {name} column"));
        let (count, mass) = (col("bar_particles"), col("bar_mass_kg"));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len() as u64, one["cycles"].as_u64().unwrap() + 1, "{split}: one row per cycle");
        let seeded = rows[0][mass];
        for r in &rows {
            assert_eq!(r[count].parse::<u64>().unwrap(), total, "{split} cycle {}: particle count", r[1]);
            assert_eq!(r[mass], seeded, "{split} cycle {}: particle mass", r[1]);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 2-rank run checkpointed (one file per rank) and restarted on 2 ranks, and on 1 and 3,
/// continues bit for bit: the restarted run's fields, history and summary equal the
/// uninterrupted run's.
#[test]
fn two_rank_checkpoint_restarts_bit_for_bit() {
    let dir = scratch("checkpoint");
    let s = scene(
        &dir,
        "scenes/forrestal2003/v139.3.toml",
        &[("end_time = 0.03", "end_time = 0.0012"), ("every_time = 5.0e-4", "every_time = 6.0e-4")],
    );
    let whole = dir.join("whole");
    // cycle 150 comes before the first output time (about cycle 165), so the restarted run
    // writes the same field files
    run(&s, &whole, 2, 1, Some("1x1x2"), &["--cell", "0.032", "--checkpoint-every", "150"]);
    let ck = whole.join("checkpoint_00000150.cel3d");
    for r in 0..2 {
        let f = whole.join(format!("checkpoint_00000150.cel3d.rank{r}of2"));
        assert!(f.is_file(), "missing {}", f.display());
    }
    let resumed = dir.join("resumed");
    let ck = ck.to_str().unwrap();
    run(&s, &resumed, 2, 1, Some("1x1x2"), &["--cell", "0.032", "--restart", ck]);
    same(&whole, &resumed, "forrestal, 2 ranks, restarted at cycle 150");
    // on another rank count the files are redistributed: 1 rank reads both, 3 ranks (1x1x3)
    // cut across the writers' boxes; the projectile's occupancy is recomputed per box
    for (ranks, split) in [(1, None), (3, Some("1x1x3"))] {
        let out = dir.join(format!("resumed_on_{ranks}"));
        run(&s, &out, ranks, 1, split, &["--cell", "0.032", "--restart", ck]);
        same(&whole, &out, &format!("forrestal, 2 ranks restarted on {ranks}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Rebar under MPI: the drifting bar on 4 ranks (2x2x1), checkpointed at cycle 100 (one file
/// per rank, each with its box's particles) and restarted on 4 ranks, on 3 (1x3x1) and on 4
/// as 1x2x2, continues bit for bit while its particles migrate.
#[test]
fn four_rank_rebar_checkpoint_restarts_bit_for_bit() {
    let dir = scratch("rebar_checkpoint");
    let s = root().join("scenes/rebar/bar_drifts_across_boxes.toml");
    let whole = dir.join("whole");
    // cycle 100 comes before the first output time (cycle 110 of 207)
    run(&s, &whole, 4, 1, Some("2x2x1"), &["--checkpoint-every", "100"]);
    let ck = whole.join("checkpoint_00000100.cel3d");
    for r in 0..4 {
        let f = whole.join(format!("checkpoint_00000100.cel3d.rank{r}of4"));
        assert!(f.is_file(), "missing {}", f.display());
    }
    let resumed = dir.join("resumed");
    run(&s, &resumed, 4, 1, Some("2x2x1"), &["--restart", ck.to_str().unwrap()]);
    same(&whole, &resumed, "drifting bar, 4 ranks, restarted at cycle 100");
    // on another layout: each particle taken once from the box that updated it, then migrated
    // to the new boxes (3 ranks, 1x3x1 across the writers' 2x2x1; 4 ranks as 1x2x2)
    for (ranks, split) in [(3, "1x3x1"), (4, "1x2x2")] {
        let out = dir.join(format!("resumed_on_{split}"));
        run(&s, &out, ranks, 1, Some(split), &["--restart", ck.to_str().unwrap()]);
        same(&whole, &out, &format!("drifting bar, 2x2x1 restarted on {split}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
