//! The Holmquist-Johnson-Cook (HJC) concrete model, seed Eqs. 9-14, as pure functions of the
//! material state. The solver's kernels (`eos`, `pdv`, `strength`) and the material-point driver
//! (`cel3d material-point`, [`MaterialPoint`]) call these same functions; there is no second
//! implementation. Every choice where published HJC implementations differ is stated in
//! `docs/MATERIALS.md`.
//!
//! State per material point: density (hence mu = rho/rho0 - 1), the historical maximum
//! `mu_max`, damage `D` in [0, 1], deviatoric stress and equivalent plastic strain.
//!
//! * Pressure (Eqs. 11-14): loading curve elastic `K_el mu` up to (mu_crush, P_crush), the
//!   crushing line to (mu_plock, P_lock), and the dense curve `K1 mb + K2 mb^2 + K3 mb^3`,
//!   mb = (mu - mu_lock)/(1 + mu_lock). `mu_lock` is the zero-pressure intercept of the dense
//!   curve (as in the HJC paper and LS-DYNA); `mu_plock` is where the dense curve reaches P_lock,
//!   so the curve is continuous. Below `mu_max` the material unloads and reloads on the line
//!   through (mu_max, P(mu_max)) with the modulus of Eq. 14 (`F` measured to mu_plock), K1 once
//!   dense. Tension is limited to -T(1 - D).
//! * Strength (Eq. 9): sigma* = [A(1 - D) + B P*^N] (1 + C ln eps_dot*), the rate term clamped
//!   below at 1, the total capped at Smax; for P < 0 the cohesive part falls linearly to zero at
//!   the cutoff P* = -T*(1 - D).
//! * Damage (Eq. 10): dD = (d eps_p + d mu_p) / max(D1 (P* + T*)^D2, EFMIN), with d mu_p the
//!   growth of the permanent compaction `mu_max - P(mu_max)/K_unload(mu_max)` (only positive
//!   increments count), D clamped to [0, 1].

use crate::error::{CelError, Result, check_finite, check_non_negative, check_positive};

/// HJC parameters in SI (Pa, kg/m^3, 1/s), as in seed Tables 4 and 5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HjcParams {
    /// Reference density rho0, kg/m^3.
    pub density: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Normalised cohesive strength A.
    pub a: f64,
    /// Normalised pressure hardening B.
    pub b: f64,
    /// Strain-rate coefficient C.
    pub c: f64,
    /// Pressure hardening exponent N.
    pub n: f64,
    /// Uniaxial compressive strength fc, Pa.
    pub fc: f64,
    /// Maximum tensile hydrostatic pressure T, Pa.
    pub t: f64,
    /// Smallest plastic strain to fracture EFMIN.
    pub efmin: f64,
    /// Reference strain rate eps0, 1/s.
    pub eps0: f64,
    /// Normalised maximum strength Smax.
    pub smax: f64,
    /// Crushing pressure, Pa.
    pub p_crush: f64,
    /// Crushing volumetric strain.
    pub mu_crush: f64,
    /// Locking pressure, Pa.
    pub p_lock: f64,
    /// Locking volumetric strain (zero-pressure intercept of the dense curve).
    pub mu_lock: f64,
    /// Damage constant D1.
    pub d1: f64,
    /// Damage exponent D2.
    pub d2: f64,
    /// Dense-curve coefficients K1, K2, K3, Pa.
    pub k1: f64,
    /// See `k1`.
    pub k2: f64,
    /// See `k1`.
    pub k3: f64,
}

/// Parameter names in the order of [`HjcParams::as_array`] (scene keys, API order, CSV).
pub const PARAMETER_NAMES: [&str; 20] = [
    "density",
    "shear_modulus",
    "A",
    "B",
    "C",
    "N",
    "fc",
    "T",
    "efmin",
    "eps0",
    "smax",
    "p_crush",
    "mu_crush",
    "p_lock",
    "mu_lock",
    "D1",
    "D2",
    "K1",
    "K2",
    "K3",
];

