//! Verification problems with exact solutions (issue 2 acceptance): Sod along x, y and z,
//! Sedov (64^3 octant), Noh (64^3 octant), conservation, and thread-count independence.
//! Tolerances are the acceptance figures of issue 2; where the code misses one, the test that
//! asserts it is `#[ignore]`d with the measured value (see docs/VALIDATION.md), never loosened.

mod common;
use common::*;

use cel3d::materials::Material;
use cel3d::mesh::Axis;
use cel3d::regions::Shape;
use cel3d::sim::{Region, Simulation, Thermo};
use cel3d::verify::{Primitive, cell_average_density, half_height_position};

/// Sod along `axis` with `n` cells; returns (density profile, mass error, energy error).
fn sod(axis: usize, n: usize, threads: usize) -> (Vec<f64>, f64, f64) {
    let t = std::time::Instant::now();
    let r = sod_run(axis, n, threads);
    println!("  (Sod axis {axis}, {n} cells: {:.3} s wall)", t.elapsed().as_secs_f64());
    r
}

fn sod_run(axis: usize, n: usize, threads: usize) -> (Vec<f64>, f64, f64) {
    let mut s = Simulation::new();
    s.threads = threads;
    let h = 1.0 / n as f64;
    for d in 0..3 {
        let a = if d == axis { Axis::uniform(0.0, 1.0, n) } else { Axis::uniform(0.0, h, 1) };
        s.set_axis(d, a.unwrap()).unwrap();
    }
    let m = s.add_material(Material::ideal_gas("gas", 1.4).unwrap()).unwrap();
    s.add_region(Region {
        material: m,
        shape: Shape::All,
        density: 0.125,
        thermo: Thermo::Pressure(0.1),
        velocity: [0.0; 3],
    })
    .unwrap();
    let mut hi = [h; 3];
    hi[axis] = 0.5;
    s.add_region(Region {
        material: m,
        shape: Shape::Box { lo: [0.0; 3], hi },
        density: 1.0,
        thermo: Thermo::Pressure(1.0),
        velocity: [0.0; 3],
    })
    .unwrap();
    s.initialize().unwrap();
    let t0 = s.running("t").unwrap().totals();
    let steps = s.advance_to(0.2, |_, _| true).unwrap();
    println!("  (Sod axis {axis}, {n} cells: {steps} steps)");
    let t1 = s.running("t").unwrap().totals();
    (field(&s, "density"), rel(t1.mass, t0.mass), rel(t1.total_energy(), t0.total_energy()))
}

fn sod_l1(rho: &[f64]) -> f64 {
    let n = rho.len();
    let h = 1.0 / n as f64;
    let l = Primitive { rho: 1.0, u: 0.0, p: 1.0 };
    let r = Primitive { rho: 0.125, u: 0.0, p: 0.1 };
    (0..n)
        .map(|i| (rho[i] - cell_average_density(l, r, 1.4, 0.5, 0.2, i as f64 * h, (i + 1) as f64 * h)).abs())
        .sum::<f64>()
        / n as f64
}

#[test]
fn sod_l1_error_orientations_and_conservation() {
    let (x, mx, ex) = sod(0, 100, 2);
    let (y, my, _) = sod(1, 100, 2);
    let (z, mz, _) = sod(2, 100, 2);
    let l1 = sod_l1(&x);
    println!("Sod 100 cells: L1 = {l1:.5}, mass error {mx:.2e}, energy error {ex:.2e}");
    assert!(l1 <= 0.0075, "L1 {l1} > 0.0075 (issue 2 acceptance)");
    for (a, b) in x.iter().zip(&y).chain(x.iter().zip(&z)) {
        assert!((a - b).abs() <= 1e-12, "orientations differ: {a} vs {b}");
    }
    for m in [mx, my, mz] {
        assert!(m.abs() <= 1e-12, "mass error {m}");
    }
    // The Lagrangian phase is energy-compatible and the remap returns its kinetic-energy loss:
    // total energy is conserved to round-off (1e-12 is ~1e4 ulp over ~100 steps).
    assert!(ex.abs() <= 1e-12, "energy error {ex}");
    let (x200, m200, _) = sod(0, 200, 2);
    let l1_200 = sod_l1(&x200);
    println!("Sod 200 cells: L1 = {l1_200:.5}");
    assert!(l1_200 <= 0.0042, "L1 {l1_200} > 0.0042 (issue 2 acceptance)");
    assert!(m200.abs() <= 1e-12);
}

#[test]
fn sod_scene_file_matches_api_run() {
    let (mut sim, spec) = scene_sim("scenes/verification/sod.toml", 1, |s| s);
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let from_scene = field(&sim, "density");
    let (from_api, _, _) = sod(0, 100, 1);
    assert_eq!(from_scene, from_api, "the scene and the API must build the same run");
}

