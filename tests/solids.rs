//! Solids (issue 3, in progress): elastic wave speed in Mie-Grueneisen steel with shear
//! stiffness, and a steel block translating through void (mass, centroid, interface width).

mod common;
use common::*;

/// Position of the rightmost crossing of `level` by `u` (decreasing), linear interpolation.
fn front(x: &[f64], u: &[f64], level: f64) -> f64 {
    let i = (0..u.len() - 1).rev().find(|&i| u[i] >= level && u[i + 1] < level).unwrap();
    x[i] + (u[i] - level) / (u[i] - u[i + 1]) * (x[i + 1] - x[i])
}

#[test]
fn elastic_wave_travels_at_the_longitudinal_speed() {
    let (mut sim, _) = scene_sim("scenes/verification/elastic_wave.toml", 2, |s| s);
    let n = 400;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * 0.2 / n as f64).collect();
    sim.advance_to(6.0e-6, |_, _| true).unwrap();
    let x1 = front(&x, &field(&sim, "velocity_x"), 0.25);
    sim.advance_to(1.2e-5, |_, _| true).unwrap();
    let x2 = front(&x, &field(&sim, "velocity_x"), 0.25);
    let speed = (x2 - x1) / 6.0e-6;
    // K = rho0 c0^2 (Eq. 27 at mu = 0), G = 80 GPa: sqrt((K + 4G/3) / rho0)
    let exact = ((7860.0 * 4600.0f64.powi(2) + 4.0 / 3.0 * 80.0e9) / 7860.0).sqrt();
    println!(
        "elastic wave: front speed {speed:.1} m/s, exact {exact:.1} m/s, error {:.3}%",
        100.0 * (speed / exact - 1.0)
    );
    assert!((speed / exact - 1.0).abs() <= 0.01, "speed {speed} vs {exact}");
}

#[test]
fn steel_block_translates_through_void() {
    let scene = r#"
[grid]
x = { lo = 0.0, hi = 0.03, cells = 30 }
y = { lo = 0.0, hi = 0.03, cells = 30 }
z = { lo = 0.0, hi = 0.003, cells = 3 }
[[materials]]
name = "steel"
preset = "rebar-steel"
[[materials]]
name = "vacuum"
model = "void"
[[regions]]
material = "steel"
shape = "box"
lo = [0.005, 0.005, 0.0]
hi = [0.015, 0.015, 0.003]
density = 7860.0
velocity = [100.0, 100.0, 0.0]
[run]
end_time = 1.0e-4
"#;
    let path = std::path::Path::new("block.toml");
    let (mut sim, spec) = cel3d::scene::parse(scene, path).unwrap();
    sim.threads = 2;
    sim.initialize().unwrap();
    let m0 = sim.running("t").unwrap().initial.mass;
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let s = sim.running("t").unwrap();
    let m1 = s.totals().mass;
    let vf = field(&sim, "volume_fraction/steel");
    let rho = field(&sim, "material_density/steel");
    let h = 1.0e-3;
    let (mut sx, mut sy, mut sv, mut low, mut tot) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..3 {
        for j in 0..30 {
            for i in 0..30 {
                let c = i + 30 * (j + 30 * k);
                sx += vf[c] * (i as f64 + 0.5) * h;
                sy += vf[c] * (j as f64 + 0.5) * h;
                sv += vf[c];
                let m = vf[c] * rho[c];
                tot += m;
                if vf[c] < 0.5 {
                    low += m;
                }
            }
        }
    }
    let (cx, cy) = (sx / sv, sy / sv);
    let exact = 0.010 + 100.0 * 1.0e-4;
    println!(
        "block: {} cycles, mass error {:.2e}, centroid error ({:.2e}, {:.2e}) cells, mass in cells with fraction < 0.5: {:.1}%",
        s.cycle,
        rel(m1, m0),
        (cx - exact) / h,
        (cy - exact) / h,
        100.0 * low / tot
    );
    assert!(rel(m1, m0).abs() <= 1e-12, "mass");
    assert!(((cx - exact) / h).abs() <= 0.1 && ((cy - exact) / h).abs() <= 0.1, "centroid ({cx}, {cy})");
}

