//! HJC concrete in the solver (issue 4): plate impact with its elastic precursor and crush
//! front, and spall by a reflected tensile pulse.

mod common;
use common::*;

/// hjc-48mpa (seed Table 5): longitudinal elastic speed sqrt((P_crush/mu_crush + 4G/3)/rho0).
fn c_elastic() -> f64 {
    ((16.0e6f64 / 0.001 + 4.0 / 3.0 * 14.86e9) / 2440.0).sqrt()
}

/// Rightmost position where `u` falls through `level` (linear interpolation).
fn front(x: &[f64], u: &[f64], level: f64) -> f64 {
    let i = (0..u.len() - 1).rev().find(|&i| u[i] >= level && u[i + 1] < level).unwrap();
    x[i] + (u[i] - level) / (u[i] - u[i + 1]) * (x[i + 1] - x[i])
}

fn assert_finite(sim: &cel3d::sim::Simulation) {
    for name in sim.field_names() {
        let v = field(sim, &name);
        assert!(v.iter().all(|x| x.is_finite()), "field {name} has a non-finite value");
    }
    let rho = field(sim, "material_density/concrete");
    let vf = field(sim, "volume_fraction/concrete");
    assert!(rho.iter().zip(&vf).all(|(r, f)| *f <= 0.0 || *r > 0.0), "negative concrete density");
}

#[test]
fn plate_impact_shows_elastic_precursor_and_crush_front() {
    let (mut sim, _) = scene_sim("scenes/verification/hjc_plate_impact.toml", 2, |s| s);
    let n = 210;
    let h = 0.105 / n as f64;
    let x: Vec<f64> = (0..n).map(|i| -0.005 + (i as f64 + 0.5) * h).collect();
    let e0 = sim.running("t").unwrap().initial.total_energy();
    // precursor particle velocity sigma_x / (rho0 c_L) at the elastic limit sigma_x = (K + 4G/3) mu_crush
    let c = c_elastic();
    let u_hel = (16.0e6 / 0.001 + 4.0 / 3.0 * 14.86e9) * 0.001 / (2440.0 * c);
    let (t1, t2) = (8.0e-6, 1.6e-5);
    sim.advance_to(t1, |_, _| true).unwrap();
    let u1 = field(&sim, "velocity_x");
    let (p1, c1) = (front(&x, &u1, 0.5 * u_hel), front(&x, &u1, 100.0));
    sim.advance_to(t2, |_, _| true).unwrap();
    assert_finite(&sim);
    let u2 = field(&sim, "velocity_x");
    let (p2, c2) = (front(&x, &u2, 0.5 * u_hel), front(&x, &u2, 100.0));
    // the precursor plateau, sampled 3 mm behind its front: ahead of the second (crushing-stage)
    // wave, which runs at sqrt((K_crush + 4G/3)/rho0) = 3327 m/s and is 7 mm behind by t2
    let i = x.iter().position(|&xi| xi > p2 - 0.003).unwrap();
    let u_pre = u2[i];
    let speed = (p2 - p1) / (t2 - t1);
    let crush = (c2 - c1) / (t2 - t1);
    let s = sim.running("t").unwrap();
    let de = (s.totals().total_energy() - e0 - s.energy_unbalanced_total()) / e0;
    println!(
        "plate impact 500 m/s: precursor {speed:.1} m/s (c_L {c:.1}, error {:.2}%), amplitude {u_pre:.3} m/s (expected \
         {u_hel:.3}), crush front at u = 100 m/s {crush:.1} m/s, {} cycles, energy balance {de:.2e}",
        100.0 * (speed / c - 1.0),
        s.cycle
    );
    // 2 %: the acceptance figure; the front is tracked at half amplitude at two times, so its
    // numerical spreading cancels to first order
    assert!((speed / c - 1.0).abs() < 0.02, "precursor speed {speed} vs {c}");
    // the crush front runs behind the precursor and slower, so the precursor plateau widens
    assert!(crush < 0.8 * c && p2 - c2 > p1 - c1 + 0.01, "crush front {crush} m/s");
    // 5 %: a sample of the plateau, two smeared fronts (about 1 mm each) away
    assert!((u_pre / u_hel - 1.0).abs() < 0.05, "precursor amplitude {u_pre} vs {u_hel}");
    // energy: conserved to round-off up to the remap's unbalanced kinetic energy (reported)
    assert!(de.abs() < 1e-9, "energy balance {de}");
}