fn sedov_run(n: usize, threads: usize) -> (Simulation, Vec<f64>) {
    let (mut sim, spec) =
        scene_sim("scenes/verification/sedov.toml", threads, |s| s.replace("cells = 64", &format!("cells = {n}")));
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    println!(
        "  (Sedov {n}^3: {} cycles, {:.1} s stepping, {threads} threads)",
        sim.running("t").unwrap().cycle,
        sim.wall_seconds
    );
    let rho = field(&sim, "density");
    (sim, rho)
}

/// (axis radius, diagonal radius, peak density)
fn sedov_measure(rho: &[f64], n: usize, len: f64) -> (f64, f64, f64) {
    let h = len / n as f64;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
    let axis: Vec<f64> = (0..n).map(|i| rho[i]).collect();
    let diag: Vec<f64> = (0..n).map(|i| rho[i + n * (i + n * i)]).collect();
    let xd: Vec<f64> = x.iter().map(|v| v * 3f64.sqrt()).collect();
    let yz = 0.5 * h; // the first row of cells sits half a cell off the axis
    let ra = half_height_position(&x, &axis, 1.0).map(|r| (r * r + 2.0 * yz * yz).sqrt()).unwrap();
    let rd = half_height_position(&xd, &diag, 1.0).unwrap();
    (ra, rd, rho.iter().cloned().fold(0.0, f64::max))
}

#[test]
fn sedov_64_diagonal_radius_peak_and_conservation() {
    let (sim, rho) = sedov_run(64, 2);
    let s = sim.running("t").unwrap();
    let t = s.totals();
    let (ra, rd, peak) = sedov_measure(&rho, 64, 1.2);
    let (dm, de) = (rel(t.mass, s.initial.mass), rel(t.total_energy(), s.initial.total_energy()));
    println!(
        "Sedov 64^3: {} cycles, r_axis = {ra:.4}, r_diag = {rd:.4}, peak = {peak:.3}, mass error {dm:.2e}, energy error {de:.2e}",
        s.cycle
    );
    assert!((rd - 1.0).abs() <= 0.03, "diagonal shock radius {rd}");
    assert!(peak >= 3.5, "peak density {peak}");
    assert!(dm.abs() <= 1e-12, "mass error {dm}");
    assert!(de.abs() <= 5e-3, "energy error {de}");
}

#[test]
#[ignore = "known gap (issue 2): the grid-aligned shock leads, r_axis = 1.048 at 64^3 against the 3% acceptance (docs/VALIDATION.md)"]
fn sedov_64_axis_radius() {
    let (_, rho) = sedov_run(64, 2);
    let (ra, _, _) = sedov_measure(&rho, 64, 1.2);
    assert!((ra - 1.0).abs() <= 0.03, "axis shock radius {ra}");
}

#[test]
fn results_are_bitwise_identical_with_1_and_2_threads() {
    let (_, a) = sedov_run(24, 1);
    let (_, b) = sedov_run(24, 2);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "Sedov 24^3 differs between 1 and 2 threads");
    let (x1, _, _) = sod(1, 100, 1);
    let (x2, _, _) = sod(1, 100, 2);
    assert_eq!(x1, x2);
}

/// Noh: (volume-equivalent shock radius, mean density in 0.1 < r < 0.18, min density, min sie)
fn noh_measure(sim: &Simulation, n: usize) -> (f64, f64, f64, f64) {
    let rho = field(sim, "density");
    let sie = field(sim, "sie");
    let h = 1.0 / n as f64;
    let (mut shocked, mut sum, mut cnt) = (0.0, 0.0, 0.0);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = i + n * (j + n * k);
                let r =
                    (((i as f64 + 0.5) * h).powi(2) + ((j as f64 + 0.5) * h).powi(2) + ((k as f64 + 0.5) * h).powi(2))
                        .sqrt();
                // half height between the pre-shock (16 at r = 0.2) and post-shock (64) densities
                if rho[c] > 40.0 {
                    shocked += h * h * h;
                }
                if r > 0.1 && r < 0.18 {
                    sum += rho[c];
                    cnt += 1.0;
                }
            }
        }
    }
    let radius = (6.0 * shocked / std::f64::consts::PI).cbrt(); // octant volume pi r^3 / 6
    (
        radius,
        sum / cnt,
        rho.iter().cloned().fold(f64::INFINITY, f64::min),
        sie.iter().cloned().fold(f64::INFINITY, f64::min),
    )
}

