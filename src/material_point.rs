//! Material-point driver for the HJC model (`cel3d material-point`): a single point driven
//! along a prescribed strain path, with the solver's own model code ([`crate::hjc::MaterialPoint`]).
//!
//! Paths (volumetric strain mu = rho/rho0 - 1, compression positive):
//! * `hydrostatic`: equal stretch on the three axes from mu = 0 to `to` (negative = tension);
//! * `uniaxial-strain`: stretch along x only, from mu = 0 to `to`;
//! * `load-unload`: hydrostatic loading to `to`, unloading to the strain where the unloading
//!   line would reach -2T (so the tension limit is crossed), reloading to 1.25 `to`;
//! * `triaxial`: hydrostatic loading to the confining pressure, then axial compression along x
//!   to the (logarithmic) axial strain `to` with the lateral stress held at -confinement (solved
//!   each step by a secant iteration on the lateral stretch).
//!
//! Each leg takes `steps` equal increments; the time step follows from the strain rate `rate`
//! (1/s) as dt = |strain increment| / rate.

use crate::error::{CelError, Result};
use crate::hjc::{Hjc, MaterialPoint};

/// A strain path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathKind {
    /// Equal stretch on the three axes.
    Hydrostatic,
    /// Stretch along x only.
    UniaxialStrain,
    /// Hydrostatic load, unload into tension, reload.
    LoadUnload,
    /// Confinement then axial compression at constant lateral stress (Pa, > 0 compressive).
    Triaxial {
        /// Confining pressure, Pa.
        confinement: f64,
    },
}

/// One output row (state after the step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Step number (0 = initial state).
    pub step: usize,
    /// Time, s.
    pub time: f64,
    /// Logarithmic axial (x) strain, compression positive.
    pub strain_x: f64,
    /// Volumetric strain rho/rho0 - 1.
    pub mu: f64,
    /// Historical maximum of mu.
    pub mu_max: f64,
    /// Pressure, Pa.
    pub pressure: f64,
    /// Axial stress sigma_xx (tension positive), Pa.
    pub stress_x: f64,
    /// Lateral stress sigma_yy, Pa.
    pub stress_y: f64,
    /// Von Mises stress, Pa.
    pub von_mises: f64,
    /// Flow stress the step's radial return used, Pa.
    pub flow_stress: f64,
    /// Damage.
    pub damage: f64,
    /// Equivalent plastic strain.
    pub plastic_strain: f64,
    /// Permanent volumetric compaction.
    pub plastic_volumetric: f64,
}

/// CSV header of [`write_csv`].
pub const HEADER: &str = "step,time_s,strain_x,mu,mu_max,pressure_pa,stress_x_pa,stress_y_pa,von_mises_pa,\
flow_stress_pa,damage,plastic_strain,plastic_volumetric";

fn row(p: &MaterialPoint, step: usize, time: f64, strain_x: f64) -> Row {
    let pressure = p.pressure();
    Row {
        step,
        time,
        strain_x,
        mu: p.mu(),
        mu_max: p.mu_max,
        pressure,
        stress_x: -pressure + p.stress[0],
        stress_y: -pressure + p.stress[1],
        von_mises: p.von_mises(),
        flow_stress: p.flow_stress,
        damage: p.damage,
        plastic_strain: p.plastic_strain,
        plastic_volumetric: p.plastic_volumetric(),
    }
}

fn diag(fx: f64, fy: f64, fz: f64, dt: f64) -> [[f64; 3]; 3] {
    [[(fx - 1.0) / dt, 0.0, 0.0], [0.0, (fy - 1.0) / dt, 0.0], [0.0, 0.0, (fz - 1.0) / dt]]
}

/// Duration of a step with stretch factors (fx, fy, fz) at strain rate `rate`: the largest
/// logarithmic strain increment (axial or volumetric) over the rate.
fn step_time(fx: f64, fy: f64, fz: f64, rate: f64) -> f64 {
    let inc = fx.ln().abs().max(fy.ln().abs()).max(fz.ln().abs()).max((fx * fy * fz).ln().abs());
    if inc > 0.0 { inc / rate } else { 1.0 / rate }
}

struct Driver {
    point: MaterialPoint,
    rows: Vec<Row>,
    time: f64,
    strain_x: f64,
    rate: f64,
}

impl Driver {
    fn push(&mut self) {
        let n = self.rows.len();
        self.rows.push(row(&self.point, n, self.time, self.strain_x));
    }
    /// Steps with stretch factors (fx, fy, fz) (new length / old length per axis).
    fn stretch(&mut self, fx: f64, fy: f64, fz: f64) {
        let dt = step_time(fx, fy, fz, self.rate);
        self.point.step(diag(fx, fy, fz, dt), dt);
        self.time += dt;
        self.strain_x -= fx.ln();
        self.push();
    }
    /// Volumetric leg to `mu_to` in `steps` steps, hydrostatic or uniaxial along x.
    fn volumetric(&mut self, mu_to: f64, steps: usize, uniaxial: bool) {
        let mu_from = self.point.mu();
        for k in 1..=steps {
            let target = mu_from + (mu_to - mu_from) * k as f64 / steps as f64;
            let r = (1.0 + self.point.mu()) / (1.0 + target); // volume ratio new/old
            if uniaxial { self.stretch(r, 1.0, 1.0) } else { self.stretch(r.cbrt(), r.cbrt(), r.cbrt()) }
        }
    }
}

