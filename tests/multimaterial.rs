//! Mixed cells of this issue (gases and void): per-material mass conservation through the fuzzy
//! remap, volume fractions that stay in [0, 1] and sum to 1, void that stays empty, and energy
//! conservation (exact but for the counted part the remap could not return, see DESIGN.md).

mod common;
use common::*;

use cel3d::materials::Material;
use cel3d::mesh::Axis;
use cel3d::regions::Shape;
use cel3d::sim::{Region, Simulation, Thermo};

fn material_mass(sim: &Simulation, name: &str) -> f64 {
    let s = sim.running("t").unwrap();
    let g = &s.grid;
    let f = field(sim, &format!("volume_fraction/{name}"));
    let rho = field(sim, &format!("material_density/{name}"));
    let v: f64 = g.width[0][3] * g.width[1][3] * g.width[2][3]; // uniform grids only
    f.iter().zip(&rho).map(|(a, b)| a * b * v).sum()
}

fn check_fractions(sim: &Simulation, names: &[&str]) {
    let fr: Vec<Vec<f64>> = names.iter().map(|n| field(sim, &format!("volume_fraction/{n}"))).collect();
    for c in 0..fr[0].len() {
        let mut sum = 0.0;
        for f in &fr {
            assert!((-1e-12..=1.0 + 1e-12).contains(&f[c]), "fraction {} out of [0,1] at {c}", f[c]);
            sum += f[c];
        }
        // each sweep's fractions sum to 1 up to the round-off of ~3 divisions per material
        assert!((sum - 1.0).abs() <= 1e-12, "fractions sum to {sum} at cell {c}");
    }
}

#[test]
fn gas_ball_expanding_into_void() {
    let mut s = Simulation::new();
    s.threads = 2;
    for d in 0..3 {
        s.set_axis(d, Axis::uniform(0.0, 1.0, 24).unwrap()).unwrap();
    }
    let gas = s.add_material(Material::ideal_gas("gas", 1.4).unwrap()).unwrap();
    s.add_material(Material::void("vacuum").unwrap()).unwrap();
    s.add_region(Region {
        material: gas,
        shape: Shape::Sphere { centre: [0.0; 3], radius: 0.4 },
        density: 1.0,
        thermo: Thermo::Pressure(1.0),
        velocity: [0.0; 3],
    })
    .unwrap();
    s.initialize().unwrap();
    let m0 = material_mass(&s, "gas");
    let e0 = s.running("t").unwrap().initial.total_energy();
    s.advance_to(0.3, |_, _| true).unwrap();
    let sol = s.running("t").unwrap();
    let t = sol.totals();
    let m1 = material_mass(&s, "gas");
    println!(
        "gas into void: {} cycles, gas mass error {:.2e}, energy error {:.2e}, unbalanced {:.2e}",
        sol.cycle,
        rel(m1, m0),
        rel(t.total_energy(), e0),
        sol.energy_unbalanced_total() / e0
    );
    assert!(rel(m1, m0).abs() <= 1e-12, "gas mass not conserved");
    // The unbalanced part is energy the remap created (counted); the rest is round-off.
    assert!(
        (t.total_energy() - sol.energy_unbalanced_total() - e0).abs() <= 1e-10 * e0,
        "energy {} vs {}",
        t.total_energy(),
        e0
    );
    check_fractions(&s, &["gas", "vacuum"]);
    // the gas has expanded: some cells outside the initial ball now hold gas
    let f = field(&s, "volume_fraction/gas");
    assert!(f.iter().filter(|&&v| v > 0.0).count() > 24 * 24 * 24 / 8);
    let p = field(&s, "pressure");
    let fv = field(&s, "volume_fraction/vacuum");
    for c in 0..p.len() {
        if fv[c] == 1.0 {
            assert_eq!(p[c], 0.0, "pure void cell with pressure");
        }
    }
}

#[test]
fn two_gas_shock_tube_conserves_each_material() {
    for priority in [0, 1] {
        let mut s = Simulation::new();
        let n = 100;
        let h = 1.0 / n as f64;
        s.set_axis(0, Axis::uniform(0.0, 1.0, n).unwrap()).unwrap();
        s.set_axis(1, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
        s.set_axis(2, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
        let heavy = s.add_material(Material::ideal_gas("heavy", 1.4).unwrap()).unwrap();
        let light = s.add_material(Material::ideal_gas("light", 1.67).unwrap()).unwrap();
        s.set_priority(light, priority).unwrap();
        s.add_region(Region {
            material: light,
            shape: Shape::All,
            density: 0.125,
            thermo: Thermo::Pressure(0.1),
            velocity: [0.0; 3],
        })
        .unwrap();
        s.add_region(Region {
            material: heavy,
            shape: Shape::Box { lo: [0.0; 3], hi: [0.5, h, h] },
            density: 1.0,
            thermo: Thermo::Pressure(1.0),
            velocity: [0.0; 3],
        })
        .unwrap();
        s.initialize().unwrap();
        let (mh, ml) = (material_mass(&s, "heavy"), material_mass(&s, "light"));
        s.advance_to(0.2, |_, _| true).unwrap();
        let (mh1, ml1) = (material_mass(&s, "heavy"), material_mass(&s, "light"));
        println!("priority {priority}: heavy mass error {:.2e}, light {:.2e}", rel(mh1, mh), rel(ml1, ml));
        assert!(rel(mh1, mh).abs() <= 1e-12 && rel(ml1, ml).abs() <= 1e-12);
        check_fractions(&s, &["heavy", "light"]);
        // the contact moved right (u* = 0.93 for the Sod-like states): heavy gas crossed x = 0.5
        let f = field(&s, "volume_fraction/heavy");
        assert!(f[55] > 0.5, "heavy fraction at x = 0.555 is {}", f[55]);
    }
}
