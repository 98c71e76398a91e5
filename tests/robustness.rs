//! Unstable runs stop with an error naming cycle, time, cell, material and field; the handle is
//! poisoned and never writes fields afterwards. Output files read back as documented.

mod common;
use common::*;

use cel3d::error::Status;

#[test]
fn nan_state_is_reported_with_cell_and_field_and_poisons() {
    let (mut sim, _) = scene_sim("scenes/verification/sod.toml", 1, |s| s);
    sim.step(f64::INFINITY).unwrap();
    {
        let s = sim.solver.as_mut().unwrap();
        let c = s.grid.c(2 + 40, 2, 2);
        s.fields.mats[0].sie[c] = f64::NAN;
    }
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert_eq!(e.status, Status::ErrUnstable);
    for part in ["cycle 2", "cell (", "material 'gas'", "field '"] {
        assert!(e.message.contains(part), "message '{}' lacks '{part}'", e.message);
    }
    let again = sim.step(f64::INFINITY).unwrap_err();
    assert_eq!(again.status, Status::ErrPoisoned);
    let dir = std::env::temp_dir().join(format!("cel3d_poison_{}", std::process::id()));
    assert_eq!(sim.write_output(&dir).unwrap_err().status, Status::ErrPoisoned);
    assert!(!dir.join("fields_000002.h5").exists());
}

#[test]
fn collapsing_time_step_is_an_error() {
    // Sod's stable step shrinks by about a third once the shock forms; demanding that it never
    // falls below 0.99 of the first step must trip the collapse check.
    let (mut sim, spec) = scene_sim("scenes/verification/sod.toml", 1, |s| {
        s.replace("[run]", "[controls]\ndt_initial_fraction = 1.0\ndt_min_fraction = 0.99\n\n[run]")
    });
    let e = sim.advance_to(spec.end_time, |_, _| true).unwrap_err();
    assert_eq!(e.status, Status::ErrUnstable);
    assert!(e.message.contains("time step collapsed"), "{}", e.message);
}

#[cfg(feature = "hdf5")]
#[test]
fn output_reads_back_as_documented() {
    let (mut sim, spec) = scene_sim("scenes/verification/sod.toml", 1, |s| s);
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let dir = std::env::temp_dir().join(format!("cel3d_out_{}", std::process::id()));
    sim.write_output(&dir).unwrap();
    let cycle = sim.running("t").unwrap().cycle;
    let name = format!("fields_{cycle:06}.h5");
    let f = hdf5::File::open(dir.join(&name)).unwrap();
    let rho = f.dataset("cells/density").unwrap();
    assert_eq!(rho.shape(), vec![1, 1, 100]);
    let v: Vec<f64> = rho.read_raw().unwrap();
    assert_eq!(v, field(&sim, "density"));
    let t: f64 = f.attr("time").unwrap().read_scalar().unwrap();
    assert_eq!(t, sim.running("t").unwrap().time);
    let c: u64 = f.attr("cycle").unwrap().read_scalar().unwrap();
    assert_eq!(c, cycle);
    let x: Vec<f64> = f.dataset("mesh/x_nodes").unwrap().read_raw().unwrap();
    assert_eq!((x.len(), x[0], x[100]), (101, 0.0, 1.0));
    // every dataset the XDMF names exists in the file it names (relative path)
    let xmf = std::fs::read_to_string(dir.join("fields.xmf")).unwrap();
    let mut refs = 0;
    for item in xmf.split("Format=\"HDF\">").skip(1) {
        let path = item.split('<').next().unwrap();
        let (file, ds) = path.split_once(':').unwrap();
        assert_eq!(file, name);
        assert!(f.dataset(ds.trim_start_matches('/')).is_ok(), "missing {ds}");
        refs += 1;
    }
    assert_eq!(refs, 3 + sim.field_names().len());
    let csv = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1 + cycle as usize);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cycles"], cycle);
    assert!(summary["mass_relative_error"].as_f64().unwrap().abs() < 1e-12);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A grid of nothing but void has no stable step of its own: an uncapped step is refused as an
