//! Equation-of-state kernel: per-material pressure and sound speed, mixed into the cell's
//! density `sum f rho`, pressure `sum f p` and sound speed `sqrt(sum f (rho c^2 + 4G/3) / rho)`
//! (the longitudinal speed where a material has shear modulus G). `occupied`: the rigid
//! projectile's volume fraction per cell (empty without one); the void it occupies is not a
//! free surface.

use super::interior_plane;
use crate::fields::MaterialFields;
use crate::materials::{Model, eos_in_cell};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Updates mixture density, pressure and sound speed of the interior cells.
pub fn update(
    grid: &Grid,
    models: &[Model],
    shear: &[f64],
    mats: &[MaterialFields],
    occupied: &[f64],
    density: &mut [f64],
    pressure: &mut [f64],
    sound_speed: &mut [f64],
) {
    let (rho_o, p_o, c_o) = (Out::new(density), Out::new(pressure), Out::new(sound_speed));
    let floors: Vec<_> = models.iter().zip(mats).map(|(m, mf)| crate::materials::Floors::of(m, mf)).collect();
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let (mut rho, mut p, mut rc2) = (0.0, 0.0, 0.0);
            let occ = if occupied.is_empty() { 0.0 } else { occupied[c] };
            let free = crate::materials::free_void(mats, c, occ);
            for (m, mf) in mats.iter().enumerate() {
                if mf.is_void() {
                    continue;
                }
                let f = mf.vf_at(c);
                if f <= 0.0 {
                    continue;
                }
                let (pm, c2) = eos_in_cell(&models[m], mf.density[c], mf.sie[c], mf.history(c), floors[m].at(free));
                rho += f * mf.density[c];
                p += f * pm;
                if f < crate::materials::VF_DUST {
                    continue;
                }
                // longitudinal wave speed for solids: rho c^2 + 4 G / 3
                rc2 += f * (mf.density[c] * c2 + 4.0 / 3.0 * shear[m]);
            }
            rho_o.set(c, rho);
            p_o.set(c, p);
            c_o.set(c, if rho > 0.0 { (rc2 / rho).sqrt() } else { 0.0 });
        });
    });
}
