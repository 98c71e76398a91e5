//! Rebar particles coupled to the cells (issue 6 acceptance): a bar in void moving diagonally
//! for 50 cells, an axial pulse travelling along a bar, and a projectile striking a bar.

mod common;
use common::*;

use cel3d::kernels::halo::BoundaryKind;
use cel3d::rebar::Bar;
use cel3d::regions::Shape;
use cel3d::sim::{Region, Simulation, Thermo};

/// Void everywhere moving at `velocity`, one rebar-steel bar along z of diameter `d` through
/// the whole depth at (x0, y0), `n` x `n` x `nz` cells of `h`.
fn bar_in_void(n: usize, nz: usize, h: f64, x0: f64, d: f64, velocity: [f64; 3], eta: usize) -> Simulation {
    let (mut s, _, steel) = void_and_steel([n, n, nz], h, velocity);
    for a in 0..2 {
        for side in 0..2 {
            s.set_boundary(a, side, BoundaryKind::Outflow).unwrap();
        }
    }
    s.add_bar(Bar { start: [x0, x0, 0.0], end: [x0, x0, nz as f64 * h], diameter: d, material: steel, id: 1 }).unwrap();
    s.set_rebar_eta(eta).unwrap();
    s
}

/// A bar in void translating along the diagonal for 50 cells: every particle where x0 + v t
/// puts it (to round-off of the sums of steps), the rebar fraction sharp (mixed cells only
/// where the bar's surface cuts, full cells inside), mass to round-off and momentum to
/// round-off (nothing crosses a face).
#[test]
fn bar_in_void_moves_diagonally_for_50_cells_sharp_and_exact() {
    let (n, nz, h) = (48, 3, 0.01);
    let v = 1000.0 / 2f64.sqrt();
    let (x0, d) = (0.07, 0.03);
    let mut s = bar_in_void(n, nz, h, x0, d, [v, v, 0.0], 4);
    s.initialize().unwrap();
    let t0 = s.running("t").unwrap().totals();
    let p0 = s.running("t").unwrap().rebar.as_ref().unwrap().particles.clone();
    let t_end = 50.0 * h / 1000.0;
    let steps = s.advance_to(t_end, |_, _| true).unwrap();
    let solver = s.running("t").unwrap();
    let t = solver.time;
    let p = &solver.rebar.as_ref().unwrap().particles;
    let mut worst: f64 = 0.0;
    for i in 0..p.len() {
        for a in 0..3 {
            let want = p0.position[a][i] + if a < 2 { v * t } else { 0.0 };
            worst = worst.max((p.position[a][i] - want).abs());
        }
    }
    let t1 = solver.totals();
    println!("{} particles, {steps} steps, t = {t:.4e} s: worst position error {worst:.3e} m", p.len());
    // Round-off of `steps` additions of v dt to coordinates of 0.4 m (steps * 1e-16 * 0.5),
    // plus the bar's elastic response to round-off: the deposited density carries one
    // rounding, whose Mie-Grueneisen pressure rho0 c^2 eps drives the surface nodes by
    // eps c per step (measured: 1.0e-12 m/s after the first step, c = 4.6 km/s); summed
    // coherently over the run the velocity error is at most steps eps c and the position
    // error dt eps c steps^2 / 2 (1.7e-13 m here; the run gives about 6e-14 m)
    let dt = t / steps as f64;
    let c = 4.6e3;
    let elastic = 0.5 * dt * f64::EPSILON * c * (steps as f64).powi(2);
    assert!(worst < steps as f64 * 1e-16 * 0.5 + 1e-15 + elastic, "particles drift: {worst:e} m");
    assert!(rel(t1.mass, t0.mass).abs() < 1e-13, "mass {:e}", rel(t1.mass, t0.mass));
    let pm = t0.total_momentum();
    let pm1 = t1.total_momentum();
    for a in 0..3 {
        assert!((pm1[a] - pm[a]).abs() < 1e-12 * (pm[0].abs() + pm[1].abs()), "momentum {a}: {} -> {}", pm[a], pm1[a]);
    }
    // sharpness: a cell with rebar lies within the bar's radius plus the cell's half diagonal
    // plus the particles' half diagonal of the current axis; a cell whose every point is inside
    // the bar radius minus a particle's half diagonal is full
    let vf = field(&s, "volume_fraction/steel");
    let g = &solver.grid;
    let centre = [x0 + v * t, x0 + v * t];
    let (half_cell, half_p) = (h * 0.5 * 2f64.sqrt(), h / 4.0 * 0.5 * 2f64.sqrt());
    let (mut mixed, mut full) = (0, 0);
    for j in 0..n {
        for i in 0..n {
            let c = i + j * n;
            let x = [g.centre(0, i + 2), g.centre(1, j + 2)];
            let r = ((x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2)).sqrt();
            let f = vf[c];
            if f > 0.0 {
                assert!(r < 0.5 * d + half_cell + half_p, "rebar at r = {r:.4} m (cell {i},{j}), fraction {f:e}");
            }
            if r + half_cell < 0.5 * d - half_p {
                // 64 particles' volumes m / rho, each density carrying the rounding of one
                // update per step: at most steps * 64 * epsilon below 1
                let bound = steps as f64 * 64.0 * f64::EPSILON;
                assert!((f - 1.0).abs() < bound, "cell {i},{j} inside the bar holds fraction {f}");
                full += 1;
            } else if f > 0.0 && f < 1.0 - 1e-12 {
                mixed += 1;
            }
        }
    }
    println!("{full} full cells, {mixed} mixed cells per layer");
}