/// Reduced Taylor bar (42CrMo4 at 0.8 mm cells, R0 / 4; the acceptance is asserted at 0.4 mm in
/// the ignored test below): the bar's interior stays solid. Along the axis, more than 3 cells
/// below the top, the steel fraction stays above 1 - `VF_SURFACE` (void below that is a trace
/// of the remap; a steel bar at these stresses does not cavitate), so the length counted from
/// the fractions and the extent (half crossing at the top) agree within one cell. Until
/// 2026-12-17 every trace of void made a cell a zero-tension free surface and the rebounding bar
/// opened 25% void inside (docs/DESIGN.md). Mass to 1e-12 (closed box), total energy to 1e-12
/// (the remap's unbalanced part counted; round-off over 1,600 cycles, measured 8e-16).
#[test]
fn taylor_bar_interior_stays_solid() {
    let (mut sim, spec) = scene_sim("scenes/validation/taylor_42crmo4.toml", 2, |s| {
        s.replace("cells = 20 }", "cells = 10 }").replace("cells = 86 }", "cells = 43 }")
    });
    let m0 = sim.running("t").unwrap().initial.mass;
    let e0 = sim.running("t").unwrap().initial.total_energy();
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let s = sim.running("t").unwrap();
    let g = &s.grid;
    let [nx, ny, nz] = g.cells;
    assert_eq!([nx, ny, nz], [10, 10, 43]);
    let vf = field(&sim, "volume_fraction/steel");
    let axis: Vec<f64> = (0..nz).map(|k| vf[nx * ny * k]).collect();
    let dz = g.width[2][2];
    let top = (0..nz - 1).rev().find(|&k| axis[k] >= 0.5 && axis[k + 1] < 0.5).unwrap();
    let extent = (top as f64 + 0.5 + (axis[top] - 0.5) / (axis[top] - axis[top + 1])) * dz;
    let inside = axis[..top - 3].iter().cloned().fold(1.0, f64::min);
    let (len, foot) = taylor(&sim);
    let energy = (s.totals().total_energy() - s.energy_unbalanced_total()) / e0 - 1.0;
    println!(
        "Taylor 42CrMo4 at 0.8 mm: length {:.2} mm (extent {:.2} mm), foot {:.2} mm, smallest axis fraction inside {inside:.3e}, {} cycles, mass error {:.2e}, energy error {energy:.2e}",
        len * 1e3,
        extent * 1e3,
        foot * 1e3,
        s.cycle,
        rel(s.totals().mass, m0)
    );
    assert!(inside >= 1.0 - cel3d::materials::VF_SURFACE, "void inside the bar: {inside}");
    assert!((len - extent).abs() <= dz, "length {len} against extent {extent}");
    assert!(rel(s.totals().mass, m0).abs() <= 1e-12, "mass");
    assert!(energy.abs() <= 1e-12, "energy {energy}");
}

#[test]
#[ignore = "long validation run (1,130 s on one thread): issue 3's acceptance at 0.4 mm cells, met since 2026-12-17 (L = 26.46 mm against 26.52, -0.2%; foot 10.95 mm against 11.15, -1.8%)"]
fn taylor_bar_42crmo4_final_shape() {
    let (mut sim, spec) = scene_sim("scenes/validation/taylor_42crmo4.toml", 2, |s| s);
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let (len, foot) = taylor(&sim);
    println!("Taylor 42CrMo4: length {:.2} mm, foot diameter {:.2} mm", len * 1e3, foot * 1e3);
    assert!((len / 26.52e-3 - 1.0).abs() <= 0.03, "length {len}");
    assert!((foot / 11.15e-3 - 1.0).abs() <= 0.05, "foot {foot}");
}

/// A steel bar at rest in void stays at rest: round-off must not grow. Before the stress rate
/// was taken from the end-of-step velocity (`strength::update`), the velocity-stress update
/// amplified every elastic mode by sqrt(1 + (omega dt)^2 / 2) per step and this bar reached
/// 19 m/s after 650 steps from 5e-14 m/s. Asserted: below 1e-9 m/s after 700 steps (round-off
/// of the 1e-14 m/s start level, with room for its linear accumulation).
#[test]
fn steel_at_rest_stays_at_rest() {
    use cel3d::regions::Shape;
    use cel3d::sim::{Region, Thermo};
    let (mut s, _, steel) = void_and_steel([24, 24, 3], 0.01, [0.0; 3]);
    s.add_region(Region {
        material: steel,
        shape: Shape::Cylinder { base: [0.07, 0.07, 0.0], axis: [0.0, 0.0, 0.03], radius: 0.015 },
        density: 7860.0,
        thermo: Thermo::Sie(0.0),
        velocity: [0.0; 3],
    })
    .unwrap();
    s.initialize().unwrap();
    for _ in 0..700 {
        s.step(f64::INFINITY).unwrap();
    }
    let u = &s.running("t").unwrap().fields.velocity0;
    let m = u.iter().flatten().fold(0.0f64, |a, &b| a.max(b.abs()));
    println!("largest speed after 700 steps: {m:.3e} m/s");
    assert!(m < 1e-9, "a bar at rest moves at {m:e} m/s");
}