/// argument error naming the control to set (the handle stays usable), a capped one runs.
#[test]
fn void_only_grid_needs_a_step_cap() {
    let text = r#"
[grid]
x = { lo = 0.0, hi = 1.0, cells = 4 }
y = { lo = 0.0, hi = 1.0, cells = 4 }
z = { lo = 0.0, hi = 1.0, cells = 4 }
[[materials]]
name = "vacuum"
model = "void"
[[regions]]
material = "vacuum"
shape = "all"
[run]
end_time = 1.0
"#;
    let (mut sim, _) = cel3d::scene::parse(text, std::path::Path::new("void.toml")).unwrap();
    sim.initialize().unwrap();
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert_eq!(e.status, cel3d::error::Status::ErrArg, "{}", e.message);
    assert!(e.message.contains("dt_max") && e.message.contains("no mass"), "{}", e.message);
    assert_eq!(sim.step(1e-3).unwrap(), 1e-3);
}

/// Issue 8 acceptance: a scene built to go unstable (CFL 5 from the first cycle) stops within a
/// few cycles with an error naming cycle, time, cell, material and field; the runner exits
/// non-zero and writes no field file of the bad state.
#[test]
fn cfl5_scene_stops_with_a_named_error() {
    let dir = std::env::temp_dir().join(format!("cel3d_cfl5_{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cel3d"))
        .args(["run", "scenes/hard_cases/unstable_cfl5.toml", "--quiet", "--threads", "1", "--out"])
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "the CFL 5 run must fail: {err}");
    let cycle: u64 = err
        .split("unstable at cycle ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no cycle in: {err}"));
    assert!(cycle <= 3, "went unstable only at cycle {cycle}");
    for part in ["(t = ", "cell (", "material 'gas'", "field '"] {
        assert!(err.contains(part), "message lacks '{part}': {err}");
    }
    let written = std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0);
    assert_eq!(written, 0, "nothing may be written for a run that failed before its first output");

    // Stepping into the instability gradually (first step at the stable limit, then the growth
    // limit): the outputs of the good cycles stay, finite, and the poisoned handle writes none.
    let (mut sim, _) = scene_sim("scenes/hard_cases/unstable_cfl5.toml", 1, |s| {
        s.replace("dt_initial_fraction = 1.0", "dt_initial_fraction = 0.2")
    });
    let mut last_good = 0;
    let e = loop {
        match sim.step(f64::INFINITY) {
            Ok(_) => {
                sim.write_output(&dir).unwrap();
                last_good = sim.running("t").unwrap().cycle;
                assert!(field(&sim, "density").iter().all(|v| v.is_finite()));
            }
            Err(e) => break e,
        }
        assert!(last_good < 40, "no instability in 40 cycles at CFL 5");
    };
    assert_eq!(e.status, Status::ErrUnstable, "{e}");
    assert!(e.message.contains(&format!("cycle {}", last_good + 1)), "{e}");
    assert_eq!(sim.write_output(&dir).unwrap_err().status, Status::ErrPoisoned);
    assert!(!dir.join(cel3d::io::field_file_name(last_good + 1)).exists());
    #[cfg(feature = "hdf5")]
    assert!(dir.join(cel3d::io::field_file_name(last_good)).exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 8: two handles stepping concurrently in two host threads give the same bits as each
/// run alone (each handle owns its pool and state; nothing global is shared).
#[test]
fn two_handles_in_two_threads_match_runs_alone() {
    fn run(scene: &'static str, cycles: u64) -> Vec<u8> {
        let (mut sim, _) = scene_sim(scene, 1, |s| s);
        for _ in 0..cycles {
            sim.step(f64::INFINITY).unwrap();
        }
        sim.wall_seconds = 0.0;
        sim.solver.as_mut().unwrap().timers = [0.0; cel3d::driver::KERNELS.len()];
        cel3d::checkpoint::encode(&sim).unwrap()
    }
    let cases = [("scenes/validation/taylor_42crmo4.toml", 60), ("scenes/verification/sod.toml", 200)];
    let alone: Vec<Vec<u8>> = cases.iter().map(|&(s, n)| run(s, n)).collect();
    let together: Vec<Vec<u8>> = std::thread::scope(|sc| {
        let hs: Vec<_> = cases.iter().map(|&(s, n)| sc.spawn(move || run(s, n))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((a, b), (scene, _)) in alone.iter().zip(&together).zip(cases) {
        assert!(a == b, "{scene}: concurrent run differs from the run alone");
    }
}

/// Issue 8: a grid that does not fit fails with a clear error before anything is allocated
/// (the check uses the fields' bytes per cell against the budget or the available memory), and
/// the handle stays in the describing state, usable.
#[test]
fn oversized_grids_fail_before_allocating() {
    let make = |cells: usize, limit: usize| {
        let mut sim = gas_cube(cells, 1.0, 1.0);
        sim.memory_limit = limit;
        sim
    };
    // 20000^3 cells: about 8e12 cells, far beyond this (or any) machine
    let mut huge = make(20_000, 0);
    let e = huge.initialize().unwrap_err();
    assert_eq!(e.status, Status::ErrMemory, "{e}");
    assert!(e.message.contains("MiB"), "{e}");
    assert_eq!(huge.phase, cel3d::sim::Phase::Describing);
    // a budget: 32^3 needs a few MiB, refused under 1 MiB, accepted with 64 MiB
    let e = make(32, 1 << 20).initialize().unwrap_err();
    assert_eq!(e.status, Status::ErrMemory, "{e}");
    make(32, 64 << 20).initialize().unwrap();
}

/// Issue 10: before each remap sweep the material ghosts, and before each momentum sweep the
/// node velocities' ghosts, are refreshed only across the faces normal to the sweep
/// (`Solver::halo_materials`, `Solver::remap`). A run in which those ghosts are all set to NaN
/// before each such refresh, and the material ghosts after each remap (`poison_stale_ghosts`),
/// gives the same bits as an ordinary run, so no kernel reads a ghost that was not refreshed
/// for it. Cases: the Forrestal shot (projectile on two symmetry planes, outflow faces), the
/// yawed shot (one symmetry plane, the body off the axis), the projectile striking a bar
/// (rebar particles), the Taylor bar (solid, void, symmetry) and Noh (gas, inflow through
/// outflow faces), each coarsened.
#[test]
fn no_kernel_reads_stale_ghosts() {
    fn run(rel: &str, cell: Option<f64>, cycles: u64, poison: bool) -> Vec<u64> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
        // Noh coarsened to 16^3 (gas, symmetry and outflow faces)
        let text = std::fs::read_to_string(&path).unwrap().replace("cells = 64", "cells = 16");
        let (mut sim, _) = cel3d::scene::parse_scaled(&text, &path, cell).unwrap();
        sim.threads = 1;
        sim.initialize().unwrap();
        sim.solver.as_mut().unwrap().poison_stale_ghosts(poison);
        for _ in 0..cycles {
            sim.step(f64::INFINITY).unwrap();
        }
        // every cell field of the interior (a checkpoint would hold the ghosts too) and the
        // totals with the projectile's share, bit for bit
        let mut bits = Vec::new();
        for name in sim.field_names() {
            bits.extend(field(&sim, &name).iter().map(|v| v.to_bits()));
        }
        let t = sim.solver.as_ref().unwrap().totals();
        let scalars = [t.mass, t.internal_energy, t.kinetic_energy, t.projectile_kinetic_energy];
        bits.extend(scalars.iter().chain(&t.momentum).chain(&t.projectile_momentum).map(|v| v.to_bits()));
        bits
    }
    let cases = [
        ("scenes/forrestal2003/v378.6.toml", Some(0.032), 60),
        ("scenes/hard_cases/yaw5.toml", Some(0.032), 40),
        ("scenes/rebar/projectile_strikes_bar.toml", Some(0.01), 40),
        ("scenes/validation/taylor_42crmo4.toml", None, 60),
        ("scenes/verification/noh.toml", None, 60),
    ];
    for (scene, cell, cycles) in cases {
        let plain = run(scene, cell, cycles, false);
        let poisoned = run(scene, cell, cycles, true);
        assert!(plain == poisoned, "{scene}: a run with NaN in its unrefreshed ghosts differs");
    }
}
