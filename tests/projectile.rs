//! Rigid projectile coupled to the Eulerian target (issue 5, first part): occupancy from the
//! exact geometry, momentum exchange, exclusion of the target from the body. A reduced
//! Forrestal case (16 mm cells, 0.15 ms); the full study is `scenes/forrestal2003/`.

mod common;
use common::*;

fn reduced_with(controls: &[(&str, f64)]) -> (cel3d::sim::Simulation, cel3d::scene::RunSpec) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/forrestal2003/v378.6.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("end_time = 0.03", "end_time = 1.5e-4");
    let (mut sim, spec) = cel3d::scene::parse_scaled(&text, &path, Some(0.016)).unwrap();
    sim.threads = 2;
    for (name, value) in controls {
        sim.set_control(name, *value).unwrap();
    }
    sim.initialize().unwrap();
    (sim, spec)
}

fn reduced() -> (cel3d::sim::Simulation, cel3d::scene::RunSpec) {
    reduced_with(&[])
}

#[test]
fn occupancy_matches_the_exact_volume() {
    let (sim, _) = reduced();
    let s = sim.running("t").unwrap();
    let pc = s.projectile.as_ref().unwrap();
    let g = &s.grid;
    let mut v = 0.0;
    for k in g.irange(2) {
        for j in g.irange(1) {
            for i in g.irange(0) {
                v += pc.fraction[g.c(i, j, k)] * g.volume(i, j, k);
            }
        }
    }
    let exact = pc.body.geometry.volume() * pc.share;
    let err = v / exact - 1.0;
    println!(
        "occupancy: quarter volume {v:.6e} m^3 against {exact:.6e} (error {:.3}%), 16 mm cells, {}^3 samples",
        100.0 * err,
        pc.samples
    );
    // The body is aligned with the grid, so the sampling error is the lattice-point error of
    // its circular cross-section, which does not average out along the axis: measured at 16 mm
    // cells 2.1% with 4 x 4 points per cell (9.5 points per radius), 0.03% with 6 x 6 (14.3),
    // 0.6% with 8 x 8 (19); the default is 6. 1% is that lattice error at 14 points per radius.
    assert!(err.abs() < 0.01, "occupancy volume error {err}");
    // the body's volume is void at the start: no target inside it
    let vf = field(&sim, "volume_fraction/vacuum");
    let n = g.cells;
    let mut inside_target = 0.0;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let c = g.c(i + 2, j + 2, k + 2);
                let phi = pc.fraction[c];
                inside_target += (phi - vf[i + n[0] * (j + n[1] * k)]).max(0.0) * g.volume(i + 2, j + 2, k + 2);
            }
        }
    }
    assert!(inside_target < 1e-12, "target inside the body at the start: {inside_target}");
}

#[test]
fn penetration_conserves_momentum_and_keeps_the_target_out() {
    penetrate(&[]);
}

/// The alternative contact (docs/DESIGN.md, "The price of one cell"): half a cell of band and
/// the exclusion paid by the body.
#[test]
fn half_cell_contact_pays_the_exclusion_and_conserves_momentum() {
    penetrate(&[("contact_band", 0.5), ("exclusion_paid", 1.0)]);
}

fn penetrate(controls: &[(&str, f64)]) {
    let paid = controls.contains(&("exclusion_paid", 1.0));
    let (mut sim, spec) = reduced_with(controls);
    let (p0, m0) = {
        let s = sim.running("t").unwrap();
        let pc = s.projectile.as_ref().unwrap();
        (pc.share * pc.body.geometry.mass * pc.body.state.velocity[2], s.initial.total_momentum()[2])
    };
    let e0 = sim.running("t").unwrap().initial.total_energy();
    sim.advance_to(spec.end_time, |_, _| true).unwrap();
    {
        let s = sim.running("t").unwrap();
        let pc = s.projectile.as_ref().unwrap();
        let gap = pc.exclusion_work - pc.exclusion_paid;
        let de = s.totals().total_energy() - e0 - s.energy_unbalanced_total() - gap;
        println!(
            "energy: change {:.4e} J, remap unbalanced {:.4e}, exclusion work {:.4e} paid {:.4e}, balance {:.3e} of {:.4e}",
            s.totals().total_energy() - e0,
            s.energy_unbalanced_total(),
            pc.exclusion_work,
            pc.exclusion_paid,
            de,
            e0
        );
    }
    for name in sim.field_names() {
        assert!(field(&sim, &name).iter().all(|x| x.is_finite()), "{name} has a non-finite value");
    }
    let s = sim.running("t").unwrap();
    let t = s.totals();
    let pc = s.projectile.as_ref().unwrap();
    let dm = (t.total_momentum()[2] - m0) / p0;
    let embedded = pc.embedded_max / pc.share / pc.body.geometry.volume();
    println!(
        "reduced Forrestal 378.6 m/s, 16 mm, {} us: {} cycles, depth {:.4} m, velocity {:.2} m/s, filtered deceleration \
         {:.0} g, momentum change {dm:.2e} of the projectile's, largest target volume inside the body {embedded:.2e} of its \
         volume, target volume displaced by the exclusion {:.3e} m^3, exclusion work {:.3e} J, constraint dissipation \
         {:.3e} J",
        spec.end_time * 1e6,
        s.cycle,
        pc.flight.depth(&pc.body),
        pc.body.state.velocity[2],
        pc.flight.filtered / cel3d::io::G0,
        pc.displaced / pc.share,
        pc.exclusion_work / pc.share,
        pc.dissipated / pc.share
    );
    // with `exclusion_paid` the body pays for the target it squeezes out of its volume
    // (couple::pay_exclusion): the
    // impulse is solved for the work, so only cells the body no longer approaches fast enough
    // stay unpaid; at 378.6 m/s every cut cell is approached at about the striking speed, so at
    // most 1% of the work may stay unpaid (energy created)
    let gap = (pc.exclusion_work - pc.exclusion_paid).abs();
    if paid {
        assert!(
            pc.exclusion_work > 0.0 && gap < 0.01 * pc.exclusion_work,
            "exclusion work {} J, paid {} J",
            pc.exclusion_work,
            pc.exclusion_paid
        );
    } else {
        assert_eq!(pc.exclusion_paid, 0.0, "the default contact pays nothing");
    }
    // acceptance: total momentum to 1% of the projectile's until waves reach the outer faces
    // (the elastic wave reaches the lateral faces at 0.5 m after ~0.17 ms)
    assert!(dm.abs() < 0.01, "momentum change {dm}");
    // no embedding: at most 1% of the body's volume holds target at any step
    assert!(embedded < 0.01, "embedded {embedded}");
    // the projectile has entered and is decelerating
    assert!(pc.flight.depth(&pc.body) > 0.02);
    assert!(pc.body.state.velocity[2] < 378.6 && pc.flight.filtered > 0.0);
}
