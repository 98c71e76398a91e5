//! Rigid projectile coupled to the Eulerian target (issue 5, first part): occupancy from the
//! exact geometry, momentum exchange, exclusion of the target from the body. A reduced
//! Forrestal case (16 mm cells, 0.15 ms); the full study is `scenes/forrestal2003/`.

mod common;
use common::*;

/// A Forrestal scene (`scenes/forrestal2003/NAME`) with the text edits (each must apply),
/// rescaled to `cell`, on `threads`, with the controls set, initialised.
fn shot(
    name: &str,
    edits: &[(&str, &str)],
    cell: f64,
    threads: usize,
    controls: &[(&str, f64)],
) -> (cel3d::sim::Simulation, cel3d::scene::RunSpec) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/forrestal2003").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (a, b) in edits {
        assert!(text.contains(a), "scene line {a}");
        text = text.replace(a, b);
    }
    let (mut sim, spec) = cel3d::scene::parse_scaled(&text, &path, Some(cell)).unwrap();
    sim.threads = threads;
    for (name, value) in controls {
        sim.set_control(name, *value).unwrap();
    }
    sim.initialize().unwrap();
    (sim, spec)
}

fn reduced_with(controls: &[(&str, f64)]) -> (cel3d::sim::Simulation, cel3d::scene::RunSpec) {
    shot("v378.6.toml", &[("end_time = 0.03", "end_time = 1.5e-4")], 0.016, 2, controls)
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

/// `couple::pay_exclusion` at reach 1 pays what a cut cell's own nodes cannot. The 378.6 m/s
/// body starts with its tip 0.1 m inside the target (carved out) on a full model (no symmetry
/// planes, so no mirror images share the nodes); the 8 nodes of a cut cell on the nose are set
/// to the body's velocity (no relative approach left), and only that cell is given 1 J of
/// exclusion work. Reach 0 pays nothing; reach 1 (the 64 nodes of the 27 cells around) pays
/// it: the body's kinetic energy loss less the target's gain equals the work within 1e-4 (the
/// impulse is solved for the nodes' mean approach and neglects the body's own recoil,
/// j^2 / 2m: 1e-5 of the work here, j = 0.014 N s on the 13 kg body), and total momentum (target + body) is unchanged to
/// 1e-12 of the body's (round-off). Where several cells' node sets overlap (neighbouring cut
/// cells, or a cell and its mirror image), their impulses add on the shared nodes and the
/// payment falls short of the work by the cross terms; the driver asks that shortfall again
/// in further passes (`Solver::move_projectile`).
#[test]
fn exclusion_work_the_cut_cell_cannot_pay_is_paid_one_cell_out() {
    use cel3d::kernels::couple;
    let edits = [
        ("x_lo = \"symmetry\"", "x_lo = \"outflow\""),
        ("y_lo = \"symmetry\"", "y_lo = \"outflow\""),
        (
            "x = { segments = [[0.0, 0.12, 0.008, 0.008], [0.12, 0.5, 0.008, 0.032]] }",
            "x = { segments = [[-0.2, 0.2, 0.008, 0.008]] }",
        ),
        (
            "y = { segments = [[0.0, 0.12, 0.008, 0.008], [0.12, 0.5, 0.008, 0.032]] }",
            "y = { segments = [[-0.2, 0.2, 0.008, 0.008]] }",
        ),
        ("lo = [0.0, 0.0, 0.0]", "lo = [-0.2, -0.2, 0.0]"),
        ("tip = [0.0, 0.0, -0.002]", "tip = [0.0, 0.0, 0.1]"),
    ];
    let (mut sim, _) = shot("v378.6.toml", &edits, 0.016, 1, &[("contact_band", 0.5), ("exclusion_paid", 1.0)]);
    let s = sim.solver.as_mut().unwrap();
    let g = s.grid.clone();
    let pc = s.projectile.as_ref().unwrap();
    assert_eq!(pc.mirror, [false; 3]);
    // a cut cell of the nose, half full of the body, 0.05 m behind the tip
    let tip = pc.body.tip()[2];
    let mut cut = None;
    for k in pc.block[2].clone() {
        for j in pc.block[1].clone() {
            for i in pc.block[0].clone() {
                let z = 0.5 * (g.nodes[2][k] + g.nodes[2][k + 1]);
                let phi = pc.fraction[g.c(i, j, k)];
                if cut.is_none() && (tip - z - 0.05).abs() < 0.008 && phi > 0.3 && phi < 0.7 {
                    cut = Some((i, j, k));
                }
            }
        }
    }
    let (i, j, k) = cut.expect("a cut cell on the nose");
    let c = g.c(i, j, k);
    let v_body = pc.body.state.velocity;
    let p_body = pc.body.geometry.mass * v_body[2];
    for q in 0..8 {
        let n = g.n(i + (q & 1), j + ((q >> 1) & 1), k + (q >> 2));
        for (vel, v) in s.fields.velocity0.iter_mut().zip(v_body) {
            vel[n] = v;
        }
    }
    let work = 1.0;
    let before = s.totals();
    let mut paid = [0.0; 2];
    let mut solved = vec![0.0; g.cell_len()];
    for reach in 0..=1 {
        let pc = s.projectile.as_mut().unwrap();
        pc.cell_work.iter_mut().for_each(|w| *w = 0.0);
        pc.cell_work[c] = work - paid.iter().sum::<f64>();
        let ke0 = pc.body.kinetic_energy();
        let (ex, gain, _) = couple::pay_exclusion(
            &g,
            &pc.body,
            &pc.block,
            pc.mirror,
            reach,
            &mut pc.cell_work,
            &mut solved,
            &s.fields.mats,
            &mut s.fields.velocity0,
            &mut pc.pay_rate,
            |_| {},
        );
        let e = couple::Exchange::from_sums(&ex, 0);
        pc.body.apply_impulse(e.impulse, e.angular);
        paid[reach] = ke0 - pc.body.kinetic_energy() - gain.value();
    }
    println!("cut cell ({i}, {j}, {k}): paid at reach 0 {:.3e} J, at reach 1 {:.9e} J of {work} J", paid[0], paid[1]);
    assert!(paid[0].abs() < 1e-9 * work, "reach 0 paid {} J", paid[0]);
    assert!((paid[0] + paid[1] - work).abs() < 1e-4 * work, "paid {} J of {work} J", paid[0] + paid[1]);
    let dp = s.totals().total_momentum()[2] - before.total_momentum()[2];
    assert!(dp.abs() < 1e-12 * p_body, "momentum change {dp} of {p_body}");
}

/// The half-cell contact on a slow shot, where the cut cells' own nodes already move with the
/// body and cannot pay the exclusion: the whole 139.3 m/s Forrestal shot at 32 mm cells (to
/// 2.9 ms, where the runner finds it at rest). The payment's later passes (the nodes one cell
/// out, and the overlap's shortfall asked again) must leave unpaid less than 0.5% of the
/// striking kinetic energy, and the total energy (open faces counted) must balance to 0.5%,
/// the energy tolerance of the verification problems (Sedov). Measured here: 0.03% unpaid,
/// balance +0.14%. The runner's run of the same shot (`cel3d run` with these controls at 32 mm,
/// its output times cutting some steps): 0.19% and +0.30%, against 1.0% and +1.14% when only the
/// cut cells' own nodes paid (the code before 2026-12-21).
#[test]
fn half_cell_contact_pays_the_exclusion_of_a_slow_shot() {
    let (mut sim, _) = shot("v139.3.toml", &[], 0.032, 2, &[("contact_band", 0.5), ("exclusion_paid", 1.0)]);
    sim.advance_to(2.9e-3, |_, _| true).unwrap();
    let s = sim.running("t").unwrap();
    let pc = s.projectile.as_ref().unwrap();
    let ke0 = 0.5 * pc.body.geometry.mass * 139.3f64.powi(2) * pc.share;
    let unpaid = (pc.exclusion_work - pc.exclusion_paid) / ke0;
    let (_, _, energy_in) = s.crossing_total();
    let t = s.totals();
    let balance = (t.total_energy() + s.energy_absorbed_total() - energy_in - s.initial.total_energy())
        / s.initial.total_energy();
    println!(
        "139.3 m/s, 32 mm, {} cycles: depth {:.4} m, velocity {:.2} m/s, exclusion work {:.4e} J, paid {:.4e} J, \
         unpaid {:.3}% of the striking kinetic energy, energy balance {:+.3}%",
        s.cycle,
        pc.flight.depth(&pc.body),
        pc.body.state.velocity[2],
        pc.exclusion_work,
        pc.exclusion_paid,
        100.0 * unpaid,
        100.0 * balance
    );
    assert!(pc.body.state.velocity[2] < 5.0, "still moving at {} m/s", pc.body.state.velocity[2]);
    assert!(unpaid.abs() < 0.005, "unpaid {unpaid} of the kinetic energy");
    assert!(balance.abs() < 0.005, "energy balance {balance}");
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