impl HjcParams {
    /// The parameters as an array in the order of [`PARAMETER_NAMES`].
    pub fn as_array(&self) -> [f64; 20] {
        [
            self.density,
            self.shear_modulus,
            self.a,
            self.b,
            self.c,
            self.n,
            self.fc,
            self.t,
            self.efmin,
            self.eps0,
            self.smax,
            self.p_crush,
            self.mu_crush,
            self.p_lock,
            self.mu_lock,
            self.d1,
            self.d2,
            self.k1,
            self.k2,
            self.k3,
        ]
    }
    /// Parameters from an array in the order of [`PARAMETER_NAMES`].
    pub fn from_array(v: [f64; 20]) -> HjcParams {
        HjcParams {
            density: v[0],
            shear_modulus: v[1],
            a: v[2],
            b: v[3],
            c: v[4],
            n: v[5],
            fc: v[6],
            t: v[7],
            efmin: v[8],
            eps0: v[9],
            smax: v[10],
            p_crush: v[11],
            mu_crush: v[12],
            p_lock: v[13],
            mu_lock: v[14],
            d1: v[15],
            d2: v[16],
            k1: v[17],
            k2: v[18],
            k3: v[19],
        }
    }
}

/// The HJC model: parameters plus the derived constants (elastic bulk modulus, end of the
/// crushing line). Build with [`Hjc::new`], which validates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hjc {
    /// The parameters.
    pub p: HjcParams,
    /// Elastic bulk modulus P_crush / mu_crush, Pa.
    pub k_elastic: f64,
    /// Volumetric strain where the dense curve reaches P_lock (end of the crushing line).
    pub mu_plock: f64,
}

impl Hjc {
    /// Validates the parameters and derives the constants. Every rejection names the parameter.
    pub fn new(p: HjcParams) -> Result<Hjc> {
        for (name, v) in PARAMETER_NAMES.iter().zip(p.as_array()) {
            check_finite(name, v)?;
        }
        check_positive("density", p.density)?;
        check_positive("shear_modulus", p.shear_modulus)?;
        check_positive("fc", p.fc)?;
        check_non_negative("A", p.a)?;
        check_non_negative("B", p.b)?;
        check_non_negative("C", p.c)?;
        check_positive("N", p.n)?;
        check_positive("T", p.t)?;
        check_positive("efmin", p.efmin)?;
        check_positive("eps0", p.eps0)?;
        check_positive("smax", p.smax)?;
        check_positive("p_crush", p.p_crush)?;
        check_positive("mu_crush", p.mu_crush)?;
        check_positive("D1", p.d1)?;
        check_non_negative("D2", p.d2)?;
        check_positive("K1", p.k1)?;
        if p.a + p.b <= 0.0 {
            return Err(CelError::arg("A", "A and B are both zero: the material has no strength; use a fluid model"));
        }
        if !(p.p_lock > p.p_crush) {
            return Err(CelError::arg("p_lock", format!("must exceed p_crush ({} <= {})", p.p_lock, p.p_crush)));
        }
        if !(p.mu_lock > p.mu_crush) {
            return Err(CelError::arg("mu_lock", format!("must exceed mu_crush ({} <= {})", p.mu_lock, p.mu_crush)));
        }
        // The dense curve must rise monotonically from mb = 0 through P_lock and beyond:
        // dP/dmb = K1 + 2 K2 mb + 3 K3 mb^2 > 0 for all mb >= 0.
        let (k1, k2, k3) = (p.k1, p.k2, p.k3);
        if k3 < 0.0 || (k2 < 0.0 && (k3 == 0.0 || k2 * k2 >= 3.0 * k1 * k3)) {
            return Err(CelError::arg(
                "K2",
                format!(
                    "the dense curve K1 mb + K2 mb^2 + K3 mb^3 must increase for mb >= 0 (K1 {k1}, K2 {k2}, K3 {k3})"
                ),
            ));
        }
        let mut h = Hjc { p, k_elastic: p.p_crush / p.mu_crush, mu_plock: 0.0 };
        // mu_plock: Newton on the monotone dense curve, from the linear estimate.
        let mut mb = p.p_lock / k1;
        for _ in 0..100 {
            let f = k1 * mb + k2 * mb * mb + k3 * mb * mb * mb - p.p_lock;
            let df = k1 + 2.0 * k2 * mb + 3.0 * k3 * mb * mb;
            let next = (mb - f / df).max(0.5 * mb);
            if (next - mb).abs() <= 1e-16 * mb {
                mb = next;
                break;
            }
            mb = next;
        }
        h.mu_plock = p.mu_lock + mb * (1.0 + p.mu_lock);
        let crush_slope = (p.p_lock - p.p_crush) / (h.mu_plock - p.mu_crush);
        if crush_slope > h.k_elastic {
            return Err(CelError::arg(
                "p_lock",
                format!(
                    "the crushing line (slope {crush_slope:.4e} Pa) is stiffer than the elastic stage \
                     (P_crush/mu_crush = {:.4e} Pa): pore crushing cannot stiffen the material",
                    h.k_elastic
                ),
            ));
        }
        Ok(h)
    }