/// Exact (Rankine-Hugoniot) solution of issue 3's elastic-plastic piston, coded here from the
/// equations, not from the crate: Mie-Grueneisen (seed Eq. 27 with a = s2 = s3 = 0)
/// p = rho0 c0^2 mu (1 + (1 - gamma0/2) mu) / (1 - (s1 - 1) mu)^2 + gamma0 rho0 e, hypoelastic
/// shear in uniaxial strain, s_xx = -(4/3) G ln(rho / rho0), von Mises perfect plasticity
/// (|s_xx| <= 2Y/3), normal stress sigma = p - s_xx (compression positive). The elastic
/// precursor takes the material at rest to the elastic limit H (s_xx = -2Y/3); the plastic
/// shock takes H to the piston's velocity on the yield surface. Both jumps satisfy mass,
/// momentum and energy (e_b - e_a = (sigma_a + sigma_b)(1/rho_a - 1/rho_b)/2). Returns
/// (precursor speed, u_H, p_H, plastic speed, rho_2, p_2), material-at-rest frame.
fn piston_exact(rho0: f64, c0: f64, gamma0: f64, s1: f64, g: f64, y: f64, up: f64) -> [f64; 6] {
    let cold = |rho: f64| {
        let mu = rho / rho0 - 1.0;
        rho0 * c0 * c0 * mu * (1.0 + (1.0 - 0.5 * gamma0) * mu) / (1.0 - (s1 - 1.0) * mu).powi(2)
    };
    // energy behind a jump from (rho_a, e_a, sigma_a) to rho_b with sigma_b = p(rho_b, e_b) + 2Y/3:
    // e_b - e_a = (sigma_a + sigma_b) dv / 2 is linear in e_b
    let behind = |rho_a: f64, e_a: f64, sig_a: f64, rho_b: f64| {
        let dv = 1.0 / rho_a - 1.0 / rho_b;
        let e_b = (e_a + 0.5 * (sig_a + cold(rho_b) + 2.0 * y / 3.0) * dv) / (1.0 - 0.5 * gamma0 * rho0 * dv);
        (e_b, cold(rho_b) + gamma0 * rho0 * e_b)
    };
    let rho_h = rho0 * (y / (2.0 * g)).exp();
    let (e_h, p_h) = behind(rho0, 0.0, 0.0, rho_h);
    let sig_h = p_h + 2.0 * y / 3.0;
    let u_e = (sig_h / (rho0 * (1.0 - rho0 / rho_h))).sqrt();
    let u_h = sig_h / (rho0 * u_e);
    // plastic jump: (u_2 - u_H)^2 = (sigma_2 - sigma_H)(1/rho_H - 1/rho_2), bisection on rho_2
    let mismatch = |rho2: f64| {
        let (_, p2) = behind(rho_h, e_h, sig_h, rho2);
        (p2 - p_h) * (1.0 / rho_h - 1.0 / rho2) - (up - u_h).powi(2)
    };
    let (mut lo, mut hi) = (rho_h * (1.0 + 1e-12), rho_h * 1.2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mismatch(mid) > 0.0 { hi = mid } else { lo = mid }
    }
    let rho2 = 0.5 * (lo + hi);
    let (_, p2) = behind(rho_h, e_h, sig_h, rho2);
    let m = (up - u_h) / (1.0 / rho_h - 1.0 / rho2); // mass flux through the plastic shock
    [u_e, u_h, p_h, u_h + m / rho_h, rho2, p2]
}

