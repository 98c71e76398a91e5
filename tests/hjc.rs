//! HJC concrete model (seed Eqs. 9-14) through the material-point driver, checked against the
//! equations evaluated independently here from the parameters in
//! `data/reference/materials.toml` (seed Tables 4 and 5), not from the crate's presets.

use cel3d::material_point::{PathKind, Row, run};

/// The seed's parameters, read from the reference file.
#[derive(Clone, Copy, Debug)]
struct Ref {
    fc: f64,
    a: f64,
    b: f64,
    c: f64,
    n: f64,
    t: f64,
    efmin: f64,
    eps0: f64,
    smax: f64,
    p_crush: f64,
    mu_crush: f64,
    p_lock: f64,
    mu_lock: f64,
    d1: f64,
    d2: f64,
    k1: f64,
    k2: f64,
    k3: f64,
    /// End of the crushing line: where the dense curve reaches P_lock (bisection).
    mu_plock: f64,
}

fn reference(section: &str) -> Ref {
    let t: toml::Table = include_str!("../data/reference/materials.toml").parse().unwrap();
    let g = |k: &str| {
        let v = &t[section][k];
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap()
    };
    let mut r = Ref {
        fc: g("fc"),
        a: g("A"),
        b: g("B"),
        c: g("C"),
        n: g("N"),
        t: g("T"),
        efmin: g("efmin"),
        eps0: g("eps0"),
        smax: g("smax"),
        p_crush: g("p_crush"),
        mu_crush: g("mu_crush"),
        p_lock: g("p_lock"),
        mu_lock: g("mu_lock"),
        d1: g("D1"),
        d2: g("D2"),
        k1: g("K1"),
        k2: g("K2"),
        k3: g("K3"),
        mu_plock: 0.0,
    };
    let (mut lo, mut hi) = (r.mu_lock, 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if r.dense(mid) < r.p_lock { lo = mid } else { hi = mid }
    }
    r.mu_plock = 0.5 * (lo + hi);
    r
}

impl Ref {
    /// Eq. 11 third line with Eq. 12.
    fn dense(&self, mu: f64) -> f64 {
        let mb = (mu - self.mu_lock) / (1.0 + self.mu_lock);
        self.k1 * mb + self.k2 * mb.powi(2) + self.k3 * mb.powi(3)
    }
    fn k_el(&self) -> f64 {
        self.p_crush / self.mu_crush
    }
    /// Eq. 11 (loading).
    fn load(&self, mu: f64) -> f64 {
        if mu <= self.mu_crush {
            mu * self.k_el()
        } else if mu <= self.mu_plock {
            self.p_crush + (self.p_lock - self.p_crush) / (self.mu_plock - self.mu_crush) * (mu - self.mu_crush)
        } else {
            self.dense(mu)
        }
    }
    /// Eqs. 13-14: unloading modulus after compaction to mu_max.
    fn k_unload(&self, mu_max: f64) -> f64 {
        if mu_max <= self.mu_crush {
            self.k_el()
        } else if mu_max <= self.mu_plock {
            let f = (mu_max - self.mu_crush) / (self.mu_plock - self.mu_crush);
            (1.0 - f) * self.k_el() + f * self.k1
        } else {
            self.k1
        }
    }
    fn pressure(&self, mu: f64, mu_max: f64, d: f64) -> f64 {
        let p = if mu >= mu_max { self.load(mu) } else { self.load(mu_max) - self.k_unload(mu_max) * (mu_max - mu) };
        p.max(-self.t * (1.0 - d))
    }
    fn mu_p(&self, mu_max: f64) -> f64 {
        if mu_max <= self.mu_crush { 0.0 } else { mu_max - self.load(mu_max) / self.k_unload(mu_max) }
    }
    /// Eq. 10 denominator.
    fn ef(&self, p: f64) -> f64 {
        let x = p / self.fc + self.t / self.fc;
        if x <= 0.0 { self.efmin } else { (self.d1 * x.powf(self.d2)).max(self.efmin) }
    }
    /// Eq. 9 with the tensile branch and the cap.
    fn strength(&self, p: f64, d: f64, rate: f64) -> f64 {
        let ps = p / self.fc;
        let base = if ps >= 0.0 {
            self.a * (1.0 - d) + self.b * ps.powf(self.n)
        } else {
            let cut = self.t / self.fc * (1.0 - d);
            if cut > 0.0 { self.a * (1.0 - d) * (1.0 + ps / cut).max(0.0) } else { 0.0 }
        };
        let factor = (1.0 + self.c * (rate / self.eps0).ln()).max(1.0);
        (base * factor).min(self.smax) * self.fc
    }
}

