//! Material definitions declared by a scene. Each material names its equation of state; state
//! arrays exist only for the materials a scene declares (see `fields`).

use crate::error::{CelError, Result, check_positive};

/// Volume fraction below which a material in a cell is "dust": the numerical residue the remap
/// leaves behind a moving interface. Dust keeps its mass (so mass stays exact) but takes no part
/// in the sound speed, the artificial viscosity or the kinetic-energy fix: otherwise a residue
/// of 1e-40 of a cell, touching nodes of very different velocity, is heated without bound and
/// collapses the time step.
pub const VF_DUST: f64 = 1e-8;

/// Free void fraction above which a cell is a free surface for a Mie-Grueneisen solid: there
/// the solid carries no tension (pressure floor 0) and opens void when stretched
/// (`pdv::relax_against_void`). Below it the void is a trace the remap left behind, and the
/// solid behaves as in a full cell: it carries tension, and the trace still closes when the
/// solid is compressed. Before 2026-12-17 any void counted, and the traces the fuzzy remap
/// spreads through a Taylor bar let its whole interior open 25% void at zero tension when the
/// bar rebounded (docs/DESIGN.md, "Multi-material cells"). The 42CrMo4 bar at 0.8 mm gives the
/// same shape for 1e-4, 1e-3 and 1e-2 (27.63 / 27.63 / 27.65 mm long).
pub const VF_SURFACE: f64 = 1e-3;

/// True if a cell whose void fraction is `void` (the rigid projectile's share `occ` removed)
/// is a free surface for solids (see [`VF_SURFACE`]).
#[inline(always)]
pub fn free_surface(void: f64, occ: f64) -> bool {
    void - occ > VF_SURFACE
}

/// Free void of cell `c`: the void materials' fractions less the rigid projectile's share `occ`.
#[inline(always)]
pub fn free_void(mats: &[crate::fields::MaterialFields], c: usize, occ: f64) -> f64 {
    mats.iter().filter(|m| m.is_void()).map(|m| m.vf_at(c)).sum::<f64>() - occ
}

/// Most materials one scene may declare (fixed so that kernels need no allocation).
pub const MAX_MATERIALS: usize = 16;

/// Equation of state / constitutive model of a material.
#[derive(Clone, Debug, PartialEq)]
pub enum Model {
    /// Ideal gas `p = (gamma - 1) rho e`.
    IdealGas {
        /// Ratio of specific heats (> 1).
        gamma: f64,
    },
    /// Mie-Grueneisen (seed Eq. 27, in the form of its source, the LS-DYNA Gruneisen EOS):
    /// mu = rho/rho0 - 1; for mu >= 0
    /// p = rho0 c0^2 mu [1 + (1 - gamma0/2) mu - a/2 mu^2] / [1 - (s1-1) mu - s2 mu^2/(mu+1)
    ///     - s3 mu^3/(mu+1)^2]^2 + (gamma0 + a mu) rho0 e,
    /// for mu < 0: p = rho0 c0^2 mu + (gamma0 + a mu) rho0 e.
    MieGruneisen(MieGruneisen),
    /// Holmquist-Johnson-Cook concrete (seed Eqs. 11-14): pressure from density and the
    /// material's history (mu_max, damage), independent of internal energy. Always paired with
    /// `Strength::Hjc` of the same parameters.
    Hjc(crate::hjc::Hjc),
    /// Empty space: no mass, zero pressure, no state arrays.
    Void,
}

/// Mie-Grueneisen parameters (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MieGruneisen {
    /// Reference density, kg/m^3.
    pub rho0: f64,
    /// Bulk sound speed (intercept of the Us-up line), m/s.
    pub c0: f64,
    /// Grueneisen gamma.
    pub gamma0: f64,
    /// First-order volume correction to gamma0.
    pub a: f64,
    /// Us-up slope coefficients.
    pub s1: f64,
    /// Second coefficient.
    pub s2: f64,
    /// Third coefficient.
    pub s3: f64,
}

impl MieGruneisen {
    /// Validates the parameters.
    pub fn validate(&self) -> Result<()> {
        check_positive("rho0", self.rho0)?;
        check_positive("c0", self.c0)?;
        for (n, v) in [("gamma0", self.gamma0), ("a", self.a), ("s1", self.s1), ("s2", self.s2), ("s3", self.s3)] {
            crate::error::check_finite(n, v)?;
        }
        if self.s1 < 0.0 {
            return Err(CelError::arg("s1", format!("must be >= 0, got {}", self.s1)));
        }
        Ok(())
    }