/// Issue 3 acceptance: the elastic-plastic piston (aluminium-like: rho0 2790, c0 5330 m/s,
/// s1 1.34, gamma0 2.0, G 28.6 GPa, Y 0.26 GPa; piston 100 m/s; 5 us), run in the piston's
/// frame (the material strikes a wall at 100 m/s; 40 mm, 200 cells). Both waves are present;
/// their fronts (half heights of the velocity jumps) are within 2 cells of the exact ones, and
/// the plateaus behind them (pressure, and the velocity in the material-at-rest frame) are
/// within 2% of the exact Rankine-Hugoniot states of [`piston_exact`]. Plateau: the mean over
/// the cells between 25% and 75% of the way from the wall to the plastic front, and from the
/// plastic front to the precursor, 3 cells clear of each front.
#[test]
fn elastic_plastic_piston_against_the_rankine_hugoniot_solution() {
    let (rho0, c0, gamma0, s1, g, y, up, t) = (2790.0, 5330.0, 2.0, 1.34, 28.6e9, 0.26e9, 100.0, 5.0e-6);
    let n = 200;
    let h = 0.04 / n as f64;
    let scene = format!(
        r#"
[grid]
x = {{ lo = 0.0, hi = 0.04, cells = {n} }}
y = {{ lo = 0.0, hi = {h}, cells = 1 }}
z = {{ lo = 0.0, hi = {h}, cells = 1 }}
[boundaries]
default = "symmetry"
x_lo = "wall"
x_hi = "outflow"
[[materials]]
name = "aluminium"
model = "mie_gruneisen"
rho0 = {rho0}
c0 = {c0}
gamma0 = {gamma0}
s1 = {s1}
strength = {{ model = "elastic_plastic", shear_modulus = {g}, yield_stress = {y} }}
[[regions]]
material = "aluminium"
shape = "all"
density = {rho0}
sie = 0.0
velocity = [-{up}, 0.0, 0.0]
[run]
end_time = {t}
"#
    );
    let (mut sim, spec) = cel3d::scene::parse(&scene, std::path::Path::new("piston.toml")).unwrap();
    sim.threads = 1;
    sim.initialize().unwrap();
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    let [u_e, u_h, p_h, u_p, rho2, p2] = piston_exact(rho0, c0, gamma0, s1, g, y, up);
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
    // velocities in the material-at-rest frame (the wall moves at +up)
    let u: Vec<f64> = field(&sim, "velocity_x").iter().map(|v| v + up).collect();
    let p = field(&sim, "pressure");
    // fronts in the wall's frame: the waves run at their speed minus the piston's
    let (xe_exact, xp_exact) = ((u_e - up) * t, (u_p - up) * t);
    let xe = front(&x, &u, 0.5 * u_h);
    let xp = front(&x, &u, 0.5 * (u_h + up));
    let mean = |v: &[f64], a: f64, b: f64| {
        let cells: Vec<f64> = (0..n).filter(|&i| x[i] > a && x[i] < b).map(|i| v[i]).collect();
        cells.iter().sum::<f64>() / cells.len() as f64
    };
    let (p2_num, u2_num) = (mean(&p, 0.25 * xp, 0.75 * xp), mean(&u, 0.25 * xp, 0.75 * xp));
    let (ph_num, uh_num) = (mean(&p, xp + 3.0 * h, xe - 3.0 * h), mean(&u, xp + 3.0 * h, xe - 3.0 * h));
    println!(
        "piston: precursor at {:.3} mm (exact {:.3}, {:+.2} cells), {:.1} MPa / {:.2} m/s (exact {:.1} / {:.2}); \
         plastic wave at {:.3} mm (exact {:.3}, {:+.2} cells), {:.1} MPa / {:.2} m/s (exact {:.1} MPa / {:.2} m/s, rho {:.1}); \
         exact wave speeds {:.1} / {:.1} m/s",
        xe * 1e3,
        xe_exact * 1e3,
        (xe - xe_exact) / h,
        ph_num / 1e6,
        uh_num,
        p_h / 1e6,
        u_h,
        xp * 1e3,
        xp_exact * 1e3,
        (xp - xp_exact) / h,
        p2_num / 1e6,
        u2_num,
        p2 / 1e6,
        up,
        rho2,
        u_e,
        u_p
    );
    assert!((xe - xe_exact).abs() <= 2.0 * h && (xp - xp_exact).abs() <= 2.0 * h, "fronts {xe} {xp}");
    assert!((p2_num / p2 - 1.0).abs() <= 0.02 && (u2_num / up - 1.0).abs() <= 0.02, "plastic plateau");
    assert!((ph_num / p_h - 1.0).abs() <= 0.02 && (uh_num / u_h - 1.0).abs() <= 0.02, "elastic plateau");
}

