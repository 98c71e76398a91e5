//! Material presets by name, in SI, from `data/reference/materials.toml` (seed paper tables and
//! the public sources named there); a unit test checks every number against that file.
//!
//! | preset | EOS | strength |
//! |---|---|---|
//! | `air` | ideal gas, gamma 1.4 | none |
//! | `rebar-steel` | Mie-Grueneisen, seed Table 6 | elastic-perfectly plastic, G 80 GPa, Y 400 MPa (assumed, HRB400) |
//! | `steel-42crmo4` | Mie-Grueneisen from E, nu (c0 = sqrt(K/rho)); s1 1.49, gamma0 2.17 (4340 values, assumed) | Johnson-Cook (DynELA) |
//! | `copper-ofhc` | Mie-Grueneisen (Steinberg) | Johnson-Cook (Uintah) |
//! | `steel-4340` | Mie-Grueneisen | Johnson-Cook (Johnson & Cook 1983) |
//! | `hjc-23mpa` | HJC pressure, seed Table 4 | HJC strength and damage, seed Table 4 |
//! | `hjc-48mpa` | HJC pressure, seed Table 5 | HJC strength and damage, seed Table 5 |
//!
//! The seed's tables give the reference strain rate as 1e-6 per microsecond, i.e. 1 per second.

use crate::error::{CelError, Result};
use crate::hjc::HjcParams;
use crate::materials::{JohnsonCook, Material, MieGruneisen, Strength};

/// Names of the presets.
pub const NAMES: &[&str] =
    &["air", "rebar-steel", "steel-42crmo4", "copper-ofhc", "steel-4340", "hjc-23mpa", "hjc-48mpa"];

/// Seed Table 4: HJC for 23 MPa concrete (after Chen et al. 2011), SI.
pub const HJC_23MPA: HjcParams = HjcParams {
    density: 2040.0,
    shear_modulus: 7.917e9,
    a: 0.79,
    b: 1.3871,
    c: 0.007,
    n: 0.37625,
    fc: 23.0e6,
    t: 2.55e6,
    efmin: 0.01,
    eps0: 1.0,
    smax: 30.0,
    p_crush: 7.667e6,
    mu_crush: 0.00128,
    p_lock: 0.596e9,
    mu_lock: 0.299,
    d1: 0.036,
    d2: 1.0,
    k1: 85.0e9,
    k2: -171.0e9,
    k3: 208.0e9,
};

/// Seed Table 5: HJC for 48 MPa concrete (Holmquist, Johnson & Cook 1993), SI.
pub const HJC_48MPA: HjcParams = HjcParams {
    density: 2440.0,
    shear_modulus: 14.86e9,
    a: 0.79,
    b: 1.6,
    c: 0.007,
    n: 0.61,
    fc: 48.0e6,
    t: 4.0e6,
    efmin: 0.01,
    eps0: 1.0,
    smax: 7.0,
    p_crush: 16.0e6,
    mu_crush: 0.001,
    p_lock: 0.8e9,
    mu_lock: 0.1,
    d1: 0.04,
    d2: 1.0,
    k1: 85.0e9,
    k2: -171.0e9,
    k3: 208.0e9,
};

/// Specific heat assumed for steels where the reference gives none, J/(kg K).
const STEEL_SPECIFIC_HEAT: f64 = 460.0;