/// An axial pulse along a free bar in void: the kinetic-energy centroid of the pulse moves
/// at the bar wave speed sqrt(E / rho) within 3% (issue 6 acceptance). Rebar-steel: K = rho0
/// c0^2 = 166.3 GPa, G = 80 GPa, E = 9 K G / (3 K + G) = 206.7 GPa, c_bar = 5128 m/s. Quarter
/// model (the bar's axis on two symmetry planes), radius 4 cells, the pulse 20 cells long at
/// 10 m/s from the bar's end; the centroid measured between 40 and 100 us, once the pulse
/// has left the end (its length is 4 diameters, so the Pochhammer dispersion of its front
/// does not move the centroid beyond 1%).
#[test]
fn axial_pulse_travels_at_the_bar_wave_speed() {
    let h = 0.005;
    let (nx, ny) = (150, 6);
    let (mut s, void, steel) = void_and_steel([nx, ny, ny], h, [0.0; 3]);
    s.threads = 2;
    s.add_region(Region {
        material: void,
        shape: Shape::Box { lo: [0.0; 3], hi: [20.0 * h, ny as f64 * h, ny as f64 * h] },
        density: 0.0,
        thermo: Thermo::Sie(0.0),
        velocity: [10.0, 0.0, 0.0],
    })
    .unwrap();
    let r = 4.0 * h;
    s.add_bar(Bar {
        start: [0.0, 0.0, 0.0],
        end: [nx as f64 * h, 0.0, 0.0],
        diameter: 2.0 * r,
        material: steel,
        id: 0,
    })
    .unwrap();
    s.initialize().unwrap();
    let centroid = |s: &Simulation| {
        let p = &s.running("t").unwrap().rebar.as_ref().unwrap().particles;
        let (mut e, mut ex) = (0.0, 0.0);
        for n in 0..p.len() {
            let k = p.mass[n] * (0..3).map(|d| p.velocity[d][n].powi(2)).sum::<f64>();
            e += k;
            ex += k * p.position[0][n];
        }
        ex / e
    };
    let (t1, t2) = (40e-6, 100e-6);
    s.advance_to(t1, |_, _| true).unwrap();
    let x1 = centroid(&s);
    let steps = s.advance_to(t2, |_, _| true).unwrap();
    let x2 = centroid(&s);
    let speed = (x2 - x1) / (t2 - t1);
    let k = 7860.0 * 4600.0f64.powi(2);
    let e = 9.0 * k * 80e9 / (3.0 * k + 80e9);
    let c_bar = (e / 7860.0f64).sqrt();
    println!(
        "centroid {x1:.4} -> {x2:.4} m in {steps} steps: {speed:.0} m/s vs c_bar {c_bar:.0} m/s ({:+.2}%)",
        100.0 * (speed / c_bar - 1.0)
    );
    assert!((speed / c_bar - 1.0).abs() < 0.03, "pulse speed {speed} m/s vs {c_bar}");
}