/// Issue 3's hard cases (scenes/hard_cases/): each runs to its end time through the health
/// check (which stops a run at the first NaN or negative density, energy or fraction), every
/// cell field is finite at the end, every volume fraction is in [0, 1] and they sum to 1
/// (round-off of the remap's divisions, 1e-12), each material's mass is conserved to 1e-12
/// relative (closed boxes) and the total energy, less the part the remap could not balance
/// (counted, `energy_unbalanced_by_remap_J`), to 1e-12 relative: the Lagrangian phase, the
/// relaxations and the remap conserve it to round-off (measured: below 1e-15 after 450-1900
/// cycles).
#[test]
fn hard_cases_run_to_completion() {
    for (scene, materials) in [
        ("scenes/hard_cases/steel_flyer_1500.toml", &["steel", "vacuum"][..]),
        ("scenes/hard_cases/steel_air_void.toml", &["steel", "air", "vacuum"][..]),
        ("scenes/hard_cases/thin_plate_500.toml", &["steel", "vacuum"][..]),
    ] {
        let (mut sim, spec) = scene_sim(scene, 2, |s| s);
        let names: Vec<&str> = materials.iter().copied().filter(|&m| m != "vacuum").collect();
        let masses = |sim: &cel3d::sim::Simulation| -> Vec<f64> {
            let g = &sim.running("t").unwrap().grid;
            let vol: Vec<f64> = (0..g.cells[2])
                .flat_map(|k| (0..g.cells[1]).flat_map(move |j| (0..g.cells[0]).map(move |i| (i, j, k))))
                .map(|(i, j, k)| g.width[0][i + 2] * g.width[1][j + 2] * g.width[2][k + 2])
                .collect();
            names
                .iter()
                .map(|m| {
                    let f = field(sim, &format!("volume_fraction/{m}"));
                    let r = field(sim, &format!("material_density/{m}"));
                    (0..vol.len()).map(|c| f[c] * r[c] * vol[c]).sum()
                })
                .collect()
        };
        let m0 = masses(&sim);
        let e0 = sim.running("t").unwrap().initial.total_energy();
        sim.advance_to(spec.end_time, |_, _| true).unwrap();
        let s = sim.running("t").unwrap();
        let (cycles, t) = (s.cycle, s.time);
        let energy = (s.totals().total_energy() - s.energy_unbalanced_total()) / e0 - 1.0;
        let unbalanced = s.energy_unbalanced_total() / e0;
        for name in sim.field_names() {
            let v = field(&sim, &name);
            assert!(v.iter().all(|x| x.is_finite()), "{scene}: {name} not finite");
        }
        let fr: Vec<Vec<f64>> = materials.iter().map(|m| field(&sim, &format!("volume_fraction/{m}"))).collect();
        for c in 0..fr[0].len() {
            assert!(
                fr.iter().all(|f| (-1e-12..=1.0 + 1e-12).contains(&f[c])),
                "{scene}: fraction out of [0, 1] at {c}"
            );
            assert!((fr.iter().map(|f| f[c]).sum::<f64>() - 1.0).abs() <= 1e-12, "{scene}: fractions at {c}");
        }
        let m1 = masses(&sim);
        let mass_err: Vec<f64> = m0.iter().zip(&m1).map(|(a, b)| rel(*b, *a)).collect();
        println!(
            "{scene}: t = {t:.3e} s after {cycles} cycles; mass errors {}; energy error {energy:.2e} (unbalanced by the remap {unbalanced:.2e})",
            mass_err.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>().join(", ")
        );
        assert!((t / spec.end_time - 1.0).abs() <= 1e-12, "{scene} stopped at {t}");
        assert!(mass_err.iter().all(|e| e.abs() <= 1e-12), "{scene}: mass {mass_err:?}");
        assert!(energy.abs() <= 1e-12, "{scene}: energy {energy}");
    }
}