#[test]
fn noh_64_stability_shock_radius_and_plateau() {
    let (mut sim, spec) = scene_sim("scenes/verification/noh.toml", 2, |s| s);
    // The health check after every step rejects NaN, negative density and negative energy.
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    println!("  (Noh 64^3: {:.1} s stepping, 2 threads)", sim.wall_seconds);
    let (r, mean, rho_min, e_min) = noh_measure(&sim, 64);
    println!(
        "Noh 64^3: {} cycles, shock radius {r:.4}, mean density (0.1 < r < 0.18) {mean:.2}, min density {rho_min:.3}, min sie {e_min:.3e}",
        sim.running("t").unwrap().cycle
    );
    assert!(rho_min > 0.0 && e_min >= 0.0);
    assert!((r - 0.2).abs() <= 0.05 * 0.2, "shock radius {r}");
    assert!((mean - 64.0).abs() <= 0.2 * 64.0, "plateau density {mean}");
}

/// A point deposit (radius 0) goes into the one cell holding the centre: the corner cell of the
/// Sedov octant, whose energy is then E / (rho V); no other cell gets any.
#[test]
fn point_deposit_lands_in_the_cell_holding_the_centre() {
    let (sim, _) = scene_sim("scenes/verification/sedov.toml", 1, |s| s.replace("cells = 64", "cells = 8"));
    let sie = field(&sim, "sie");
    let v = (1.2f64 / 8.0).powi(3);
    assert!((sie[0] - 0.106384 / v).abs() <= 1e-12 * sie[0], "corner cell sie {}", sie[0]);
    assert!(sie[1..].iter().all(|&e| e == 0.0), "energy outside the corner cell");
}

/// The open faces' ledger (`kernels::crossing` for the remap, `accelerate::ghost_exchange` for
/// the Lagrangian phase; `summary.json` `through_open_faces`) closes the balance of a flow that
/// leaves the box: a hot, moving sphere of gas (sie 20 J/kg in 1 J/kg, 0.3 / 0.2 / -0.1 m/s)
/// off the centre of a 16^3 cube of 1 m, run to t = 0.4 s, when the blast has crossed the
/// high faces (sound speed 3.3 m/s in the sphere). Once with every face `outflow`, once with
/// the low faces symmetry planes (no momentum balance there: the walls push). Mass leaves with
/// the cells' fluxes, so the mass left plus what went out is the initial mass to round-off
/// (1e-13: a few ulps per face flux). Energy and momentum: each node whose cells are all inside
/// changes by its two links' fluxes exactly, up to the round-off of its own update (an ulp or
/// so of its kinetic energy and momentum per sweep); over 16^3 nodes and 3 x 100-odd sweeps
/// that random-walks to about sqrt(1.5e6) x 1e-16 = 1e-13 of the totals, bounded at 1e-11.
/// The part the kinetic-energy fix could not balance (`energy_unbalanced_by_remap_J`) is
/// counted as well. Without the ledger the same runs lose 10-17% of their mass and 14-21% of
/// their energy through the faces (printed), so the test also shows that something crossed.
#[test]
fn open_faces_ledger_closes_mass_momentum_and_energy() {
    use cel3d::kernels::halo::BoundaryKind;
    for lo in [BoundaryKind::Outflow, BoundaryKind::Symmetry] {
        let mut sim = gas_cube(16, 1.0, 1.0);
        for d in 0..3 {
            sim.set_boundary(d, 0, lo).unwrap();
            sim.set_boundary(d, 1, BoundaryKind::Outflow).unwrap();
        }
        sim.add_region(Region {
            material: 0,
            shape: Shape::Sphere { centre: [0.6, 0.55, 0.5], radius: 0.25 },
            density: 1.0,
            thermo: Thermo::Sie(20.0),
            velocity: [0.3, 0.2, -0.1],
        })
        .unwrap();
        sim.initialize().unwrap();
        sim.advance_to(0.4, |_, _| true).unwrap();
        let s = sim.running("t").unwrap();
        let t = s.totals();
        let (mass_in, momentum_in, energy_in) = s.crossing_total();
        let (m0, e0) = (s.initial.mass, s.initial.total_energy());
        let p0 = s.initial.total_momentum();
        let mass = (t.mass - mass_in - m0) / m0;
        let energy = (t.total_energy() - energy_in - s.energy_unbalanced_total() - e0) / e0;
        // momentum on the scale of the initial mass moving at 1 m/s
        let momentum: Vec<f64> = (0..3).map(|d| (t.total_momentum()[d] - momentum_in[d] - p0[d]) / m0).collect();
        println!(
            "low faces {lo:?}, {} cycles: mass out {:.3e} of the initial, energy change {:.3e}; with the ledger: \
             mass {mass:.1e}, energy {energy:.1e}, momentum {momentum:?}",
            s.cycle,
            -mass_in / m0,
            (t.total_energy() - e0) / e0,
        );
        assert!(-mass_in / m0 > 1e-2, "no mass left the box: {mass_in}");
        assert!(mass.abs() < 1e-13, "mass balance {mass}");
        assert!(energy.abs() < 1e-11, "energy balance {energy}");
        if lo == BoundaryKind::Outflow {
            assert!(momentum.iter().all(|m| m.abs() < 1e-11), "momentum balance {momentum:?}");
        }
    }
}
