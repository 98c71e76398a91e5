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

/// A described (not initialised) cube [0, l]^3 m with `n` cells per axis, one ideal gas
/// (gamma 1.4) of unit density and specific energy `sie` everywhere, one thread.
pub fn gas_cube(n: usize, l: f64, sie: f64) -> Simulation {
    use cel3d::materials::Material;
    use cel3d::mesh::Axis;
    use cel3d::regions::Shape;
    use cel3d::sim::{Region, Thermo};
    let mut sim = Simulation::new();
    sim.threads = 1;
    for d in 0..3 {
        sim.set_axis(d, Axis::uniform(0.0, l, n).unwrap()).unwrap();
    }
    let gas = sim.add_material(Material::ideal_gas("gas", 1.4).unwrap()).unwrap();
    sim.add_region(Region {
        material: gas,
        shape: Shape::All,
        density: 1.0,
        thermo: Thermo::Sie(sie),
        velocity: [0.0; 3],
    })
    .unwrap();
    sim
}

/// A described handle on uniform axes of `cells` cells of `h` m (one thread) holding void
/// everywhere, moving at `velocity`, and the preset rebar-steel (not painted): returns it with
/// the (void, steel) material ids.
pub fn void_and_steel(cells: [usize; 3], h: f64, velocity: [f64; 3]) -> (Simulation, usize, usize) {
    use cel3d::materials::Material;
    use cel3d::mesh::Axis;
    use cel3d::regions::Shape;
    use cel3d::sim::{Region, Thermo};
    let mut s = Simulation::new();
    s.threads = 1;
    for (a, &n) in cells.iter().enumerate() {
        s.set_axis(a, Axis::uniform(0.0, n as f64 * h, n).unwrap()).unwrap();
    }
    let void = s.add_material(Material::void("void").unwrap()).unwrap();
    let steel = s.add_material(cel3d::presets::material("rebar-steel", "steel").unwrap()).unwrap();
    s.add_region(Region { material: void, shape: Shape::All, density: 0.0, thermo: Thermo::Sie(0.0), velocity })
        .unwrap();
    (s, void, steel)
}

/// (final length, foot diameter) of the quarter Taylor bar, from the steel volume fraction along
/// the axis column and along the first row on the wall.
pub fn taylor(sim: &cel3d::sim::Simulation) -> (f64, f64) {
    let g = &sim.running("t").unwrap().grid;
    let [nx, ny, _] = g.cells;
    let vf = field(sim, "volume_fraction/steel");
    let (dx, dz) = (g.width[0][2], g.width[2][2]);
    let len: f64 = (0..g.cells[2]).map(|k| vf[nx * ny * k]).sum::<f64>() * dz;
    let foot: f64 = 2.0 * (0..nx).map(|i| vf[i]).sum::<f64>() * dx;
    (len, foot)
}
