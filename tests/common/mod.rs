//! Helpers shared by the integration tests.
#![allow(dead_code)]

use cel3d::scene;
use cel3d::sim::Simulation;
use std::path::Path;

/// Loads a shipped scene, sets the thread count, initialises it.
pub fn scene_sim(rel: &str, threads: usize, edit: impl FnOnce(String) -> String) -> (Simulation, scene::RunSpec) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let (mut sim, spec) = scene::parse(&text, &path).unwrap();
    sim.threads = threads;
    sim.initialize().unwrap();
    (sim, spec)
}

/// Reads a cell field.
pub fn field(sim: &Simulation, name: &str) -> Vec<f64> {
    let n = sim.running("test").unwrap().grid.interior_cells();
    let mut v = vec![0.0; n];
    sim.read_field(name, &mut v).unwrap();
    v
}

/// Relative change.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}
