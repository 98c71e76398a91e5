use cel3d::materials::Material;
use cel3d::mesh::Axis;
use cel3d::regions::Shape;
use cel3d::sim::{Deposit, Region, Simulation, Thermo, VelocityInit};
use cel3d::verify::half_height_position;

#[test]
fn sedov_scratch() {
    let n: usize = std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(64);
    let mut s = Simulation::new();
    for d in 0..3 { s.set_axis(d, Axis::uniform(0.0, 1.2, n).unwrap()).unwrap(); }
    let m = s.add_material(Material::ideal_gas("gas", 1.4).unwrap()).unwrap();
    s.add_region(Region { material: m, shape: Shape::All, density: 1.0, thermo: Thermo::Sie(0.0), velocity: [0.0; 3] }).unwrap();
    let r0: f64 = std::env::var("R0").map(|v| v.parse().unwrap()).unwrap_or(0.0); s.add_deposit(Deposit { centre: [0.0; 3], radius: r0, energy: 0.851072 / 8.0 }).unwrap();
    let mut c = s.controls.clone();
    if std::env::var("KEFIX").is_ok() { c.kinetic_energy_fix = false; }
    if let Ok(v) = std::env::var("Q2") { c.viscosity.quadratic = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("Q1") { c.viscosity.linear = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("CFL") { c.cfl = v.parse().unwrap(); }
    s.set_controls(c).unwrap();
    s.initialize().unwrap();
    let t0 = s.running("x").unwrap().totals();
    let t = std::time::Instant::now();
    let mut last = 0.0; let mut dts = vec![];
    let steps = s.advance_to(1.0, |t, c| { if c % 100 == 0 { dts.push((c, t, t - last)); } last = t; true }).unwrap();
    println!("{:?}", dts);
    let wall = t.elapsed().as_secs_f64();
    let t1 = s.running("x").unwrap().totals();
    let mut rho = vec![0.0; n * n * n];
    s.read_field("density", &mut rho).unwrap();
    let h = 1.2 / n as f64;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
    let ax: Vec<f64> = (0..n).map(|i| rho[i]).collect();
    let dg: Vec<f64> = (0..n).map(|i| rho[i + n * (i + n * i)]).collect();
    let xd: Vec<f64> = x.iter().map(|v| v * 3f64.sqrt()).collect();
    println!("axis {:?}", ax.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(" "));
    println!("diag {:?}", dg.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(" "));
    for off in [0usize, 1, 2, 4, 8] {
        let row: Vec<f64> = (0..n).map(|i| rho[i + n * (off + n * off)]).collect();
        let yz = (off as f64 + 0.5) * h;
        let xs = half_height_position(&x, &row, 1.0).unwrap();
        println!("row off={off}: R={:.4}", (xs * xs + 2.0 * yz * yz).sqrt());
        let row: Vec<f64> = (0..n).map(|i| rho[i + n * (off + n * 0)]).collect();
        let y = (off as f64 + 0.5) * h; let z = 0.5 * h;
        let xs = half_height_position(&x, &row, 1.0).unwrap();
        println!("row y={off},z=0: R={:.4}", (xs * xs + y*y + z*z).sqrt());
    }
    let peak = rho.iter().cloned().fold(0.0, f64::max);
    println!("steps={steps} wall={wall:.2} r_axis={:?} r_diag={:?} peak={peak:.3} dE={:e} dm={:e} ke0={:e}",
        half_height_position(&x, &ax, 1.0), half_height_position(&xd, &dg, 1.0),
        (t1.total_energy() - t0.total_energy()) / t0.total_energy(), (t1.mass - t0.mass) / t0.mass, t0.kinetic_energy);
}

#[test]
fn noh_scratch() {
    let n = 64;
    let mut s = Simulation::new();
    for d in 0..3 { s.set_axis(d, Axis::uniform(0.0, 1.0, n).unwrap()).unwrap(); s.set_boundary(d, 1, cel3d::kernels::halo::BoundaryKind::Outflow).unwrap(); }
    let m = s.add_material(Material::ideal_gas("gas", 5.0/3.0).unwrap()).unwrap();
    s.add_region(Region { material: m, shape: Shape::All, density: 1.0, thermo: Thermo::Sie(0.0), velocity: [0.0; 3] }).unwrap();
    s.add_velocity(VelocityInit::Radial { centre: [0.0; 3], speed: -1.0 }).unwrap();
    s.initialize().unwrap();
    let r = s.advance_to(0.6, |_, _| true);
    println!("noh {:?}", r);
    let mut rho = vec![0.0; n * n * n];
    s.read_field("density", &mut rho).unwrap();
    let h = 1.0 / n as f64;
    let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
    let ax: Vec<f64> = (0..n).map(|i| rho[i]).collect();
    let mut sum = 0.0; let mut cnt = 0.0;
    for k in 0..n { for j in 0..n { for i in 0..n {
        let r = ((x[i]*x[i]+x[j]*x[j]+x[k]*x[k]) as f64).sqrt();
        if r > 0.1 && r < 0.18 { sum += rho[i + n*(j+n*k)]; cnt += 1.0; }
    }}}
    println!("noh axis {:?}\n mean {:.2} min {:?}", &ax[..20], sum/cnt, rho.iter().cloned().fold(f64::INFINITY, f64::min));
}