    /// Dense curve (Eqs. 11-12, third stage): pressure and dP/dmu at mu.
    #[inline]
    pub fn dense(&self, mu: f64) -> (f64, f64) {
        let p = &self.p;
        let s = 1.0 + p.mu_lock;
        let mb = (mu - p.mu_lock) / s;
        let pr = p.k1 * mb + p.k2 * mb * mb + p.k3 * mb * mb * mb;
        let dp = (p.k1 + 2.0 * p.k2 * mb + 3.0 * p.k3 * mb * mb) / s;
        (pr, dp)
    }

    /// Loading curve (Eq. 11): pressure and tangent modulus dP/dmu at mu (mu < 0: elastic).
    #[inline]
    pub fn loading(&self, mu: f64) -> (f64, f64) {
        let p = &self.p;
        if mu <= p.mu_crush {
            (self.k_elastic * mu, self.k_elastic)
        } else if mu <= self.mu_plock {
            let slope = (p.p_lock - p.p_crush) / (self.mu_plock - p.mu_crush);
            (p.p_crush + slope * (mu - p.mu_crush), slope)
        } else {
            self.dense(mu)
        }
    }

    /// Unloading/reloading modulus after compaction to `mu_max` (Eqs. 13-14).
    #[inline]
    pub fn unloading_modulus(&self, mu_max: f64) -> f64 {
        let p = &self.p;
        if mu_max <= p.mu_crush {
            self.k_elastic
        } else if mu_max <= self.mu_plock {
            let f = (mu_max - p.mu_crush) / (self.mu_plock - p.mu_crush);
            (1.0 - f) * self.k_elastic + f * p.k1
        } else {
            p.k1
        }
    }

    /// Tension limit -T (1 - D), Pa.
    #[inline]
    pub fn tension_limit(&self, damage: f64) -> f64 {
        -self.p.t * (1.0 - damage)
    }

    /// Pressure and bulk wave modulus K (c^2 = K / rho0 ... see [`Hjc::eos`]) at volumetric
    /// strain `mu`, history `mu_max` and damage `damage`. `mu > mu_max` (a step that has not yet
    /// recorded its compaction) is on the loading curve.
    #[inline]
    pub fn pressure(&self, mu: f64, mu_max: f64, damage: f64) -> (f64, f64) {
        let (p, k) = if mu >= mu_max {
            let (pl, kt) = self.loading(mu);
            (pl, kt.max(self.unloading_modulus(mu)))
        } else {
            let (pm, kt) = self.loading(mu_max);
            let ku = self.unloading_modulus(mu_max);
            (pm + ku * (mu - mu_max), kt.max(ku))
        };
        (p.max(self.tension_limit(damage)), k)
    }

    /// Pressure and squared bulk sound speed at density `rho` (the HJC pressure does not depend
    /// on internal energy): c^2 = dP/drho = K / rho0 with the stiffer of the loading and the
    /// unloading modulus.
    #[inline]
    pub fn eos(&self, rho: f64, mu_max: f64, damage: f64) -> (f64, f64) {
        let mu = rho / self.p.density - 1.0;
        let (p, k) = self.pressure(mu, mu_max, damage);
        (p, k / self.p.density)
    }