/// Issue 3's interface transport case as stated: a rebar-steel cube of edge 10 cells moving
/// along the space diagonal (100 m/s per axis) through void for 20 cell widths (11.55 per axis),
/// 28^3 cells of 1 mm. Asserted: the steel mass to 1e-12 relative (the remap conserves it
/// exactly up to round-off) and the volume-fraction centroid within 0.1 cell of the exact
/// displacement on each axis; the share of the mass in cells with a steel fraction below 0.5 at
/// most the issue's 15%. For scale: the exact cube, which ends with its faces 0.547 of the way
/// through a cell, has 13.81% of its mass in such cells (its trailing layers hold 0.453), so
/// 15% leaves about one tenth of a cell of smearing per face. With the van Leer face fractions
/// instead of the compressive ones (control `interface_compression` 0) it is 36%.
#[test]
fn steel_cube_translates_diagonally_through_void() {
    use cel3d::regions::Shape;
    let (n, h, u) = (28, 1.0e-3, 100.0);
    let (lo, edge) = (3.0 * h, 10.0 * h);
    let mut s = steel_in_void(n, h, Shape::Box { lo: [lo; 3], hi: [lo + edge; 3] }, u);
    let m0 = s.running("t").unwrap().initial.mass;
    let travel = 20.0 * h / 3f64.sqrt();
    let t_end = travel / u;
    s.advance_to(t_end, |_, _| true).unwrap();
    let sol = s.running("t").unwrap();
    let m1 = sol.totals().mass;
    let vf = field(&s, "volume_fraction/steel");
    let rho = field(&s, "material_density/steel");
    let (centre, low) = centroid_and_mass_below_half(&vf, &rho, n, h);
    let exact = lo + 0.5 * edge + travel;
    let err: Vec<f64> = centre.iter().map(|c| (c - exact) / h).collect();
    println!(
        "cube: {} cycles, mass error {:.2e}, centroid error ({:.2e}, {:.2e}, {:.2e}) cells, mass in cells with fraction < 0.5: {:.1}%",
        sol.cycle,
        rel(m1, m0),
        err[0],
        err[1],
        err[2],
        100.0 * low
    );
    assert!(rel(m1, m0).abs() <= 1e-12, "mass");
    assert!(err.iter().all(|e| e.abs() <= 0.1), "centroid {err:?}");
    assert!(100.0 * low <= 15.0, "interface width: {:.1}% of the mass below 0.5", 100.0 * low);
}

/// An initialised n^3 grid of void, cells of width h, with rebar steel (7860 kg/m^3) in `shape`
/// moving at u along each axis; two threads.
fn steel_in_void(n: usize, h: f64, shape: cel3d::regions::Shape, u: f64) -> cel3d::sim::Simulation {
    use cel3d::sim::{Region, Thermo};
    let (mut s, _, steel) = void_and_steel([n, n, n], h, [0.0; 3]);
    s.threads = 2;
    s.add_region(Region { material: steel, shape, density: 7860.0, thermo: Thermo::Sie(0.0), velocity: [u; 3] })
        .unwrap();
    s.initialize().unwrap();
    s
}

/// Volume-fraction centroid (m, per axis) of a material on an n^3 grid of cells of width h from
/// the origin, and the share of its mass in cells where its fraction is below 0.5.
fn centroid_and_mass_below_half(vf: &[f64], rho: &[f64], n: usize, h: f64) -> ([f64; 3], f64) {
    let (mut centre, mut volume, mut low, mut mass) = ([0.0; 3], 0.0, 0.0, 0.0);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = i + n * (j + n * k);
                for (d, idx) in [i, j, k].into_iter().enumerate() {
                    centre[d] += vf[c] * (idx as f64 + 0.5) * h;
                }
                volume += vf[c];
                let m = vf[c] * rho[c];
                mass += m;
                if vf[c] < 0.5 {
                    low += m;
                }
            }
        }
    }
    (centre.map(|c| c / volume), low / mass)
}

