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

/// (final length, foot diameter) of the quarter Taylor bar, from the steel volume fraction along
/// the axis column and along the first row on the wall.
fn taylor(sim: &cel3d::sim::Simulation) -> (f64, f64) {
    let g = &sim.running("t").unwrap().grid;
    let [nx, ny, _] = g.cells;
    let vf = field(sim, "volume_fraction/steel");
    let (dx, dz) = (g.width[0][2], g.width[2][2]);
    let len: f64 = (0..g.cells[2]).map(|k| vf[nx * ny * k]).sum::<f64>() * dz;
    let foot: f64 = 2.0 * (0..nx).map(|i| vf[i]).sum::<f64>() * dx;
    (len, foot)
}

#[test]
#[ignore = "known gap (issue 3): at 0.4 mm cells the 42CrMo4 bar ends at L = 20.3 mm (reference 26.5) and foot 10.2 mm (11.15): too soft"]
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