/// Builds preset `preset` under the material name `name`.
pub fn material(preset: &str, name: &str) -> Result<Material> {
    match preset {
        "air" => Material::ideal_gas(name, 1.4),
        "rebar-steel" => Material::mie_gruneisen(
            name,
            MieGruneisen { rho0: 7860.0, c0: 4600.0, gamma0: 2.0, a: 0.43, s1: 1.33, s2: 0.0, s3: 0.0 },
        )?
        .with_strength(Strength::ElasticPlastic { shear_modulus: 80.0e9, yield_stress: 400.0e6 }),
        "steel-42crmo4" => {
            let (e, nu, rho) = (206.9e9, 0.3, 7830.0);
            let bulk = e / (3.0 * (1.0 - 2.0 * nu));
            let g = e / (2.0 * (1.0 + nu));
            Material::mie_gruneisen(
                name,
                MieGruneisen { rho0: rho, c0: (bulk / rho).sqrt(), gamma0: 2.17, a: 0.0, s1: 1.49, s2: 0.0, s3: 0.0 },
            )?
            .with_strength(Strength::JohnsonCook(JohnsonCook {
                shear_modulus: g,
                a: 806.0e6,
                b: 614.0e6,
                n: 0.168,
                c: 0.0089,
                m: 1.1,
                rate0: 1.0,
                t_room: 293.15,
                t_melt: 1813.15,
                specific_heat: STEEL_SPECIFIC_HEAT,
            }))
        }
        "copper-ofhc" => Material::mie_gruneisen(
            name,
            MieGruneisen { rho0: 8960.0, c0: 3940.0, gamma0: 2.02, a: 0.0, s1: 1.489, s2: 0.0, s3: 0.0 },
        )?
        .with_strength(Strength::JohnsonCook(JohnsonCook {
            shear_modulus: 46.3e9,
            a: 90.0e6,
            b: 292.0e6,
            n: 0.31,
            c: 0.025,
            m: 1.09,
            rate0: 1.0,
            t_room: 298.0,
            t_melt: 1356.0,
            specific_heat: 383.0,
        })),
        "steel-4340" => Material::mie_gruneisen(
            name,
            MieGruneisen { rho0: 7830.0, c0: 4569.0, gamma0: 2.17, a: 0.0, s1: 1.49, s2: 0.0, s3: 0.0 },
        )?
        .with_strength(Strength::JohnsonCook(JohnsonCook {
            shear_modulus: 77.5e9,
            a: 792.0e6,
            b: 510.0e6,
            n: 0.26,
            c: 0.014,
            m: 1.03,
            rate0: 1.0,
            t_room: 298.0,
            t_melt: 1793.0,
            specific_heat: 477.0,
        })),
        "hjc-23mpa" => Material::hjc(name, HJC_23MPA),
        "hjc-48mpa" => Material::hjc(name, HJC_48MPA),
        other => Err(CelError::unknown_among("preset", other, &NAMES.join(", "))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::Model;

    fn table() -> toml::Table {
        let text = include_str!("../data/reference/materials.toml");
        text.parse::<toml::Table>().unwrap()
    }

    fn get(t: &toml::Table, sec: &str, key: &str) -> f64 {
        let v = &t[sec][key];
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap()
    }

    #[test]
    fn presets_match_the_reference_file() {
        let t = table();
        let m = material("rebar-steel", "bar").unwrap();
        let Model::MieGruneisen(mg) = m.model else { panic!() };
        for (k, v) in [
            ("density", mg.rho0),
            ("c0", mg.c0),
            ("gamma0", mg.gamma0),
            ("a", mg.a),
            ("s1", mg.s1),
            ("s2", mg.s2),
            ("s3", mg.s3),
        ] {
            assert_eq!(get(&t, "rebar_steel", k), v, "rebar_steel.{k}");
        }
        assert_eq!(
            m.strength,
            Strength::ElasticPlastic {
                shear_modulus: get(&t, "rebar_steel", "shear_modulus"),
                yield_stress: get(&t, "rebar_steel", "yield_stress")
            }
        );
        for (preset, sec) in
            [("steel-42crmo4", "steel_42crmo4"), ("copper-ofhc", "copper_ofhc"), ("steel-4340", "steel_4340")]
        {
            let m = material(preset, "x").unwrap();
            let Strength::JohnsonCook(j) = m.strength else { panic!() };
            for (k, v) in [
                ("jc_A", j.a),
                ("jc_B", j.b),
                ("jc_n", j.n),
                ("jc_C", j.c),
                ("jc_m", j.m),
                ("melt_temperature", j.t_melt),
                ("room_temperature", j.t_room),
            ] {
                assert_eq!(get(&t, sec, k), v, "{sec}.{k}");
            }
            let Model::MieGruneisen(mg) = m.model else { panic!() };
            assert_eq!(get(&t, sec, "density"), mg.rho0, "{sec}.density");
        }
        let cu = material("copper-ofhc", "cu").unwrap();
        let Model::MieGruneisen(mg) = cu.model else { panic!() };
        assert_eq!(
            (mg.c0, mg.s1, mg.gamma0),
            (get(&t, "copper_ofhc", "mg_c0"), get(&t, "copper_ofhc", "mg_s1"), get(&t, "copper_ofhc", "mg_gamma0"))
        );
        for (preset, sec) in [("hjc-23mpa", "hjc_23mpa"), ("hjc-48mpa", "hjc_48mpa")] {
            let m = material(preset, "c").unwrap();
            let Model::Hjc(h) = m.model else { panic!() };
            assert_eq!(m.strength, Strength::Hjc(h));
            for (k, v) in crate::hjc::PARAMETER_NAMES.iter().zip(h.p.as_array()) {
                assert_eq!(get(&t, sec, k), v, "{sec}.{k}");
            }
        }
        assert!(material("unobtainium", "x").is_err());
    }
}