/// The oblique-interface companion of the cube: a rebar-steel sphere of radius 5 cells moving
/// along the space diagonal through void for 20 cell widths (100 m/s per axis), 28^3 cells of
/// 1 mm. A compressive interface scheme can wrinkle or square off an interface that is not
/// aligned with the grid; this measures it. Asserted: the steel mass to 1e-12 relative and the
/// centroid within 0.1 cell (as for the cube), and the initial momentum equal to the mass times
/// the velocity to 1e-12 (exact up to round-off: void has no mass). Reported: the L1 shape
/// error, the sum over cells of |f - f_exact| over the sphere's volume in cells, against the
/// exact fractions of the sphere at its final place (8^3 samples per cell), and the share of
/// the mass in cells below 0.5
/// (the exact sphere's figure printed beside it).
#[test]
fn steel_sphere_translates_diagonally_through_void() {
    use cel3d::regions::Shape;
    let (n, h, u, r) = (28, 1.0e-3, 100.0, 5.0e-3);
    let c0 = 8.5 * h;
    let mut s = steel_in_void(n, h, Shape::Sphere { centre: [c0; 3], radius: r }, u);
    let m0 = s.running("t").unwrap().initial.mass;
    // the nodes take the momentum of the cells around them over their mass: the sphere starts
    // with its mass times its velocity (before, the nodes outside the curved surface started at
    // rest and it had 12% less)
    let p0 = s.running("t").unwrap().initial.momentum;
    assert!(p0.iter().all(|p| rel(*p, m0 * u).abs() <= 1e-12), "initial momentum {p0:?} vs {}", m0 * u);
    let travel = 20.0 * h / 3f64.sqrt();
    s.advance_to(travel / u, |_, _| true).unwrap();
    let sol = s.running("t").unwrap();
    let m1 = sol.totals().mass;
    let vf = field(&s, "volume_fraction/steel");
    let rho = field(&s, "material_density/steel");
    let c1 = c0 + travel;
    let samples = 8;
    let exact_fraction = |i: usize, j: usize, k: usize| {
        let mut inside = 0;
        for a in 0..samples {
            for b in 0..samples {
                for c in 0..samples {
                    let p = [i, j, k]
                        .iter()
                        .zip([a, b, c])
                        .map(|(&ix, s)| (ix as f64 + (s as f64 + 0.5) / samples as f64) * h - c1)
                        .fold(0.0, |acc, d| acc + d * d);
                    inside += usize::from(p <= r * r);
                }
            }
        }
        inside as f64 / (samples * samples * samples) as f64
    };
    let (centre, low) = centroid_and_mass_below_half(&vf, &rho, n, h);
    let (mut l1, mut ve, mut low_exact) = (0.0, 0.0, 0.0);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let fe = exact_fraction(i, j, k);
                l1 += (vf[i + n * (j + n * k)] - fe).abs();
                ve += fe;
                if fe < 0.5 {
                    low_exact += fe;
                }
            }
        }
    }
    let err: Vec<f64> = centre.iter().map(|c| (c - c1) / h).collect();
    println!(
        "sphere: {} cycles, mass error {:.2e}, centroid error ({:.2e}, {:.2e}, {:.2e}) cells, L1 shape error {:.3}, \
         mass in cells with fraction < 0.5: {:.1}% (exact sphere {:.1}%)",
        sol.cycle,
        rel(m1, m0),
        err[0],
        err[1],
        err[2],
        l1 / ve,
        100.0 * low,
        100.0 * low_exact / ve
    );
    assert!(rel(m1, m0).abs() <= 1e-12, "mass");
    assert!(err.iter().all(|e| e.abs() <= 0.1), "centroid {err:?}");
}

/// The elastic-wave column of `scenes/verification/elastic_wave.toml` with its x faces of
/// `kind` and the 20 mm slab moving along `axis` (0: longitudinal pulses; 1: shear pulses, with
/// the y and z faces transmitting so that the transverse velocity is free), run to `t_end` in
/// 40 samples. Returns the kinetic energy left at the end relative to the initial (kinetic)
/// energy, the total energy left (the rest is the heat of the artificial viscosity at the
/// pulses' sharp edges, which stays in the steel), the largest rise of the total energy (less
/// the remap's reported unbalanced part) between samples, and the balance at the end with the
/// energy the faces absorbed counted in, (E + absorbed - unbalanced - E0) / E0.
fn pulse_energy_left(kind: &str, axis: usize, t_end: f64) -> (f64, f64, f64, f64, f64) {
    let (mut sim, _) = scene_sim("scenes/verification/elastic_wave.toml", 2, |s| {
        let others = if axis == 0 { "symmetry" } else { "outflow" };
        let bc = format!("[boundaries]\ndefault = \"{others}\"\nx_lo = \"{kind}\"\nx_hi = \"{kind}\"\n");
        let v = if axis == 0 { "[1.0, 0.0, 0.0]" } else { "[0.0, 1.0, 0.0]" };
        s.replace("velocity = [1.0, 0.0, 0.0]", &format!("velocity = {v}"))
            .replace("[[materials]]", &format!("{bc}\n[[materials]]"))
    });
    let e0 = sim.running("t").unwrap().initial.total_energy();
    let (mut last, mut rise, mut kinetic) = (e0, 0.0f64, 0.0);
    for s in 1..=40 {
        sim.advance_to(t_end * s as f64 / 40.0, |_, _| true).unwrap();
        let run = sim.running("t").unwrap();
        let t = run.totals();
        let e = t.total_energy() - run.energy_unbalanced_total();
        rise = rise.max((e - last) / e0);
        last = e;
        kinetic = t.kinetic_energy;
    }
    let run = sim.running("t").unwrap();
    let absorbed = run.energy_absorbed_total();
    let (_, _, energy_in) = run.crossing_total();
    (kinetic / e0, last / e0, rise, (last + absorbed - e0) / e0, (last + absorbed - energy_in - e0) / e0)
}

