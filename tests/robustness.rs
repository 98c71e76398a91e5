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