fn model(preset: &str) -> cel3d::hjc::Hjc {
    match cel3d::presets::material(preset, "c").unwrap().model {
        cel3d::materials::Model::Hjc(h) => h,
        _ => unreachable!(),
    }
}

const PRESETS: [(&str, &str); 2] = [("hjc-23mpa", "hjc_23mpa"), ("hjc-48mpa", "hjc_48mpa")];

/// Replays a path with the reference equations (running mu_max, Eq. 10 integrated from the
/// driver's plastic-strain increments) and returns the largest pressure error, in units of
/// max(|P|, P_crush), and the largest damage error.
fn replay(r: &Ref, rows: &[Row]) -> (f64, f64) {
    let (mut mu_max, mut d) = (0.0f64, 0.0f64);
    let (mut ep_err, mut d_err) = (0.0f64, 0.0f64);
    for w in rows.windows(2) {
        let (prev, row) = (w[0], w[1]);
        // shear damage at the start-of-step pressure, then compaction damage
        let p_yield = r.pressure(prev.mu, mu_max, d);
        d = (d + (row.plastic_strain - prev.plastic_strain) / r.ef(p_yield)).min(1.0);
        if row.mu > mu_max {
            d = (d + (r.mu_p(row.mu) - r.mu_p(mu_max)).max(0.0) / r.ef(r.load(row.mu))).min(1.0);
            mu_max = row.mu;
        }
        assert_eq!(row.mu_max, mu_max, "step {}: mu_max", row.step);
        let p = r.pressure(row.mu, mu_max, d);
        ep_err = ep_err.max((row.pressure - p).abs() / p.abs().max(r.p_crush));
        d_err = d_err.max((row.damage - d).abs());
    }
    (ep_err, d_err)
}

// Tolerance 1e-10: the driver and this replay evaluate the same closed-form expressions in a
// different order; their round-off is ~1e-15 of the largest pressure of the path (a few GPa),
// i.e. < 1e-12 in units of max(|P|, P_crush). Anything above 1e-10 is a formula difference.
const P_TOL: f64 = 1e-10;