/// Non-reflecting faces (Lysmer and Kuhlemeyer's dashpot, `accelerate::absorbing_node`): the
/// elastic pulses of the steel column leave through them. The continuum dashpot absorbs a
/// plane wave at normal incidence exactly; on the grid, a reflection of amplitude r leaves r^2
/// of the pulses' energy, and a wave trapped in the column holds half its energy as kinetic
/// energy. The bound: kinetic energy left at most 1e-3 of the pulses' energy (r <= 3%, the
/// few per cent a viscous boundary is accepted to reflect) at four times the moment the
/// slower pulse's tail reaches the face (the slab's sharp edges ring behind the fronts at the
/// lattice's slower group speed: the shear pulses, which have no artificial viscosity to damp
/// that, leave 1.5e-3 at twice that time, 1.3e-4 at four times). Measured: 2e-6 and 1.3e-4; the
/// outflow faces, run alongside on the longitudinal case, keep 47% (for solids they reflect).
/// The dashpot never adds energy (it acts at the time-centred velocity). With the shear pulses no
/// material crosses the x faces, so between samples the total may rise only by round-off
/// (1e-12; measured 2e-16). With the longitudinal ones the remap carries material, and its
/// energy, across the faces both ways: in a sample (1.9 us at 0.5 m/s) a face sweeps 0.2% of
/// its cell, whose energy is below 1e-4 of the total once the pulses have gone, so the rise is
/// bounded by 2e-7 (measured 1e-12). The balance with the absorbed energy counted in
/// (`energy_absorbed_by_boundaries_J`) closes to the same bound: what it leaves out is that
/// exchange across the faces (measured -4.9e-8 longitudinal, 1.3e-8 shear). With that exchange
/// counted too (`kernels::crossing`, `accelerate::ghost_exchange`: `through_open_faces`) the
/// balance closes to round-off, asserted at 1e-12 (a few ulps per face node and step) for the
/// non_reflecting faces and for outflow faces (whose ghosts do work on the face nodes: the
/// balance without it is -1.1e-5). Measured 0, 0 and -1.7e-16.
#[test]
fn non_reflecting_faces_absorb_longitudinal_and_shear_pulses() {
    // longitudinal 5,893 m/s: the far pulse's tail reaches the face after (0.2 - 0.09) / 5893
    // = 19 us; shear sqrt(G / rho) = 3,190 m/s: 34.5 us
    for (axis, t_end) in [(0, 7.6e-5), (1, 1.4e-4)] {
        let name = if axis == 0 { "longitudinal" } else { "shear" };
        let (kinetic, left, rise, balance, ledger) = pulse_energy_left("non_reflecting", axis, t_end);
        println!(
            "{name} pulses, t = {:.0} us: non_reflecting faces leave kinetic {kinetic:.2e}, total {left:.4} (the \
             viscosity's heat; largest rise {rise:.1e}); balance with the absorbed energy {balance:.1e}",
            t_end * 1e6,
        );
        println!("  with what crossed the faces counted: {ledger:.1e}");
        assert!(ledger.abs() < 1e-12, "balance with the open faces' ledger {ledger}");
        if axis == 0 {
            let (kinetic_outflow, left_outflow, _, balance_outflow, ledger_outflow) =
                pulse_energy_left("outflow", axis, t_end);
            println!(
                "{name} pulses with outflow faces: kinetic {kinetic_outflow:.3}, total {left_outflow:.4}, balance {balance_outflow:.1e}, with the ledger {ledger_outflow:.1e}"
            );
            assert!(ledger_outflow.abs() < 1e-12, "outflow balance with the ledger {ledger_outflow}");
        }
        assert!(kinetic < 1e-3, "kinetic energy left {kinetic}");
        let bound = if axis == 0 { 2e-7 } else { 1e-12 };
        assert!(rise < bound, "energy rose by {rise}");
        assert!(balance.abs() < 2e-7, "balance with the absorbed energy {balance}");
    }
}