    /// Permanent (plastic) volumetric strain after compaction to `mu_max`: the zero-pressure
    /// intercept of the unloading line, 0 in the elastic stage.
    #[inline]
    pub fn plastic_compaction(&self, mu_max: f64) -> f64 {
        if mu_max <= self.p.mu_crush { 0.0 } else { mu_max - self.loading(mu_max).0 / self.unloading_modulus(mu_max) }
    }

    /// Density at which the material has zero pressure given its history (for the free-surface
    /// relaxation): rho0 (1 + plastic_compaction).
    #[inline]
    pub fn zero_pressure_density(&self, mu_max: f64) -> f64 {
        self.p.density * (1.0 + self.plastic_compaction(mu_max))
    }

    /// Strain-rate factor of Eq. 9, max(1, 1 + C ln(rate / eps0)) (1 for rate <= 0).
    #[inline]
    pub fn rate_factor(&self, rate: f64) -> f64 {
        if rate > self.p.eps0 { 1.0 + self.p.c * (rate / self.p.eps0).ln() } else { 1.0 }
    }

    /// Normalised strength sigma* of Eq. 9 at pressure `pressure` (Pa), damage and equivalent
    /// strain rate (1/s).
    #[inline]
    pub fn normalised_strength(&self, pressure: f64, damage: f64, rate: f64) -> f64 {
        let p = &self.p;
        let ps = pressure / p.fc;
        let base = if ps >= 0.0 {
            p.a * (1.0 - damage) + p.b * ps.powf(p.n)
        } else {
            // tensile branch: the cohesion falls linearly to zero at P* = -T*(1 - D)
            let cut = p.t / p.fc * (1.0 - damage);
            if cut > 0.0 { p.a * (1.0 - damage) * (1.0 + ps / cut).max(0.0) } else { 0.0 }
        };
        (base * self.rate_factor(rate)).min(p.smax)
    }

    /// Flow stress (von Mises), Pa.
    #[inline]
    pub fn yield_stress(&self, pressure: f64, damage: f64, rate: f64) -> f64 {
        self.p.fc * self.normalised_strength(pressure, damage, rate)
    }

    /// Denominator of Eq. 10, the plastic strain to fracture at `pressure`, floored at EFMIN.
    #[inline]
    pub fn fracture_strain(&self, pressure: f64) -> f64 {
        let p = &self.p;
        let x = pressure / p.fc + p.t / p.fc;
        let ef = if x > 0.0 { p.d1 * x.powf(p.d2) } else { 0.0 };
        ef.max(p.efmin)
    }

    /// Damage after plastic increments `d_eps_p` (equivalent) and `d_mu_p` (volumetric, only a
    /// positive increment counts) at `pressure` (Eq. 10), clamped to [0, 1].
    #[inline]
    pub fn damage_after(&self, damage: f64, d_eps_p: f64, d_mu_p: f64, pressure: f64) -> f64 {
        let inc = d_eps_p.max(0.0) + d_mu_p.max(0.0);
        if inc == 0.0 {
            return damage;
        }
        (damage + inc / self.fracture_strain(pressure)).clamp(0.0, 1.0)
    }

    /// Records compaction to strain `mu`: returns the new `mu_max` and damage (the volumetric
    /// part of Eq. 10, evaluated at the loading pressure at `mu`).
    #[inline]
    pub fn compact(&self, mu: f64, mu_max: f64, damage: f64) -> (f64, f64) {
        if mu <= mu_max {
            return (mu_max, damage);
        }
        let d_mu_p = self.plastic_compaction(mu) - self.plastic_compaction(mu_max);
        (mu, self.damage_after(damage, 0.0, d_mu_p, self.loading(mu).0))
    }
}