/// A projectile strikes a bar embedded in concrete (scenes/rebar/projectile_strikes_bar.toml,
/// to 0.26 ms: the nose reaches the bar at 0.18 ms and pushes it on): after every step
/// the volume fractions of every cell sum to 1 within 1e-12 (so concrete never holds rebar
/// volume), the bar's mass is the particles' to round-off, and the fill's unpaid work is
/// negligible.
#[test]
fn projectile_strikes_bar_without_embedding() {
    let (mut sim, spec) = scene_sim("scenes/rebar/projectile_strikes_bar.toml", 2, |t| t);
    let names: Vec<String> = sim.materials.iter().map(|m| m.name.clone()).collect();
    let steel = names.iter().position(|n| n == "steel").unwrap();
    let bar_mass: f64 = sim.running("t").unwrap().rebar.as_ref().unwrap().particles.mass.iter().sum();
    let (mut worst_sum, mut worst_mass, mut steps, mut embedded) = (0.0f64, 0.0f64, 0, 0.0f64);
    while sim.running("t").unwrap().time < spec.end_time {
        sim.step(f64::INFINITY).unwrap();
        steps += 1;
        let s = sim.running("t").unwrap();
        let g = &s.grid;
        let mats = &s.fields.mats;
        let occ = &s.projectile.as_ref().unwrap().fraction;
        let mut m = 0.0;
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    let c = g.c(i, j, k);
                    let sum: f64 = mats.iter().map(|mf| mf.vf[c]).sum();
                    worst_sum = worst_sum.max((sum - 1.0).abs());
                    let f = mats[steel].vf[c];
                    m += f * mats[steel].density[c] * g.volume(i, j, k);
                    embedded = embedded.max(f + occ[c] - 1.0);
                }
            }
        }
        worst_mass = worst_mass.max((m / bar_mass - 1.0).abs());
    }
    let s = sim.running("t").unwrap();
    let rb = s.rebar.as_ref().unwrap();
    println!(
        "{steps} steps: worst |sum vf - 1| {worst_sum:.2e}, bar mass error {worst_mass:.2e}, \
         largest cell overlap of rebar and projectile {embedded:.3}, bar displaced {:.2} mm, \
         max plastic strain {:.3}, projectile at {:.1} m/s, unpaid fill work {:.3e} J",
        rb.max_displacement * 1e3,
        rb.max_plastic_strain,
        s.projectile.as_ref().unwrap().body.state.velocity[2],
        rb.exclusion_work
    );
    // The fill's p dV work is done by no force (the coupling's energy gap): it must stay a
    // negligible part of the energy the projectile brings (0.1% of the quarter model's
    // 31.25 kJ; it was 50 kJ, 160%, before the remap moved the bar's volume with its particles)
    let brought = 0.25 * 0.5 * 1.0 * 500.0f64.powi(2);
    assert!(rb.exclusion_work.abs() < 1e-3 * brought, "fill work {} J", rb.exclusion_work);
    assert!(worst_sum <= 1e-12, "fractions sum to 1 + {worst_sum:e}");
    // cells sum ~1e3 shares of particle mass: round-off well below 1e-12
    assert!(worst_mass < 1e-12, "bar mass in the cells off by {worst_mass:e}");
    // the nose (at 500 m/s, slowing) moves about 35 mm past the bar's first contact by 0.26 ms
    assert!(rb.max_displacement > 0.01, "the bar must be pushed (displacement {} m)", rb.max_displacement);
}

/// A Johnson-Cook bar carried by rebar particles (scenes/validation/taylor_42crmo4_particles.toml
/// at eta 2, 4,212 particles) strikes a rigid wall at 287 m/s and flows plastically (plastic
/// strain above 1 at the foot). Total energy is conserved to round-off over the 100 us: the
/// particles take as heat exactly the work the cells' Lagrangian phase did on the bar (pressure,
/// viscosity, deviatoric stress, hourglass), and the kinetic energy their momentum moves lose
/// (`particles::mixing_heat`). Before, the particles' own work from their averaged gradients
/// gained +4% of the energy and the moves lost 2.9% (eta 4, docs/VALIDATION.md "Rebar
/// particles"). Mass is exact (closed box).
#[test]
fn particle_taylor_bar_conserves_energy() {
    let (mut sim, spec) =
        scene_sim("scenes/validation/taylor_42crmo4_particles.toml", 2, |s| s.replace("eta = 4", "eta = 2"));
    let s0 = sim.running("t").unwrap();
    let (m0, e0) = (s0.initial.mass, s0.initial.total_energy());
    let steps = sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let s = sim.running("t").unwrap();
    let rb = s.rebar.as_ref().unwrap();
    let energy = (s.totals().total_energy() - s.energy_unbalanced_total()) / e0 - 1.0;
    let mass = rel(s.totals().mass, m0);
    let (len, foot) = taylor(&sim);
    println!(
        "{} particles, {steps} steps: energy error {energy:.2e}, mass error {mass:.2e}, largest plastic strain {:.2}, length {:.2} mm, foot {:.2} mm",
        rb.total,
        rb.max_plastic_strain,
        len * 1e3,
        foot * 1e3
    );
    assert!(rb.max_plastic_strain > 1.0, "the bar did not flow: {}", rb.max_plastic_strain);
    // round-off: 1,600 steps of sums over 4,300 cells and 4,116 particles
    assert!(energy.abs() < 1e-12, "energy error {energy:e}");
    assert!(mass.abs() < 1e-12, "mass error {mass:e}");
}