    /// Pressure and squared (isentropic) sound speed at density `rho` and specific energy `e`.
    #[inline]
    pub fn eval(&self, rho: f64, e: f64) -> (f64, f64) {
        let r0 = self.rho0;
        let k = r0 * self.c0 * self.c0;
        let mu = rho / r0 - 1.0;
        let g = self.gamma0 + self.a * mu;
        let (cold, dcold) = if mu >= 0.0 {
            let num = k * mu * (1.0 + (1.0 - 0.5 * self.gamma0) * mu - 0.5 * self.a * mu * mu);
            let dnum = k * (1.0 + 2.0 * (1.0 - 0.5 * self.gamma0) * mu - 1.5 * self.a * mu * mu);
            let m1 = mu + 1.0;
            let den = 1.0 - (self.s1 - 1.0) * mu - self.s2 * mu * mu / m1 - self.s3 * mu * mu * mu / (m1 * m1);
            let dden = -(self.s1 - 1.0)
                - self.s2 * (mu * (mu + 2.0)) / (m1 * m1)
                - self.s3 * mu * mu * (mu + 3.0) / (m1 * m1 * m1);
            let den2 = den * den;
            (num / den2, (dnum * den - 2.0 * num * dden) / (den2 * den))
        } else {
            (k * mu, k)
        };
        let p = cold + g * r0 * e;
        // dp/drho at constant e, plus (p / rho^2) dp/de at constant rho: isentropic c^2
        let dp_drho = (dcold + self.a * r0 * e) / r0;
        let c2 = dp_drho + p / (rho * rho) * g * r0;
        (p, c2.max(1e-4 * self.c0 * self.c0))
    }
}

impl Model {
    /// Reference density of a solid model, kg/m^3 (None for gases and void).
    pub fn reference_density(&self) -> Option<f64> {
        match self {
            Model::MieGruneisen(mg) => Some(mg.rho0),
            Model::Hjc(h) => Some(h.p.density),
            _ => None,
        }
    }
}

/// Deviatoric strength model of a material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Strength {
    /// No deviatoric stress (gases, void).
    None,
    /// Elastic-perfectly plastic: shear modulus G (Pa), yield stress Y (Pa).
    ElasticPlastic {
        /// Shear modulus, Pa.
        shear_modulus: f64,
        /// Yield stress, Pa.
        yield_stress: f64,
    },
    /// Johnson-Cook: Y = (A + B ep^n)(1 + C ln(max(rate/rate0, 1)))(1 - T*^m),
    /// T* = (T - T_room)/(T_melt - T_room) clamped to [0, 1], T = T_room + e / c_p (adiabatic).
    JohnsonCook(JohnsonCook),
    /// HJC strength and damage (seed Eqs. 9-10); the flow stress depends on the pressure and
    /// the damage (see `kernels::strength`).
    Hjc(crate::hjc::Hjc),
}

/// Johnson-Cook parameters (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JohnsonCook {
    /// Shear modulus, Pa.
    pub shear_modulus: f64,
    /// A, Pa.
    pub a: f64,
    /// B, Pa.
    pub b: f64,
    /// n.
    pub n: f64,
    /// C.
    pub c: f64,
    /// m.
    pub m: f64,
    /// Reference plastic strain rate, 1/s.
    pub rate0: f64,
    /// Room temperature, K.
    pub t_room: f64,
    /// Melt temperature, K.
    pub t_melt: f64,
    /// Specific heat, J/(kg K).
    pub specific_heat: f64,
}

