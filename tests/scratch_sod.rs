use cel3d::materials::Material;
use cel3d::mesh::Axis;
use cel3d::regions::Shape;
use cel3d::sim::{Region, Simulation, Thermo};
use cel3d::verify::{Primitive, cell_average_density};

#[test]
fn sod_scratch() {
    for n in [100usize, 200] {
        let mut s = Simulation::new();
        let h = 1.0 / n as f64;
        s.set_axis(0, Axis::uniform(0.0, 1.0, n).unwrap()).unwrap();
        s.set_axis(1, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
        s.set_axis(2, Axis::uniform(0.0, h, 1).unwrap()).unwrap();
        let m = s.add_material(Material::ideal_gas("gas", 1.4).unwrap()).unwrap();
        s.add_region(Region { material: m, shape: Shape::All, density: 0.125, thermo: Thermo::Pressure(0.1), velocity: [0.0; 3] }).unwrap();
        s.add_region(Region { material: m, shape: Shape::Box { lo: [0.0, -1.0, -1.0], hi: [0.5, 1.0, 1.0] }, density: 1.0, thermo: Thermo::Pressure(1.0), velocity: [0.0; 3] }).unwrap();
        s.threads = 1;
        s.initialize().unwrap();
        let t0 = s.running("x").unwrap().totals();
        let steps = s.advance_to(0.2, |_, _| true).unwrap();
        let mut rho = vec![0.0; n];
        s.read_field("density", &mut rho).unwrap();
        let l = Primitive { rho: 1.0, u: 0.0, p: 1.0 };
        let r = Primitive { rho: 0.125, u: 0.0, p: 0.1 };
        let mut err = 0.0;
        for i in 0..n {
            let ex = cell_average_density(l, r, 1.4, 0.5, 0.2, i as f64 * h, (i + 1) as f64 * h);
            err += (rho[i] - ex).abs();
        }
        err /= n as f64;
        let t1 = s.running("x").unwrap().totals();
        println!("n={n} steps={steps} L1={err:.5} dmass={:e} dE={:e}", (t1.mass - t0.mass) / t0.mass, (t1.total_energy() - t0.total_energy()) / t0.total_energy());
    }
}
