//! Spherical cavity expansion (`cel3d::cavity`): the one-dimensional Lagrangian code checked
//! against Hill's exact quasi-static solution, and the resistance the HJC presets imply,
//! converged in the zoning. This is the target model's own penetration resistance, independent
//! of the Eulerian solver and of the projectile coupling (docs/VALIDATION.md, "What the target
//! model implies").

use cel3d::cavity::{self, Options};
use cel3d::hjc::{Hjc, HjcParams};

fn preset(name: &str) -> Hjc {
    match cel3d::presets::material(name, "c").unwrap().model {
        cel3d::materials::Model::Hjc(h) => h,
        _ => unreachable!(),
    }
}

/// HJC reduced to an elastic-perfectly plastic solid: B = 0 (no pressure hardening), C = 0,
/// an elastic stage up to 5 GPa (so bulk modulus P_crush / mu_crush = 20 GPa throughout), no
/// damage (D1 huge), flow stress A fc = 100 MPa.
fn elastic_plastic() -> Hjc {
    let p = HjcParams {
        density: 2000.0,
        shear_modulus: 7.9e9,
        a: 1.0,
        b: 0.0,
        c: 0.0,
        n: 1.0,
        fc: 100.0e6,
        t: 1.0e9,
        efmin: 1.0e6,
        eps0: 1.0,
        smax: 10.0,
        p_crush: 5.0e9,
        mu_crush: 0.25,
        p_lock: 6.0e9,
        mu_lock: 0.3,
        d1: 1.0e6,
        d2: 1.0,
        k1: 20.0e9,
        k2: 0.0,
        k3: 0.0,
    };
    Hjc::new(p).unwrap()
}

#[test]
fn hill_quasi_static_cavity_pressure() {
    let h = elastic_plastic();
    let exact = cavity::hill_pressure(100.0e6, 20.0e9, 7.9e9);
    let opt = Options { ratio: 3.0, ..Options::default() };
    // the wall stress is sigma_static + b rho V^2: extrapolate the two slow expansions to V = 0
    let runs: Vec<_> = [10.0, 20.0].iter().map(|&v| cavity::expand(h, v, opt)).collect();
    let (r, b) = cavity::fit(h.p.density, &runs);
    let err = (r - exact) / exact;
    println!(
        "Hill: exact {:.2} MPa, 1D code {:.2} MPa (error {:+.3}%), dynamic coefficient {b:.2}; V=10: {:.2}, V=20: {:.2} MPa; zones {}, steps {} + {}",
        exact / 1e6,
        r / 1e6,
        100.0 * err,
        runs[0].wall_stress / 1e6,
        runs[1].wall_stress / 1e6,
        runs[0].zones,
        runs[0].steps,
        runs[1].steps
    );
    // Hill's solution neglects the elastic strains' effect on the plastic zone's geometry
    // (order y/E = 0.5%) and the code starts from a finite cavity: 1% covers both
    assert!(err.abs() < 0.01, "cavity pressure {r} vs Hill {exact}");
}

#[test]
fn hjc_presets_resistance_is_converged_in_the_zoning() {
    for name in ["hjc-23mpa", "hjc-48mpa"] {
        let h = preset(name);
        let mut fits = Vec::new();
        for zones in [10, 20] {
            let opt = Options { zones_per_a0: zones, ..Options::default() };
            let runs: Vec<_> = [25.0, 50.0, 100.0, 200.0].iter().map(|&v| cavity::expand(h, v, opt)).collect();
            let (r, b) = cavity::fit(h.p.density, &runs);
            let s_forrestal = 82.6 * (h.p.fc / 1e6).powf(-0.544);
            println!(
                "{name}: {zones} zones/a0: R = {:.1} MPa = {:.2} fc (Forrestal S = {s_forrestal:.2}), B = {b:.2}; wall stress {} MPa; comminuted to {:.2} a, plastic to {:.2} a at 25 m/s",
                r / 1e6,
                r / h.p.fc,
                runs.iter().map(|e| format!("{:.1}", e.wall_stress / 1e6)).collect::<Vec<_>>().join("/"),
                runs[0].comminuted_ratio,
                runs[0].plastic_ratio
            );
            fits.push(r);
        }
        // halving the zone size changes R by less than 2% (first-order in the zoning at
        // worst, so the 20-zone value is within about that of the converged one)
        let change = (fits[1] - fits[0]) / fits[1];
        assert!(change.abs() < 0.02, "{name}: R changed by {change} with the zoning");
    }
}

#[test]
fn forrestal_equation_reproduces_the_reference_table() {
    // data/reference/penetration.md section 3: 13 kg, d = 76.2 mm, CRH 3, fc = 23 MPa,
    // rho = 2040, S = 82.6 fc^-0.544; the table is given to 1 mm
    let s = 82.6 * 23.0f64.powf(-0.544);
    let table = [(139.3, 0.156), (200.0, 0.240), (250.0, 0.330), (283.7, 0.401), (336.6, 0.529), (378.6, 0.643)];
    for (v, p) in table {
        let got = cavity::forrestal_depth(13.0, 0.0381, 3.0, 2040.0, s * 23.0e6, v);
        assert!((got - p).abs() <= 0.0005 + 1e-12, "{v} m/s: {got} vs {p}");
    }
    // and the public check case: 0.906 kg, d = 26.9 mm, CRH 2, 277 m/s, fc 35.2 MPa,
    // rho 2370, S = 12: P = 167.2 mm
    let got = cavity::forrestal_depth(0.906, 0.01345, 2.0, 2370.0, 12.0 * 35.2e6, 277.0);
    assert!((got - 0.1672).abs() < 0.0005, "check case {got}");
}

/// `cel3d cavity-expansion --set NAME=VALUE` changes the named HJC parameters of the preset and
/// nothing else: setting the preset's own fc gives its output byte for byte, a new fc gives
/// the library's expansion of the preset with that fc (the figures of docs/VALIDATION.md,
/// "The fc series"), and an unknown name or a bad value is an error naming the argument.
#[test]
fn cavity_command_sets_hjc_parameters_by_name() {
    let run = |extra: &[&str]| {
        let mut args = vec!["cavity-expansion", "--material", "hjc-48mpa", "--speeds", "100,200", "--zones", "10"];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_cel3d")).args(&args).output().unwrap()
    };
    let table = |o: &std::process::Output| {
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        text.lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>().join("\n")
    };
    let plain = run(&[]);
    let same = run(&["--set", "fc=48e6"]);
    assert!(plain.status.success() && same.status.success());
    assert_eq!(table(&plain), table(&same));
    let changed = run(&["--set", "fc=20e6"]);
    assert!(changed.status.success());
    let mut h = preset("hjc-48mpa");
    h = Hjc::new(HjcParams { fc: 20.0e6, ..h.p }).unwrap();
    let opt = Options { zones_per_a0: 10, ..Options::default() };
    let runs: Vec<_> = [100.0, 200.0].iter().map(|&v| cavity::expand(h, v, opt)).collect();
    let (r, _) = cavity::fit(h.p.density, &runs);
    let expected = format!("R = {r:.4e} Pa");
    assert!(table(&changed).contains(&expected), "{} lacks {expected}", table(&changed));
    for bad in ["bogus=1", "fc", "fc=-1", "fc=abc"] {
        let o = run(&["--set", bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && (err.contains("'set'") || err.contains("'fc'")), "{bad}: {err}");
    }
}