#[test]
fn spall_fails_the_concrete_at_one_flyer_thickness_from_the_rear_face() {
    let (mut sim, spec) = scene_sim("scenes/verification/hjc_spall.toml", 2, |s| s);
    let n = 240;
    let h = 0.06 / n as f64;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
    let init = sim.running("t").unwrap().initial;
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    assert_finite(&sim);
    let d = field(&sim, "damage");
    let p = field(&sim, "material_pressure/concrete");
    // failed: D = 1 up to the remap's mass-weighted mixing of the damage with a neighbour's
    // (measured 2.3e-9 below 1 in the failed cell since the symplectic stress update); 1e-6
    // leaves a tension limit T (1 - D) of 2.6 Pa, nothing a cell could hold
    let failed: Vec<usize> = (0..n).filter(|&i| d[i] >= 1.0 - 1e-6).collect();
    assert!(!failed.is_empty(), "no cell reached D = 1 (max {})", d.iter().cloned().fold(0.0, f64::max));
    let xs: Vec<f64> = failed.iter().map(|&i| x[i]).collect();
    // the failed cells carry no tension (round-off of the unloading line allowed)
    for &i in &failed {
        assert!(p[i] >= -1e-6 * 2.55e6 - 1e-6, "tension {} Pa in failed cell {i}", p[i]);
    }
    // spall plane: a rectangular pulse of length 2 x 5 mm reaches full tension first at 5 mm
    // from the rear face (x = 47 mm); the pulse is elastic, and its numerical rise over a few
    // cells (0.25 mm) moves the plane by about a millimetre
    let xm = xs.iter().sum::<f64>() / xs.len() as f64;
    let s = sim.running("t").unwrap();
    let t = s.totals();
    let mass = (t.mass - init.mass) / init.mass;
    let de = (t.total_energy() - init.total_energy() - s.energy_unbalanced_total()) / init.total_energy();
    println!(
        "spall: failed cells {:?} at x = {:?} mm (expected 42 mm), pressure there {:?} Pa, {} cycles, mass {mass:.1e}, \
         energy balance {de:.2e} (remap unbalanced {:.2e} of the total)",
        failed,
        xs.iter().map(|v| (v * 1e4).round() / 10.0).collect::<Vec<_>>(),
        failed.iter().map(|&i| p[i]).collect::<Vec<_>>(),
        s.cycle,
        s.energy_unbalanced_total() / init.total_energy()
    );
    assert!((xm - 0.042).abs() < 1.5e-3, "spall plane at {xm}");
    assert!(failed.len() <= 4, "failure spread over {} cells", failed.len());
    // no damage outside the spall zone: the compressive pulse is elastic
    let far = (0..n).filter(|&i| (x[i] - xm).abs() > 3e-3).map(|i| d[i]).fold(0.0, f64::max);
    assert!(far < 0.05, "damage {far} away from the spall plane");
    assert!(mass.abs() < 1e-12);
    assert!(de.abs() < 1e-9, "energy balance {de}");
}

#[test]
fn plate_impact_3d_runs_without_nan_and_conserves() {
    let (mut sim, spec) = scene_sim("scenes/verification/hjc_plate_impact_3d.toml", 2, |s| s);
    let init = sim.running("t").unwrap().initial;
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    assert_finite(&sim);
    let s = sim.running("t").unwrap();
    let t = s.totals();
    let mass = (t.mass - init.mass) / init.mass;
    let de = (t.total_energy() - init.total_energy() - s.energy_unbalanced_total()) / init.total_energy();
    // closed box, void margins: nothing reaches the outer faces in 20 us, so z momentum is
    // conserved up to the round-off of the node sums
    let dp = (t.momentum[2] - init.momentum[2]) / init.momentum[2];
    let dmax = field(&sim, "damage").iter().cloned().fold(0.0, f64::max);
    println!(
        "3D plate impact: {} cycles, mass {mass:.1e}, z momentum {dp:.1e}, energy balance {de:.1e} (remap unbalanced \
         {:.2e} of the total), max damage {dmax:.3}",
        s.cycle,
        s.energy_unbalanced_total() / init.total_energy()
    );
    assert!(mass.abs() < 1e-12);
    assert!(dp.abs() < 1e-9, "z momentum {dp}");
    assert!(de.abs() < 1e-9, "energy balance {de}");
    assert!(dmax > 0.5, "the impact must damage the concrete (max D {dmax})");
}