#[test]
fn pressure_paths_match_eqs_11_to_14() {
    for (preset, sec) in PRESETS {
        let h = model(preset);
        let r = reference(sec);
        assert!((h.mu_plock - r.mu_plock).abs() < 1e-12, "{preset}: mu_plock {} vs {}", h.mu_plock, r.mu_plock);
        let stages = [
            ("elastic", 0.5 * r.mu_crush),
            ("crushing", 0.5 * (r.mu_crush + r.mu_plock)),
            ("dense", r.mu_plock + 0.5 * (r.mu_plock - r.mu_lock)),
        ];
        let mut cases: Vec<(String, PathKind, f64)> = vec![
            ("hydrostatic to 2 mu_plock".into(), PathKind::Hydrostatic, 2.0 * r.mu_plock),
            ("uniaxial strain to 2 mu_plock".into(), PathKind::UniaxialStrain, 2.0 * r.mu_plock),
            ("hydrostatic tension to 3 T/K".into(), PathKind::Hydrostatic, -3.0 * r.t / r.k_el()),
        ];
        for (name, mu) in stages {
            cases.push((format!("load-unload-reload in the {name} stage"), PathKind::LoadUnload, mu));
        }
        for (name, kind, to) in cases {
            let rows = run(h, kind, to, 60, 1.0).unwrap();
            assert!(rows.len() > 50, "{name}: {} points", rows.len());
            let (pe, de) = replay(&r, &rows);
            println!("{preset} {name}: {} points, pressure error {pe:.2e}, damage error {de:.2e}", rows.len());
            assert!(pe < P_TOL, "{preset} {name}: pressure error {pe:e}");
            assert!(de < 1e-12, "{preset} {name}: damage error {de:e}");
            if kind == PathKind::LoadUnload {
                // the unloading leg crosses the tension limit
                let pmin = rows.iter().map(|x| x.pressure).fold(f64::INFINITY, f64::min);
                let dmin = rows.iter().rev().find(|x| x.pressure == pmin).unwrap().damage;
                assert!((pmin + r.t * (1.0 - dmin)).abs() < 1e-6 * r.t, "{preset} {name}: tension limit {pmin}");
                // reloading returns to the loading curve beyond mu_max
                let last = rows.last().unwrap();
                assert!((last.pressure - r.load(last.mu)).abs() < P_TOL * r.load(last.mu));
            }
        }
    }
}

#[test]
fn triaxial_yield_matches_eq_9_and_damage_eq_10() {
    for (preset, sec) in PRESETS {
        let h = model(preset);
        let r = reference(sec);
        for &rate in &[1e-3, 1.0, 1e2, 1e4] {
            for conf in [0.5 * r.fc, r.fc, 2.0 * r.fc, 4.0 * r.fc] {
                let n = 100;
                let rows = run(h, PathKind::Triaxial { confinement: conf }, 0.02, n, rate).unwrap();
                // the lateral stress is held at the confinement
                for row in &rows[n + 1..] {
                    assert!(
                        (row.stress_y + conf).abs() < 1e-6 * conf,
                        "{preset} rate {rate} step {}: lateral {}",
                        row.step,
                        row.stress_y
                    );
                }
                let (mut plastic, mut worst) = (0, 0.0f64);
                let mut d = 0.0;
                let mut mu_max = 0.0f64;
                for w in rows.windows(2) {
                    let (prev, row) = (w[0], w[1]);
                    let dep = row.plastic_strain - prev.plastic_strain;
                    // the return uses the start-of-step pressure and damage
                    let p_yield = r.pressure(prev.mu, mu_max, d);
                    if dep > 0.0 {
                        // equivalent deviatoric rate of the step's velocity gradient
                        let dt = row.time - prev.time;
                        let fx = (-(row.strain_x - prev.strain_x)).exp();
                        let j = (1.0 + prev.mu) / (1.0 + row.mu); // new / old volume = fx fy^2
                        let fy = (j / fx).sqrt();
                        let rate_eq = 2.0 / 3.0 * ((fx - 1.0) / dt - (fy - 1.0) / dt).abs();
                        let y = r.strength(p_yield, d, rate_eq);
                        worst = worst.max((row.von_mises - y).abs() / y);
                        plastic += 1;
                    }
                    d = (d + dep / r.ef(p_yield)).min(1.0);
                    if row.mu > mu_max {
                        d = (d + (r.mu_p(row.mu) - r.mu_p(mu_max)).max(0.0) / r.ef(r.load(row.mu))).min(1.0);
                        mu_max = row.mu;
                    }
                }
                let last = rows.last().unwrap();
                println!(
                    "{preset} rate {rate:e} confinement {:.0} MPa: {plastic} plastic steps, yield error {worst:.2e}, \
                     eps_p {:.4}, D {:.4} (replayed {d:.4})",
                    conf / 1e6,
                    last.plastic_strain,
                    last.damage
                );
                assert!(plastic > 20, "{preset}: only {plastic} plastic steps");
                // 1e-9: the rate is reconstructed here from the printed stretches (round-off
                // ~1e-13 in the rate, times C ln); the yield stress itself is closed form.
                assert!(worst < 1e-9, "{preset} confinement {conf}: yield error {worst:e}");
                assert!((last.damage - d).abs() < 1e-12, "{preset}: damage {} vs {d}", last.damage);
            }
        }
    }
}