impl Strength {
    /// Shear modulus (0 without strength).
    pub fn shear_modulus(&self) -> f64 {
        match self {
            Strength::None => 0.0,
            Strength::ElasticPlastic { shear_modulus, .. } => *shear_modulus,
            Strength::JohnsonCook(j) => j.shear_modulus,
            Strength::Hjc(h) => h.p.shear_modulus,
        }
    }
    /// Validates the parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Strength::None => Ok(()),
            Strength::ElasticPlastic { shear_modulus, yield_stress } => {
                check_positive("shear_modulus", *shear_modulus)?;
                crate::error::check_non_negative("yield_stress", *yield_stress).map(|_| ())
            }
            Strength::JohnsonCook(j) => {
                check_positive("shear_modulus", j.shear_modulus)?;
                crate::error::check_non_negative("A", j.a)?;
                crate::error::check_non_negative("B", j.b)?;
                crate::error::check_non_negative("n", j.n)?;
                crate::error::check_non_negative("C", j.c)?;
                check_positive("m", j.m)?;
                check_positive("reference_rate", j.rate0)?;
                check_positive("room_temperature", j.t_room)?;
                check_positive("specific_heat", j.specific_heat)?;
                if !(j.t_melt > j.t_room) {
                    return Err(CelError::arg(
                        "melt_temperature",
                        format!("must exceed room_temperature ({} <= {})", j.t_melt, j.t_room),
                    ));
                }
                Ok(())
            }
            Strength::Hjc(h) => crate::hjc::Hjc::new(h.p).map(|_| ()),
        }
    }
    /// Flow stress at equivalent plastic strain `ep`, plastic strain rate `rate` (1/s) and
    /// specific internal energy `e` (J/kg). HJC's flow stress depends on pressure and damage
    /// instead: `kernels::strength` calls `Hjc::yield_stress` for it (this returns 0).
    #[inline]
    pub fn yield_stress(&self, ep: f64, rate: f64, e: f64) -> f64 {
        match self {
            Strength::None => 0.0,
            Strength::ElasticPlastic { yield_stress, .. } => *yield_stress,
            Strength::JohnsonCook(j) => {
                let hard = j.a + j.b * ep.max(0.0).powf(j.n);
                let rate_term = 1.0 + j.c * (rate / j.rate0).max(1.0).ln();
                let t = j.t_room + e.max(0.0) / j.specific_heat;
                let ts = ((t - j.t_room) / (j.t_melt - j.t_room)).clamp(0.0, 1.0);
                hard * rate_term * (1.0 - ts.powf(j.m))
            }
            Strength::Hjc(_) => 0.0,
        }
    }
}

/// A declared material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name used in scenes, fields and output (`volume_fraction/<name>`).
    pub name: String,
    /// Model.
    pub model: Model,
    /// Transport priority in the fuzzy-interface remap (higher drains first; equal = shared).
    pub priority: i32,
    /// Deviatoric strength.
    pub strength: Strength,
}

impl Material {
    /// Ideal gas with validation.
    pub fn ideal_gas(name: &str, gamma: f64) -> Result<Material> {
        check_positive("gamma", gamma)?;
        if gamma <= 1.0 {
            return Err(CelError::arg("gamma", format!("must be > 1, got {gamma}")));
        }
        check_name(name)?;
        Ok(Material { name: name.to_string(), model: Model::IdealGas { gamma }, priority: 0, strength: Strength::None })
    }
    /// Void.
    pub fn void(name: &str) -> Result<Material> {
        check_name(name)?;
        Ok(Material { name: name.to_string(), model: Model::Void, priority: 0, strength: Strength::None })
    }
    /// Mie-Grueneisen solid (strength set separately).
    pub fn mie_gruneisen(name: &str, mg: MieGruneisen) -> Result<Material> {
        check_name(name)?;
        mg.validate()?;
        Ok(Material { name: name.to_string(), model: Model::MieGruneisen(mg), priority: 0, strength: Strength::None })
    }
    /// HJC concrete: the HJC pressure and the HJC strength of the same parameters.
    pub fn hjc(name: &str, p: crate::hjc::HjcParams) -> Result<Material> {
        check_name(name)?;
        let h = crate::hjc::Hjc::new(p)?;
        Ok(Material { name: name.to_string(), model: Model::Hjc(h), priority: 0, strength: Strength::Hjc(h) })
    }
    /// Sets the strength model (solids only).
    pub fn with_strength(mut self, s: Strength) -> Result<Material> {
        s.validate()?;
        if matches!(self.model, Model::Hjc(_)) || matches!(s, Strength::Hjc(_)) {
            return Err(CelError::arg(
                "strength",
                format!("material '{}': the HJC strength comes only with the HJC model (cel_material_hjc)", self.name),
            ));
        }
        if !matches!(self.model, Model::MieGruneisen(_)) && s != Strength::None {
            return Err(CelError::arg(
                "strength",
                format!("material '{}' is not a solid: gases and void carry no deviatoric stress", self.name),
            ));
        }
        self.strength = s;
        Ok(self)
    }
    /// True if the material carries deviatoric stress.
    pub fn has_strength(&self) -> bool {
        self.strength != Strength::None
    }
    /// Number of mass-specific state quantities remapped with the material (`MaterialFields::extra`):
    /// 0 without strength, 7 with (stress + plastic strain), 9 for HJC (+ mu_max, damage).
    pub fn extra_count(&self) -> usize {
        match self.strength {
            Strength::None => 0,
            Strength::Hjc(_) => crate::kernels::strength::HJC_EXTRA,
            _ => crate::kernels::strength::EXTRA,
        }
    }
    /// True for void (no mass, no state arrays).
    pub fn is_void(&self) -> bool {
        matches!(self.model, Model::Void)
    }
}