/// Runs a path and returns the initial state and one row per step.
pub fn run(model: Hjc, path: PathKind, to: f64, steps: usize, rate: f64) -> Result<Vec<Row>> {
    if steps == 0 {
        return Err(CelError::arg("steps", "must be at least 1"));
    }
    crate::error::check_finite("to", to)?;
    crate::error::check_positive("rate", rate)?;
    let mut d = Driver { point: MaterialPoint::new(model), rows: Vec::new(), time: 0.0, strain_x: 0.0, rate };
    d.push();
    match path {
        PathKind::Hydrostatic => d.volumetric(to, steps, false),
        PathKind::UniaxialStrain => d.volumetric(to, steps, true),
        PathKind::LoadUnload => {
            if !(to > 0.0) {
                return Err(CelError::arg("to", format!("load-unload needs a compressive peak mu > 0, got {to}")));
            }
            d.volumetric(to, steps, false);
            let mu_t = model.plastic_compaction(to) - 2.0 * model.p.t / model.unloading_modulus(to);
            d.volumetric(mu_t, steps, false);
            d.volumetric(1.25 * to, steps, false);
        }
        PathKind::Triaxial { confinement } => {
            crate::error::check_positive("confinement", confinement)?;
            if !(to > 0.0) {
                return Err(CelError::arg("to", format!("triaxial needs an axial compressive strain > 0, got {to}")));
            }
            // confinement: the mu where the loading curve reaches it (bisection, monotone curve)
            let (mut lo, mut hi) = (0.0, 1.0);
            if model.loading(hi).0 < confinement {
                return Err(CelError::arg(
                    "confinement",
                    format!("{confinement} Pa is beyond the dense curve at mu = 1"),
                ));
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if model.loading(mid).0 < confinement { lo = mid } else { hi = mid }
            }
            d.volumetric(0.5 * (lo + hi), steps, false);
            let fx = (-to / steps as f64).exp();
            for _ in 0..steps {
                let lateral = |lam: f64| {
                    let mut p = d.point;
                    let dt = step_time(fx, lam, lam, rate);
                    p.step(diag(fx, lam, lam, dt), dt);
                    -p.pressure() + p.stress[1] + confinement
                };
                // the lateral stress rises with the lateral stretch: bracket the root, then
                // Illinois false position (robust across the kinks of the model)
                let h = fx.ln().abs();
                let (mut a, mut b) = (1.0 - h, 1.0 + h);
                let (mut ga, mut gb) = (lateral(a), lateral(b));
                for _ in 0..60 {
                    if ga <= 0.0 && gb >= 0.0 {
                        break;
                    }
                    if ga > 0.0 {
                        a -= 2.0 * (b - a);
                        ga = lateral(a);
                    }
                    if gb < 0.0 {
                        b += 2.0 * (b - a);
                        gb = lateral(b);
                    }
                }
                if !(ga <= 0.0 && gb >= 0.0) {
                    return Err(CelError::new(
                        crate::error::Status::ErrUnstable,
                        format!("triaxial step {}: cannot hold the lateral stress at the confinement", d.rows.len()),
                    ));
                }
                let mut side = 0;
                for _ in 0..200 {
                    let c = b - gb * (b - a) / (gb - ga);
                    let gc = lateral(c);
                    if gc.abs() <= 1e-10 * confinement || (b - a).abs() <= 1e-15 {
                        b = c;
                        break;
                    }
                    if gc < 0.0 {
                        (a, ga) = (c, gc);
                        if side == -1 {
                            gb *= 0.5;
                        }
                        side = -1;
                    } else {
                        (b, gb) = (c, gc);
                        if side == 1 {
                            ga *= 0.5;
                        }
                        side = 1;
                    }
                }
                d.stretch(fx, b, b);
            }
        }
    }
    Ok(d.rows)
}

/// Writes rows as CSV with [`HEADER`] (full precision), atomically.
pub fn write_csv(rows: &[Row], path: &std::path::Path) -> Result<()> {
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        s += &format!(
            "{},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}\n",
            r.step,
            r.time,
            r.strain_x,
            r.mu,
            r.mu_max,
            r.pressure,
            r.stress_x,
            r.stress_y,
            r.von_mises,
            r.flow_stress,
            r.damage,
            r.plastic_strain,
            r.plastic_volumetric
        );
    }
    crate::io::atomic_write(path, s.as_bytes())
}