#[test]
fn driver_rejects_bad_paths() {
    let h = model("hjc-48mpa");
    assert!(run(h, PathKind::Hydrostatic, 0.1, 0, 1.0).is_err());
    assert!(run(h, PathKind::Hydrostatic, f64::NAN, 10, 1.0).is_err());
    assert!(run(h, PathKind::Hydrostatic, 0.1, 10, -1.0).is_err());
    assert!(run(h, PathKind::LoadUnload, -0.1, 10, 1.0).is_err());
    assert!(run(h, PathKind::Triaxial { confinement: -1.0 }, 0.01, 10, 1.0).is_err());
}

#[test]
fn scene_hjc_table_takes_a_base_and_overrides() {
    let scene = |table: &str| {
        format!(
            "[grid]\nx = {{ lo = 0.0, hi = 0.01, cells = 4 }}\ny = {{ lo = 0.0, hi = 0.01, cells = 1 }}\n\
             z = {{ lo = 0.0, hi = 0.01, cells = 1 }}\n[[materials]]\nname = \"c\"\nmodel = \"hjc\"\n{table}\n\
             [[regions]]\nmaterial = \"c\"\nshape = \"all\"\ndensity = 2440.0\nsie = 0.0\n[run]\nend_time = 1e-6\n"
        )
    };
    let path = std::path::Path::new("hjc.toml");
    let (sim, _) = cel3d::scene::parse(&scene("[materials.hjc]\nbase = \"hjc-48mpa\"\nfc = 50.0e6"), path).unwrap();
    let cel3d::materials::Model::Hjc(h) = sim.materials[0].model else { panic!() };
    assert_eq!(h.p.fc, 50.0e6);
    assert_eq!(h.p.t, 4.0e6);
    let err = |t: &str| cel3d::scene::parse(&scene(t), path).err().unwrap().message;
    assert!(err("[materials.hjc]\nbase = \"hjc-48mpa\"\nfcc = 1.0").contains("unknown parameter 'fcc'"));
    assert!(err("[materials.hjc]\nfc = 48.0e6").contains("parameter 'density' is not set"));
    assert!(err("[materials.hjc]\nbase = \"hjc-48mpa\"\nmu_lock = 0.0001").contains("mu_lock"));
    assert!(err("").contains("needs a [materials.hjc] table"));
}

#[test]
fn material_point_command_writes_the_csv() {
    let dir = std::env::temp_dir().join(format!("cel3d_mp_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tx.csv");
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_cel3d")).args(args).output().unwrap();
    let o = run(&[
        "material-point",
        "--material",
        "hjc-23mpa",
        "--path",
        "triaxial",
        "--confinement",
        "23e6",
        "--to",
        "0.01",
        "--steps",
        "40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], cel3d::material_point::HEADER);
    assert_eq!(lines.len(), 1 + 81, "header + initial state + 2 legs of 40 steps");
    // the same rows as the library call
    let rows = run_lib();
    let last: Vec<f64> = lines[81].split(',').skip(1).map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[4], rows.last().unwrap().pressure);
    let bad =
        run(&["material-point", "--material", "steel-4340", "--path", "hydrostatic", "--to", "0.1", "--out", "x.csv"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not an HJC material"));
    let bad =
        run(&["material-point", "--material", "hjc-48mpa", "--path", "triaxial", "--to", "0.1", "--out", "x.csv"]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--confinement"));
    std::fs::remove_dir_all(&dir).ok();
}

fn run_lib() -> Vec<Row> {
    run(model("hjc-23mpa"), PathKind::Triaxial { confinement: 23e6 }, 0.01, 40, 1.0).unwrap()
}