/// A single material point driven by a prescribed velocity gradient, with the same model code
/// as the solver and in the order of the solver's Lagrangian phase: the deviatoric update of
/// `kernels::strength` (trial stress and radial return) with the HJC flow stress at the
/// start-of-step pressure and damage, then the volume change and the compaction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPoint {
    /// The model.
    pub model: Hjc,
    /// Density, kg/m^3.
    pub density: f64,
    /// Historical maximum volumetric strain.
    pub mu_max: f64,
    /// Damage.
    pub damage: f64,
    /// Deviatoric stress (xx, yy, zz, xy, yz, zx), Pa.
    pub stress: [f64; 6],
    /// Equivalent plastic strain.
    pub plastic_strain: f64,
    /// Flow stress used in the last step, Pa.
    pub flow_stress: f64,
}

impl MaterialPoint {
    /// A virgin point at the reference density.
    pub fn new(model: Hjc) -> MaterialPoint {
        MaterialPoint {
            model,
            density: model.p.density,
            mu_max: 0.0,
            damage: 0.0,
            stress: [0.0; 6],
            plastic_strain: 0.0,
            flow_stress: 0.0,
        }
    }
    /// Volumetric strain mu = rho/rho0 - 1.
    pub fn mu(&self) -> f64 {
        self.density / self.model.p.density - 1.0
    }
    /// Current pressure, Pa.
    pub fn pressure(&self) -> f64 {
        self.model.eos(self.density, self.mu_max, self.damage).0
    }
    /// Von Mises stress of the deviator, Pa.
    pub fn von_mises(&self) -> f64 {
        crate::kernels::strength::von_mises(&self.stress)
    }
    /// Permanent compaction.
    pub fn plastic_volumetric(&self) -> f64 {
        self.model.plastic_compaction(self.mu_max)
    }
    /// One step of length `dt` with the constant velocity gradient `grad` (grad[a][b] =
    /// d u_a / d x_b); the volume changes by the product of (1 + grad[a][a] dt), which is exact
    /// for the diagonal paths of the driver.
    pub fn step(&mut self, grad: [[f64; 3]; 3], dt: f64) {
        let h = &self.model;
        // deviatoric part, at the start-of-step pressure and damage (as `kernels::strength`)
        let p_start = self.pressure();
        let (trial, rate) = crate::kernels::strength::trial_stress(self.stress, &grad, dt, h.p.shear_modulus);
        let y = h.yield_stress(p_start, self.damage, rate);
        let (s, d_eps_p) = crate::kernels::strength::radial_return(trial, y, h.p.shear_modulus);
        self.stress = s;
        self.plastic_strain += d_eps_p;
        self.flow_stress = y;
        self.damage = h.damage_after(self.damage, d_eps_p, 0.0, p_start);
        // volume change, then compaction (as `kernels::pdv` then `kernels::strength::compaction`)
        let j = (1.0 + grad[0][0] * dt) * (1.0 + grad[1][1] * dt) * (1.0 + grad[2][2] * dt);
        self.density /= j;
        let (mm, d) = h.compact(self.mu(), self.mu_max, self.damage);
        self.mu_max = mm;
        self.damage = d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn presets() -> Vec<Hjc> {
        ["hjc-23mpa", "hjc-48mpa"]
            .iter()
            .map(|n| match crate::presets::material(n, "c").unwrap().model {
                crate::materials::Model::Hjc(h) => h,
                _ => panic!(),
            })
            .collect()
    }

    #[test]
    fn loading_curve_is_continuous_and_monotone() {
        for h in presets() {
            let pl = h.p.p_lock;
            let mc = h.p.mu_crush;
            let eps = 1e-13;
            // jumps at mu_crush and mu_plock (stage formulas evaluated on both sides)
            let slope = (h.p.p_lock - h.p.p_crush) / (h.mu_plock - mc);
            let jump_c = (h.k_elastic * mc - (h.p.p_crush + slope * (mc - mc))).abs();
            let jump_l = ((h.p.p_crush + slope * (h.mu_plock - mc)) - h.dense(h.mu_plock).0).abs();
            assert!(jump_c < 1e-9 * pl, "jump at mu_crush {jump_c}");
            assert!(jump_l < 1e-9 * pl, "jump at mu_plock {jump_l}");
            assert!((h.loading(mc + eps).0 - h.loading(mc - eps).0).abs() < 1e-9 * pl);
            assert!((h.loading(h.mu_plock + eps).0 - h.loading(h.mu_plock - eps).0).abs() < 1e-9 * pl);
            // monotone loading over [-T/K, 2 mu_plock]
            let mut last = f64::NEG_INFINITY;
            for i in 0..20001 {
                let mu = -h.p.t / h.k_elastic + (2.0 * h.mu_plock) * i as f64 / 20000.0;
                let p = h.loading(mu).0;
                assert!(p > last, "not monotone at mu {mu}");
                last = p;
            }
            // the unloading modulus is continuous too
            assert!((h.unloading_modulus(mc + eps) - h.k_elastic).abs() < 1e-9 * h.k_elastic);
            assert!((h.unloading_modulus(h.mu_plock - eps) - h.p.k1).abs() < 1e-9 * h.p.k1);
            // the plastic compaction is continuous and grows
            assert!(h.plastic_compaction(mc + eps).abs() < 1e-9);
            let a = h.plastic_compaction(h.mu_plock - eps);
            let b = h.plastic_compaction(h.mu_plock + eps);
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn rate_factor_is_clamped_log() {
        for h in presets() {
            for rate in [1e-3, 1.0, 1e2, 1e4] {
                let expect = (1.0 + h.p.c * (rate / h.p.eps0).ln()).max(1.0);
                assert_eq!(h.rate_factor(rate), expect, "rate {rate}");
            }
            assert_eq!(h.rate_factor(0.0), 1.0);
        }
    }

    #[test]
    fn strength_branches() {
        let h = presets()[1];
        let fc = h.p.fc;
        // tension: zero strength at the cutoff, A(1-D) fc at P = 0, linear between
        assert_eq!(h.yield_stress(0.0, 0.0, 0.0), h.p.a * fc);
        assert!(h.yield_stress(-h.p.t, 0.0, 0.0).abs() < 1e-6);
        assert!((h.yield_stress(-0.5 * h.p.t, 0.0, 0.0) - 0.5 * h.p.a * fc).abs() < 1e-6);
        // fully damaged: frictional only, no tension
        let p = 100e6;
        let fr = h.p.b * (p / fc).powf(h.p.n) * fc;
        assert!((h.yield_stress(p, 1.0, 0.0) - fr).abs() < 1e-6 * fr);
        assert_eq!(h.yield_stress(-1.0, 1.0, 0.0), 0.0);
        assert_eq!(h.tension_limit(1.0), 0.0);
        // cap
        assert_eq!(h.yield_stress(1e12, 0.0, 0.0), h.p.smax * fc);
        // fracture strain floor: P* + T* <= 0 and small
        assert_eq!(h.fracture_strain(-h.p.t), h.p.efmin);
        assert_eq!(h.fracture_strain(-2.0 * h.p.t), h.p.efmin);
    }

    #[test]
    fn ill_posed_parameters_are_rejected_by_name() {
        let base = presets()[1].p;
        let cases: Vec<(&str, HjcParams)> = vec![
            ("mu_crush", HjcParams { mu_crush: 0.0, ..base }),
            ("mu_lock", HjcParams { mu_lock: 0.0005, ..base }),
            ("p_lock", HjcParams { p_lock: base.p_crush, ..base }),
            ("fc", HjcParams { fc: 0.0, ..base }),
            ("fc", HjcParams { fc: -1.0, ..base }),
            ("T", HjcParams { t: f64::NAN, ..base }),
            ("D1", HjcParams { d1: 0.0, ..base }),
            ("efmin", HjcParams { efmin: 0.0, ..base }),
            ("K1", HjcParams { k1: -1.0, ..base }),
            ("K2", HjcParams { k2: -500e9, ..base }),
            ("density", HjcParams { density: 0.0, ..base }),
            ("p_lock", HjcParams { p_lock: 1e12, mu_lock: 0.0011, ..base }),
        ];
        for (name, p) in cases {
            let e = Hjc::new(p).unwrap_err();
            assert!(e.message.contains(name), "{name}: {}", e.message);
        }
    }
}