fn check_name(name: &str) -> Result<()> {
    let ok =
        !name.is_empty() && name.len() <= 64 && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(CelError::arg("name", format!("material name '{name}' must be 1-64 characters of [A-Za-z0-9_-]")))
    }
}

/// History a material's pressure depends on: (mu_max, damage) for HJC, unused otherwise.
pub type History = (f64, f64);

/// Pressure and squared sound speed of a material at density `rho` (kg/m^3), specific
/// internal energy `sie` (J/kg) and history `hist`.
#[inline]
pub fn eos(model: &Model, rho: f64, sie: f64, hist: History) -> (f64, f64) {
    match *model {
        Model::IdealGas { gamma } => {
            let p = (gamma - 1.0) * rho * sie;
            // c^2 = gamma p / rho = gamma (gamma-1) e; floored at 0 for e < 0 round-off.
            let c2 = (gamma * (gamma - 1.0) * sie).max(0.0);
            (p, c2)
        }
        Model::MieGruneisen(mg) => mg.eval(rho, sie),
        Model::Hjc(h) => h.eos(rho, hist.0, hist.1),
        Model::Void => (0.0, 0.0),
    }
}

/// Pressure and squared sound speed of a material in a cell, the pressure limited to >= `floor`
/// (Pa). A cell with void has a free surface in it and transmits no tension, so there the
/// pressure of a material without a tensile failure model (gas, Mie-Grueneisen) is kept
/// non-negative (`floor` 0; without that, solid remnants next to void can be stretched into
/// arbitrarily large tension); elsewhere `floor` is -inf, and for rebar carried by particles it
/// is their tension limit (`kernels::particles::TENSION_LIMIT`). HJC concrete has its own
/// tension limit -T(1 - D), so it keeps its pressure: a dusting of void in a concrete cell must
/// not take away the tensile strength that decides spall and scabbing.
#[inline]
pub fn eos_in_cell(model: &Model, rho: f64, sie: f64, hist: History, floor: f64) -> (f64, f64) {
    let (p, c2) = eos(model, rho, sie, hist);
    if matches!(model, Model::Hjc(_)) { (p, c2) } else { (p.max(floor), c2) }
}

/// The pressure floors of one material in a cell (see [`eos_in_cell`]): `full` in a cell
/// without a free surface, `surface` in a cell whose free void (void beyond the rigid
/// projectile's share) exceeds `threshold`: any void for gases, [`VF_SURFACE`] for
/// Mie-Grueneisen solids (a trace of void left by the remap is not a surface). Rebar carried by
/// particles keeps its tension limit everywhere.
#[derive(Clone, Copy, Debug)]
pub struct Floors {
    full: f64,
    surface: f64,
    threshold: f64,
}

impl Floors {
    /// Floors of material `mf` of model `model`.
    pub fn of(model: &Model, mf: &crate::fields::MaterialFields) -> Floors {
        if mf.carried {
            return Floors { full: mf.tension_floor, surface: mf.tension_floor, threshold: 0.0 };
        }
        let threshold = if matches!(model, Model::MieGruneisen(_)) { VF_SURFACE } else { 0.0 };
        Floors { full: f64::NEG_INFINITY, surface: 0.0, threshold }
    }
    /// The floor in a cell with free void fraction `free_void`.
    #[inline(always)]
    pub fn at(&self, free_void: f64) -> f64 {
        if free_void > self.threshold { self.surface } else { self.full }
    }
    /// The floor in a cell without void.
    #[inline(always)]
    pub fn full(&self) -> f64 {
        self.full
    }
}

