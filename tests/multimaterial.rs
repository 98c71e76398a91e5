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
    // a cell with no gas at all has no pressure (a void fraction that reads 1.0 may still hold
    // a gas trace of 1e-17, whose share of the pressure is its own)
    let p = field(&s, "pressure");
    for c in 0..p.len() {
        if f[c] == 0.0 {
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

/// Issue 3's two-material shock tube at one resolution (see [`two_material_tube`]).
struct Tube {
    /// L1 density error against the exact cell averages.
    l1: f64,
    /// Contact position from the left gas's volume, m.
    contact_volume: f64,
    /// Contact position from the half crossing of the left gas's fraction, m.
    contact_half: f64,
    /// Exact contact position, m.
    contact_exact: f64,
    /// Largest |p - p*| within 0.05 of the exact contact (10 cells at 200), over the shock's
    /// jump p* - p_r.
    contact_pressure: f64,
    /// Largest |p - p*| over the star region (rarefaction tail to shock, 4 cells clear of
    /// each), over the same jump.
    star_pressure: f64,
    cycles: u64,
}

/// Issue 3's two-material shock tube at `n` cells: left ideal gas gamma 1.4 (rho 1, p 1), right
/// gamma 1.667 (rho 0.01, p 0.01), interface at 0.5, t = 0.15, against the exact two-gamma
/// solution (`verify::sample_two`); masses to 1e-12 and fractions checked on the way.
fn two_material_tube(n: usize, relax: bool) -> Tube {
    use cel3d::verify::{Primitive, cell_average, sample_two, star_two};
    let (gl, gr, t) = (1.4, 1.667, 0.15);
    let (l, r) = (Primitive { rho: 1.0, u: 0.0, p: 1.0 }, Primitive { rho: 0.01, u: 0.0, p: 0.01 });
    let mut s = Simulation::new();
    let h = 1.0 / n as f64;
    s.set_axis(0, Axis::uniform(0.0, 1.0, n).unwrap()).unwrap();
    s.set_axis(1, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
    s.set_axis(2, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
    s.set_control("pressure_relaxation", if relax { 1.0 } else { 0.0 }).unwrap();
    let left = s.add_material(Material::ideal_gas("left", gl).unwrap()).unwrap();
    let right = s.add_material(Material::ideal_gas("right", gr).unwrap()).unwrap();
    for (m, state, lo, hi) in [(right, r, 0.5, 1.0), (left, l, 0.0, 0.5)] {
        s.add_region(Region {
            material: m,
            shape: Shape::Box { lo: [lo, 0.0, 0.0], hi: [hi, h, h] },
            density: state.rho,
            thermo: Thermo::Pressure(state.p),
            velocity: [0.0; 3],
        })
        .unwrap();
    }
    s.initialize().unwrap();
    let (ml, mr) = (material_mass(&s, "left"), material_mass(&s, "right"));
    s.advance_to(t, |_, _| true).unwrap();
    assert!(rel(material_mass(&s, "left"), ml).abs() <= 1e-12 && rel(material_mass(&s, "right"), mr).abs() <= 1e-12);
    check_fractions(&s, &["left", "right"]);
    let rho = field(&s, "density");
    let p = field(&s, "pressure");
    let fl = field(&s, "volume_fraction/left");
    let x = |i: usize| (i as f64 + 0.5) * h;
    let l1 = (0..n)
        .map(|i| {
            let exact = cell_average(|x| sample_two(l, gl, r, gr, (x - 0.5) / t).rho, i as f64 * h, (i + 1) as f64 * h);
            (rho[i] - exact).abs()
        })
        .sum::<f64>()
        / n as f64;
    let (ps, us) = star_two(l, gl, r, gr);
    let contact_exact = 0.5 + us * t;
    let i = (0..n - 1).find(|&i| fl[i] >= 0.5 && fl[i + 1] < 0.5).unwrap();
    // star region: from the rarefaction tail to the shock (each side's own gamma)
    let cl = (gl * l.p / l.rho).sqrt();
    let tail = 0.5 + t * (us - cl * (ps / l.p).powf((gl - 1.0) / (2.0 * gl)));
    let post = sample_two(l, gl, r, gr, us + 1e-9);
    let shock = 0.5 + t * post.rho * us / (post.rho - r.rho);
    let deviation = |keep: &dyn Fn(f64) -> bool| {
        (0..n).filter(|&i| keep(x(i))).map(|i| (p[i] - ps).abs()).fold(0.0, f64::max) / (ps - r.p)
    };
    Tube {
        l1,
        contact_volume: fl.iter().sum::<f64>() * h,
        contact_half: x(i) + (fl[i] - 0.5) / (fl[i] - fl[i + 1]) * h,
        contact_exact,
        contact_pressure: deviation(&|x| (x - contact_exact).abs() <= 0.05),
        star_pressure: deviation(&|x| x > tail + 4.0 * h && x < shock - 4.0 * h),
        cycles: s.running("t").unwrap().cycle,
    }
}

/// Issue 3 acceptance: at 200 cells the contact is within 1 cell of the exact position (both
/// measures: the left gas's volume and the half crossing of its fraction), and the pressure
/// across the contact (within 0.05 of it, 10 cells) stays within 2% of the shock's jump of the exact
/// p* (`verify::star_two`). The L1 density error is reported at 100, 200 and 400 cells
/// (docs/VALIDATION.md) and must fall with refinement (only a decrease is asserted: the order
/// at a contact and a shock is below 1). With the pressure relaxation switched off (the
/// equal-strain closure alone) the same figures are printed for comparison.
#[test]
fn two_material_shock_tube_against_the_exact_solution() {
    for relax in [true, false] {
        let mut l1s = vec![];
        for n in [100, 200, 400] {
            let t = two_material_tube(n, relax);
            let h = 1.0 / n as f64;
            println!(
                "relaxation {relax}, {n} cells: L1 density {:.5}; contact {:.5} (volume) {:.5} (half crossing), exact {:.5}: {:+.2} / {:+.2} cells; pressure within 0.05 of the contact {:.2}%, over the star region {:.2}% of the jump; {} cycles",
                t.l1,
                t.contact_volume,
                t.contact_half,
                t.contact_exact,
                (t.contact_volume - t.contact_exact) / h,
                (t.contact_half - t.contact_exact) / h,
                100.0 * t.contact_pressure,
                100.0 * t.star_pressure,
                t.cycles
            );
            if relax && n == 200 {
                let (xe, xv, xh) = (t.contact_exact, t.contact_volume, t.contact_half);
                assert!((xv - xe).abs() <= h && (xh - xe).abs() <= h, "contact {xv} / {xh} against {xe}");
                assert!(t.contact_pressure <= 0.02, "pressure deviation {} of the jump", t.contact_pressure);
            }
            l1s.push(t.l1);
        }
        if relax {
            assert!(l1s[1] < l1s[0] && l1s[2] < l1s[1], "L1 {l1s:?}");
        }
    }
}