/// A bar painted with a velocity starts with its mass times that velocity: the particle Taylor
/// bar (eta 2), lifted two cells off the wall (whose nodes are held at rest and would take
/// the bottom half cell of the bar's mass out of the count), at initialisation holds momentum
/// -m v along z and kinetic energy m v^2 / 2, with m the particles' mass (to round-off). The
/// nodes just outside the painted cylinder hold part of the bar's mass; before they took the
/// particles' momentum they were left at rest, and the bar started with 13.9% too little
/// kinetic energy (eta 4), which made it 4.7% too long at the end (docs/VALIDATION.md, Rebar
/// particles).
#[test]
fn painted_bar_starts_with_its_mass_times_its_velocity() {
    let (sim, _) = scene_sim("scenes/validation/taylor_42crmo4_particles.toml", 2, |s| {
        s.replace("eta = 4", "eta = 2")
            .replace("base = [0.0, 0.0, 0.0]", "base = [0.0, 0.0, 0.0016]")
            .replace("start = [0.0, 0.0, 0.0]", "start = [0.0, 0.0, 0.0016]")
            .replace("end = [0.0, 0.0, 0.0324]", "end = [0.0, 0.0, 0.0332]")
            .replace("axis = [0.0, 0.0, 0.0324]", "axis = [0.0, 0.0, 0.0316]")
    });
    let s = sim.running("t").unwrap();
    let t = s.totals();
    let p = &s.rebar.as_ref().unwrap().particles;
    let m: f64 = p.mass.iter().sum();
    let v = 287.0;
    // the velocities against the cells' (nodes') mass; that mass against the particles' (the
    // deposit's round-off, as in the mapping tests)
    let dm = t.mass / m - 1.0;
    let (dp, de) = (t.momentum[2] / (-t.mass * v) - 1.0, t.kinetic_energy / (0.5 * t.mass * v * v) - 1.0);
    println!("bar mass {m:.6e} kg (cells {dm:.2e} off): momentum error {dp:.2e}, kinetic energy error {de:.2e}");
    // sums over 4,212 particles and ~2,000 nodes: round-off
    assert!(dm.abs() < 1e-12, "cell mass {} against the particles' {m}", t.mass);
    assert!(dp.abs() < 1e-12, "momentum {} against {}", t.momentum[2], -t.mass * v);
    assert!(de.abs() < 1e-12, "kinetic energy {} against {}", t.kinetic_energy, 0.5 * t.mass * v * v);
}

/// The particle-carried Taylor bar at eta 4 on 0.4 mm cells (0.1 mm particles, 261,468 in the
/// quarter) against the code-to-code reference the cell-carried bar meets at the same cells
/// (issue 3: length within 3% of 26.52 mm, foot within 5% of 11.15 mm).
#[test]
#[ignore = "long validation run (2,670 s on one thread): met since 2026-12-24 (length 26.37 mm, -0.6%; foot 10.90 mm, -2.2%; at 0.8 mm cells 26.62 / 10.31 mm, the cell-carried bar's 26.47 / 10.30)"]
fn particle_taylor_bar_final_shape() {
    let (mut sim, spec) = scene_sim("scenes/validation/taylor_42crmo4_particles.toml", 2, |s| {
        s.replace("cells = 10 }", "cells = 20 }").replace("cells = 43 }", "cells = 86 }")
    });
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let (len, foot) = taylor(&sim);
    println!("length {:.2} mm, foot {:.2} mm", len * 1e3, foot * 1e3);
    assert!((len / 0.02652 - 1.0).abs() < 0.03, "length {len}");
    assert!((foot / 0.01115 - 1.0).abs() < 0.05, "foot {foot}");
}