/// Specific internal energy at pressure `p` and density `rho` (HJC: its pressure does not
/// depend on energy, so a pressure cannot be painted; give a density instead).
pub fn sie_from_pressure(model: &Model, rho: f64, p: f64) -> Result<f64> {
    match *model {
        Model::IdealGas { gamma } => Ok(p / ((gamma - 1.0) * rho)),
        Model::MieGruneisen(mg) => {
            // p is linear in e at fixed rho: e = (p - p(rho, 0)) / (dp/de)
            let (p0, _) = mg.eval(rho, 0.0);
            let (p1, _) = mg.eval(rho, 1.0);
            Ok((p - p0) / (p1 - p0))
        }
        Model::Hjc(_) => Err(CelError::arg(
            "pressure",
            "the HJC pressure is set by the density and its history, not by internal energy: paint a density instead",
        )),
        Model::Void => Ok(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel() -> MieGruneisen {
        MieGruneisen { rho0: 7860.0, c0: 4600.0, gamma0: 2.0, a: 0.43, s1: 1.33, s2: 0.0, s3: 0.0 }
    }

    #[test]
    fn mie_gruneisen_reference_state_and_hugoniot() {
        let m = steel();
        let (p, c2) = m.eval(7860.0, 0.0);
        assert_eq!(p, 0.0);
        // at mu = 0, e = 0 the sound speed is c0
        assert!((c2.sqrt() / 4600.0 - 1.0).abs() < 1e-12);
        // on the Hugoniot (e = p mu / (2 rho0 (1 + mu)), a = 0, gamma0 = 0) p = rho0 c0^2 mu (1+mu)/(1-(s-1)mu)^2
        let h = MieGruneisen { gamma0: 0.0, a: 0.0, ..m };
        let mu: f64 = 0.1;
        let ph = 7860.0 * 4600.0f64.powi(2) * mu * (1.0 + mu) / (1.0 - 0.33 * mu).powi(2);
        let (p, _) = h.eval(7860.0 * (1.0 + mu), 0.0);
        // with gamma0 = 0 the cold term is rho0 c0^2 mu (1 + mu) / den^2
        assert!((p / ph - 1.0).abs() < 1e-12, "{p} {ph}");
    }

    #[test]
    fn mie_gruneisen_sound_speed_matches_finite_difference() {
        let m = steel();
        for (rho, e) in [(8200.0, 2.0e5), (7500.0, 1.0e5)] {
            let (p, c2) = m.eval(rho, e);
            // isentropic derivative: de = p / rho^2 drho
            let h = 1e-3;
            let (pp, _) = m.eval(rho + h, e + p / (rho * rho) * h);
            let (pm, _) = m.eval(rho - h, e - p / (rho * rho) * h);
            let fd = (pp - pm) / (2.0 * h);
            assert!((c2 / fd - 1.0).abs() < 1e-6, "rho {rho}: {c2} vs {fd}");
        }
    }

    #[test]
    fn johnson_cook_softens_and_hardens() {
        let j = crate::presets::material("steel-42crmo4", "s").unwrap().strength;
        assert_eq!(j.yield_stress(0.0, 0.5, 0.0), 806e6);
        assert!(j.yield_stress(0.1, 1.0, 0.0) > 806e6);
        assert!(j.yield_stress(0.0, 1.0, 1.0e5) < 806e6);
        assert_eq!(j.yield_stress(0.0, 1.0, 1.0e9), 0.0);
    }
    #[test]
    fn ideal_gas_eos() {
        let m = Model::IdealGas { gamma: 1.4 };
        let (p, c2) = eos(&m, 1.0, 2.5, (0.0, 0.0));
        assert!((p - 1.0).abs() < 1e-15);
        assert!((c2 - 1.4).abs() < 1e-15);
        assert!((sie_from_pressure(&m, 1.0, 1.0).unwrap() - 2.5).abs() < 1e-15);
    }
    #[test]
    fn bad_gamma_is_rejected() {
        assert!(Material::ideal_gas("air", 1.0).is_err());
        assert!(Material::ideal_gas("air", f64::NAN).is_err());
        assert!(Material::ideal_gas("", 1.4).is_err());
    }
}
