//! Material definitions declared by a scene. Each material names its equation of state; state
//! arrays exist only for the materials a scene declares (see `fields`).

use crate::error::{CelError, Result, check_positive};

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
    /// Empty space: no mass, zero pressure, no state arrays.
    Void,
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
}

impl Material {
    /// Ideal gas with validation.
    pub fn ideal_gas(name: &str, gamma: f64) -> Result<Material> {
        check_positive("gamma", gamma)?;
        if gamma <= 1.0 {
            return Err(CelError::arg("gamma", format!("must be > 1, got {gamma}")));
        }
        check_name(name)?;
        Ok(Material { name: name.to_string(), model: Model::IdealGas { gamma }, priority: 0 })
    }
    /// Void.
    pub fn void(name: &str) -> Result<Material> {
        check_name(name)?;
        Ok(Material { name: name.to_string(), model: Model::Void, priority: 0 })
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

/// Pressure and squared sound speed of a material at density `rho` (kg/m^3) and specific
/// internal energy `sie` (J/kg).
#[inline]
pub fn eos(model: &Model, rho: f64, sie: f64) -> (f64, f64) {
    match *model {
        Model::IdealGas { gamma } => {
            let p = (gamma - 1.0) * rho * sie;
            // c^2 = gamma p / rho = gamma (gamma-1) e; floored at 0 for e < 0 round-off.
            let c2 = (gamma * (gamma - 1.0) * sie).max(0.0);
            (p, c2)
        }
        Model::Void => (0.0, 0.0),
    }
}

/// Specific internal energy of an ideal gas at pressure `p` and density `rho`.
pub fn sie_from_pressure(model: &Model, rho: f64, p: f64) -> Result<f64> {
    match *model {
        Model::IdealGas { gamma } => Ok(p / ((gamma - 1.0) * rho)),
        Model::Void => Ok(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn ideal_gas_eos() {
        let m = Model::IdealGas { gamma: 1.4 };
        let (p, c2) = eos(&m, 1.0, 2.5);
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
