//! Rigid projectile: geometry (ogive, hemispherical or flat nose on a cylindrical shank), its
//! exact signed distance, mass properties and rigid-body state. The coupling to the grid is
//! `kernels::couple`; the method and its reasons are in docs/DESIGN.md ("Rigid projectile").
//!
//! Body frame: the axis runs from the tail centre (xi = 0) to the nose tip (xi = L); r is the
//! distance from the axis. World frame: tail centre `position`, unit axis `attitude` (tail to
//! tip); the body is a solid of revolution, so the roll angle about the axis does not change
//! the geometry and is not tracked (its spin is: `omega` holds the full angular velocity).

use crate::error::{CelError, Result, check_non_negative, check_positive};

/// Nose shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Nose {
    /// Tangent ogive of caliber-radius-head `crh` (psi): arc radius psi d, length d sqrt(psi - 1/4).
    Ogive {
        /// CRH psi (>= 0.5).
        crh: f64,
    },
    /// Hemisphere of the shank radius.
    Hemisphere,
    /// Flat face.
    Flat,
}

/// Geometry and mass of a rigid projectile (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Shank diameter d, m.
    pub diameter: f64,
    /// Total length L (tail to tip), m.
    pub length: f64,
    /// Nose shape.
    pub nose: Nose,
    /// Mass, kg (density need not be uniform).
    pub mass: f64,
}

impl Geometry {
    /// Validates the geometry.
    pub fn validate(&self) -> Result<()> {
        check_positive("diameter", self.diameter)?;
        check_positive("length", self.length)?;
        check_positive("mass", self.mass)?;
        if let Nose::Ogive { crh } = self.nose {
            crate::error::check_finite("crh", crh)?;
            if crh < 0.5 {
                return Err(CelError::arg("crh", format!("a tangent ogive needs CRH >= 0.5, got {crh}")));
            }
        }
        if self.nose_length() > self.length {
            return Err(CelError::arg(
                "length",
                format!("{} m is shorter than the nose ({} m)", self.length, self.nose_length()),
            ));
        }
        Ok(())
    }
    /// Shank radius a = d/2, m.
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }
    /// Nose length, m: d sqrt(psi - 1/4) for an ogive, a for a hemisphere, 0 for a flat nose.
    pub fn nose_length(&self) -> f64 {
        match self.nose {
            Nose::Ogive { crh } => self.diameter * (crh - 0.25).sqrt(),
            Nose::Hemisphere => self.radius(),
            Nose::Flat => 0.0,
        }
    }
    /// Axial position of the nose base (end of the shank), m.
    fn xi_base(&self) -> f64 {
        self.length - self.nose_length()
    }
    /// Outer radius of the body at axial position xi (0 outside [0, L]).
    pub fn profile(&self, xi: f64) -> f64 {
        let (a, xb) = (self.radius(), self.xi_base());
        if !(0.0..=self.length).contains(&xi) {
            return 0.0;
        }
        if xi <= xb {
            return a;
        }
        let t = xi - xb;
        match self.nose {
            Nose::Ogive { crh } => {
                let big = crh * self.diameter;
                ((big * big - t * t).max(0.0).sqrt() - (big - a)).max(0.0)
            }
            Nose::Hemisphere => (a * a - t * t).max(0.0).sqrt(),
            Nose::Flat => a,
        }
    }
    /// Signed distance (m, negative inside) from the meridian-plane point (xi, r >= 0) to the
    /// body surface: exact for the solid of revolution.
    pub fn signed_distance_meridian(&self, xi: f64, r: f64) -> f64 {
        self.meridian_distance(xi, r, true)
    }
    /// [`Geometry::signed_distance_meridian`]; with `bounded`, the nose arc's distance is not
    /// computed where its lower bound, the distance to the arc's whole circle, exceeds the
    /// shank's distance by more than round-off (1e-9 of the arc's radius; the arc's distance
    /// is then not the minimum, so the result has the same bits).
    fn meridian_distance(&self, xi: f64, r: f64, bounded: bool) -> f64 {
        let (a, xb, l) = (self.radius(), self.xi_base(), self.length);
        let seg = |p0: (f64, f64), p1: (f64, f64)| {
            let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 { (((xi - p0.0) * dx + (r - p0.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let (qx, qy) = (p0.0 + t * dx - xi, p0.1 + t * dy - r);
            (qx * qx + qy * qy).sqrt()
        };
        let shank = seg((0.0, 0.0), (0.0, a)).min(seg((0.0, a), (xb, a)));
        // arc from angle th0 to th1 (counter-clockwise) about c with radius rad; the distance
        // to it is at least `gap`, that to its whole circle, so where that exceeds the shank's
        // (`bounded`) the shank's is returned, the minimum either way
        let arc = |c: (f64, f64), rad: f64, th0: &dyn Fn() -> f64, th1: f64| {
            let gap = (((xi - c.0).powi(2) + (r - c.1).powi(2)).sqrt() - rad).abs();
            if bounded && gap - shank > 1e-9 * rad {
                return shank;
            }
            let (th, th0) = ((r - c.1).atan2(xi - c.0), th0());
            if th >= th0 && th <= th1 {
                gap
            } else {
                let e0 = (c.0 + rad * th0.cos(), c.1 + rad * th0.sin());
                let e1 = (c.0 + rad * th1.cos(), c.1 + rad * th1.sin());
                let d0 = ((xi - e0.0).powi(2) + (r - e0.1).powi(2)).sqrt();
                let d1 = ((xi - e1.0).powi(2) + (r - e1.1).powi(2)).sqrt();
                d0.min(d1)
            }
        };
        let d = shank.min(match self.nose {
            Nose::Ogive { crh } => {
                let big = crh * self.diameter;
                // centre (xb, -(R - a)); from the nose base (angle th1) down to the tip (th0)
                let c = (xb, -(big - a));
                arc(c, big, &|| (0.0 - c.1).atan2(l - c.0), std::f64::consts::FRAC_PI_2)
            }
            Nose::Hemisphere => arc((xb, 0.0), a, &|| 0.0, std::f64::consts::FRAC_PI_2),
            Nose::Flat => seg((l, 0.0), (l, a)),
        });
        if r <= self.profile(xi) && (0.0..=l).contains(&xi) { -d } else { d }
    }
    /// Volume, m^3 (numerical quadrature of pi r(xi)^2, 4000 slices).
    pub fn volume(&self) -> f64 {
        self.slices().iter().map(|s| s.1).sum()
    }
    /// (xi, volume) of thin slices along the axis.
    fn slices(&self) -> Vec<(f64, f64)> {
        let n = 4000;
        let h = self.length / n as f64;
        (0..n)
            .map(|i| {
                let xi = (i as f64 + 0.5) * h;
                let r = self.profile(xi);
                (xi, std::f64::consts::PI * r * r * h)
            })
            .collect()
    }
    /// Centre of mass along the axis (uniform density), m from the tail, and the principal
    /// moments of inertia (axial, transverse about the centre of mass) scaled to the mass.
    pub fn mass_properties(&self) -> (f64, f64, f64) {
        let s = self.slices();
        let v: f64 = s.iter().map(|x| x.1).sum();
        let xc = s.iter().map(|x| x.0 * x.1).sum::<f64>() / v;
        let rho = self.mass / v;
        let (mut ia, mut it) = (0.0, 0.0);
        for (xi, dv) in s {
            let r = self.profile(xi);
            let dm = rho * dv;
            ia += 0.5 * r * r * dm;
            it += (0.25 * r * r + (xi - xc) * (xi - xc)) * dm;
        }
        (xc, ia, it)
    }
}

/// Rigid-body state (world frame, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Centre of mass, m.
    pub centre: [f64; 3],
    /// Unit axis, tail to tip.
    pub axis: [f64; 3],
    /// Velocity of the centre of mass, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    pub omega: [f64; 3],
}

/// A rigid projectile in the simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Projectile {
    /// Geometry and mass.
    pub geometry: Geometry,
    /// Centre of mass from the tail along the axis, m.
    pub xi_cm: f64,
    /// Axial and transverse moments of inertia about the centre of mass, kg m^2.
    pub inertia: (f64, f64),
    /// Coulomb friction coefficient (0 = frictionless).
    pub friction: f64,
    /// Current state.
    pub state: State,
    /// Initial state.
    pub initial: State,
}

/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub(crate) fn add(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

impl Projectile {
    /// A projectile with its nose tip at `tip`, axis `axis` (normalised here), velocity and
    /// angular velocity; inertia from the geometry scaled to the mass unless given.
    pub fn new(
        geometry: Geometry,
        tip: [f64; 3],
        axis: [f64; 3],
        velocity: [f64; 3],
        omega: [f64; 3],
        inertia: Option<(f64, f64)>,
        friction: f64,
    ) -> Result<Projectile> {
        geometry.validate()?;
        for (n, v) in [("tip", tip), ("axis", axis), ("velocity", velocity), ("omega", omega)] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(CelError::arg(n, format!("must be finite, got {v:?}")));
            }
        }
        check_non_negative("friction", friction)?;
        let len = norm(axis);
        if !(len > 0.0) {
            return Err(CelError::arg("axis", "must be a non-zero vector"));
        }
        let axis = [axis[0] / len, axis[1] / len, axis[2] / len];
        let (xc, ia, it) = geometry.mass_properties();
        let inertia = match inertia {
            Some((a, t)) => {
                check_positive("axial_inertia", a)?;
                check_positive("transverse_inertia", t)?;
                (a, t)
            }
            None => (ia, it),
        };
        let centre = add(tip, axis, -(geometry.length - xc));
        let state = State { centre, axis, velocity, omega };
        Ok(Projectile { geometry, xi_cm: xc, inertia, friction, state, initial: state })
    }
    /// Nose tip position, m.
    pub fn tip(&self) -> [f64; 3] {
        add(self.state.centre, self.state.axis, self.geometry.length - self.xi_cm)
    }
    /// Signed distance of world point `x` to the surface (negative inside).
    #[inline]
    pub fn signed_distance(&self, x: [f64; 3]) -> f64 {
        let s = &self.state;
        let rel = [x[0] - s.centre[0], x[1] - s.centre[1], x[2] - s.centre[2]];
        let along = dot(rel, s.axis);
        let perp = add(rel, s.axis, -along);
        self.geometry.signed_distance_meridian(along + self.xi_cm, norm(perp))
    }
    /// Outward unit normal at world point `x` (gradient of the signed distance).
    pub fn normal(&self, x: [f64; 3], h: f64) -> [f64; 3] {
        let mut g = [0.0; 3];
        for d in 0..3 {
            let mut p = x;
            let mut m = x;
            p[d] += h;
            m[d] -= h;
            g[d] = self.signed_distance(p) - self.signed_distance(m);
        }
        let n = norm(g);
        if n > 0.0 { [g[0] / n, g[1] / n, g[2] / n] } else { self.state.axis }
    }
    /// Rigid-body velocity at world point `x`.
    #[inline]
    pub fn point_velocity(&self, x: [f64; 3]) -> [f64; 3] {
        let s = &self.state;
        let r = [x[0] - s.centre[0], x[1] - s.centre[1], x[2] - s.centre[2]];
        add(s.velocity, cross(s.omega, r), 1.0)
    }
    /// Axis-aligned bounding box (lo, hi) of the body, m.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let s = &self.state;
        let tail = add(s.centre, s.axis, -self.xi_cm);
        let tip = self.tip();
        let a = self.geometry.radius();
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for d in 0..3 {
            // a disc of radius a normal to the axis spans a sqrt(1 - axis_d^2) along d
            let e = a * (1.0 - s.axis[d] * s.axis[d]).max(0.0).sqrt();
            lo[d] = tail[d].min(tip[d]) - e;
            hi[d] = tail[d].max(tip[d]) + e;
        }
        (lo, hi)
    }
    /// Inverse world inertia applied to a vector.
    fn inverse_inertia(&self, v: [f64; 3]) -> [f64; 3] {
        let ax = self.state.axis;
        let along = dot(v, ax);
        let perp = add(v, ax, -along);
        add([perp[0] / self.inertia.1, perp[1] / self.inertia.1, perp[2] / self.inertia.1], ax, along / self.inertia.0)
    }
    /// World inertia applied to a vector.
    fn inertia_times(&self, v: [f64; 3]) -> [f64; 3] {
        let ax = self.state.axis;
        let along = dot(v, ax);
        let perp = add(v, ax, -along);
        add([perp[0] * self.inertia.1, perp[1] * self.inertia.1, perp[2] * self.inertia.1], ax, along * self.inertia.0)
    }
    /// Kinetic energy (translation + rotation), J.
    pub fn kinetic_energy(&self) -> f64 {
        let s = &self.state;
        0.5 * self.geometry.mass * dot(s.velocity, s.velocity) + 0.5 * dot(s.omega, self.inertia_times(s.omega))
    }
    /// Applies an impulse (N s) and an angular impulse about the centre of mass (N m s).
    pub fn apply_impulse(&mut self, impulse: [f64; 3], angular: [f64; 3]) {
        let m = self.geometry.mass;
        self.state.velocity = add(self.state.velocity, impulse, 1.0 / m);
        let l = add(self.inertia_times(self.state.omega), angular, 1.0);
        self.state.omega = self.inverse_inertia(l);
    }
    /// Moves the body over `dt` with velocity `v_mid` and angular velocity `w_mid` (the means of
    /// the start and end of the step): translation, and rotation of the axis by w dt (exact
    /// rotation about the fixed vector w_mid).
    pub fn advance(&mut self, dt: f64, v_mid: [f64; 3], w_mid: [f64; 3]) {
        let s = &mut self.state;
        s.centre = add(s.centre, v_mid, dt);
        let wn = norm(w_mid);
        if wn > 0.0 {
            let k = [w_mid[0] / wn, w_mid[1] / wn, w_mid[2] / wn];
            let th = wn * dt;
            let (c, sn) = (th.cos(), th.sin());
            let a = s.axis;
            // Rodrigues
            let kxa = cross(k, a);
            let kda = dot(k, a);
            let mut r = [0.0; 3];
            for d in 0..3 {
                r[d] = a[d] * c + kxa[d] * sn + k[d] * kda * (1.0 - c);
            }
            let n = norm(r);
            s.axis = [r[0] / n, r[1] / n, r[2] / n];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forrestal() -> Geometry {
        Geometry { diameter: 0.0762, length: 0.53, nose: Nose::Ogive { crh: 3.0 }, mass: 13.0 }
    }

    #[test]
    fn ogive_nose_length_and_profile() {
        let g = forrestal();
        assert!((g.nose_length() - 0.0762 * 2.75f64.sqrt()).abs() < 1e-15);
        assert!((g.profile(g.length - g.nose_length()) - 0.0381).abs() < 1e-12);
        assert!(g.profile(g.length).abs() < 1e-9);
        // ogive volume: exact formula for a tangent ogive
        let (r, a, l) = (3.0 * 0.0762, 0.0381, g.nose_length());
        let exact_nose = std::f64::consts::PI
            * ((r * r + (r - a) * (r - a)) * l
                - l.powi(3) / 3.0
                - (r - a) * (l * (r * r - l * l).sqrt() + r * r * (l / r).asin()));
        let shank = std::f64::consts::PI * a * a * (g.length - l);
        assert!((g.volume() / (exact_nose + shank) - 1.0).abs() < 1e-6, "{} {}", g.volume(), exact_nose + shank);
    }

    #[test]
    fn signed_distance_is_exact_on_simple_points() {
        let g = forrestal();
        let a = 0.0381;
        assert!((g.signed_distance_meridian(0.2, 0.0) + a).abs() < 1e-12); // on the axis in the shank
        assert!((g.signed_distance_meridian(0.2, 0.05) - (0.05 - a)).abs() < 1e-12);
        assert!((g.signed_distance_meridian(-0.01, 0.0) - 0.01).abs() < 1e-12); // behind the tail
        assert!((g.signed_distance_meridian(0.54, 0.0) - 0.01).abs() < 1e-6); // ahead of the tip
        // along the ogive surface the distance is zero
        for t in [0.1, 0.5, 0.9] {
            let xi = g.length - g.nose_length() * (1.0 - t);
            assert!(g.signed_distance_meridian(xi, g.profile(xi)).abs() < 1e-12);
        }
        for nose in [Nose::Hemisphere, Nose::Flat] {
            let h = Geometry { nose, ..g };
            assert!((h.signed_distance_meridian(h.length + 0.01, 0.0) - 0.01).abs() < 1e-12);
        }
    }

    /// The nose arc skipped where its circle is farther than the shank gives the bits of the
    /// full computation, for every nose, at points on a fine grid around the body and on and
    /// near the arcs' ends (where the circle's bound is tight).
    #[test]
    fn bounded_distance_gives_the_full_bits() {
        let g = forrestal();
        let mut points = 0;
        for nose in [Nose::Ogive { crh: 3.0 }, Nose::Ogive { crh: 1.2 }, Nose::Hemisphere, Nose::Flat] {
            let h = Geometry { nose, ..g };
            let mut check = |xi: f64, r: f64| {
                let (fast, full) = (h.meridian_distance(xi, r, true), h.meridian_distance(xi, r, false));
                assert_eq!(fast.to_bits(), full.to_bits(), "{nose:?} at ({xi}, {r})");
                points += 1;
            };
            for i in 0..=400 {
                for j in 0..=100 {
                    check(-0.05 + 0.65 * i as f64 / 400.0, 0.1 * j as f64 / 100.0);
                }
            }
            // the nose base and the tip, and points a few ulps to 1e-6 m around them
            let xb = h.xi_base();
            for (x0, r0) in [(xb, h.radius()), (h.length, 0.0), (h.length, h.profile(h.length))] {
                for dx in [-1e-6, -1e-12, -1e-16, 0.0, 1e-16, 1e-12, 1e-6] {
                    for dr in [-1e-6, -1e-12, 0.0, 1e-12, 1e-6] {
                        check(x0 + dx, (r0 + dr).max(0.0));
                    }
                }
            }
        }
        assert!(points > 160_000, "{points} points");
    }

    #[test]
    fn rotation_and_impulse() {
        let mut p =
            Projectile::new(forrestal(), [0.0; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 100.0], [0.0; 3], None, 0.0).unwrap();
        let e0 = p.kinetic_energy();
        assert!((e0 - 0.5 * 13.0 * 1e4).abs() < 1e-9);
        p.apply_impulse([0.0, 0.0, -13.0], [1.0, 0.0, 0.0]);
        assert!((p.state.velocity[2] - 99.0).abs() < 1e-12);
        assert!((p.state.omega[0] - 1.0 / p.inertia.1).abs() < 1e-12);
        let w = p.state.omega;
        p.advance(0.01, p.state.velocity, w);
        assert!((norm(p.state.axis) - 1.0).abs() < 1e-15);
        assert!(p.state.axis[1] < 0.0, "rotation about +x tilts +z towards -y");
        assert!(Projectile::new(forrestal(), [0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3], None, 0.0).is_err());
        assert!(Geometry { length: 0.1, ..forrestal() }.validate().is_err());
    }
}

/// A projectile coupled to the grid: the body, its occupancy field and the bookkeeping of the
/// exchange with the target.
#[derive(Clone, Debug)]
pub struct Coupled {
    /// The body.
    pub body: Projectile,
    /// Projectile volume fraction per cell (padded; nonzero only in `block`).
    pub fraction: Vec<f64>,
    /// Cell block around the body at the last occupancy.
    pub block: [std::ops::Range<usize>; 3],
    /// Symmetry planes (low faces) the body straddles.
    pub mirror: [bool; 3],
    /// The void material the body's volume is (for the target).
    pub void: usize,
    /// Sub-cell samples per axis for the occupancy.
    pub samples: usize,
    /// Exchange of the last step.
    pub last: crate::kernels::couple::Exchange,
    /// Force on the body in the last step (impulse / dt), N.
    pub force: [f64; 3],
    /// Velocity before the last step, m/s.
    pub velocity_before: [f64; 3],
    /// Kinetic energy moved into the target by the constraint, J (domain share, summed).
    pub dissipated: f64,
    /// Target volume displaced by `exclude`, m^3 (summed), and left inside the body (last step).
    pub displaced: f64,
    /// See `displaced`.
    pub embedded: f64,
    /// Largest embedded volume seen, m^3.
    pub embedded_max: f64,
    /// Compression work `exclude` added to the target (domain share), J: the coupling's energy gap.
    pub exclusion_work: f64,
    /// Compression work of the last `exclude` per cell, J (allocated when the control
    /// `exclusion_paid` is on: `couple::pay_exclusion`).
    pub cell_work: Vec<f64>,
    /// Velocity change per cell of the payment (work arrays, allocated with `cell_work`), m/s.
    pub pay_rate: [Vec<f64>; 3],
    /// Work the body paid for (domain share), J.
    pub exclusion_paid: f64,
    /// Fraction of the physical body inside the domain: 1 / 2^(mirror planes).
    pub share: f64,
    /// Flight record (set at initialisation).
    pub flight: Flight,
}

impl Coupled {
    /// Couples `body` to a box `grid` of the domain `global` (the same grid for a single box);
    /// checks symmetry against the mirror planes (the domain's symmetry faces `bc`).
    pub fn new(
        body: Projectile,
        grid: &crate::mesh::Grid,
        global: &crate::mesh::Grid,
        bc: &crate::kernels::halo::Boundaries,
        void: usize,
        samples: usize,
    ) -> Result<Coupled> {
        let mirror = crate::kernels::couple::mirrors(global, bc, &body);
        for d in 0..3 {
            if !mirror[d] {
                continue;
            }
            let x0 = global.nodes[d][crate::mesh::GHOST];
            let s = &body.state;
            let tol = 1e-9 * body.geometry.length;
            if (s.centre[d] - x0).abs() > tol || s.axis[d].abs() > 1e-12 || s.velocity[d].abs() > 1e-12 {
                return Err(CelError::arg(
                    "projectile",
                    format!(
                        "it crosses the symmetry plane {} = {x0} m but is not symmetric about it (axis, centre and \
                         velocity must lie in the plane)",
                        ["x", "y", "z"][d]
                    ),
                ));
            }
        }
        let k = mirror.iter().filter(|m| **m).count();
        let block = crate::kernels::couple::block(grid, &body);
        let flight = Flight::new(&body, f64::INFINITY, f64::INFINITY, 1.0e4);
        let mut c = Coupled {
            velocity_before: body.state.velocity,
            body,
            fraction: vec![0.0; grid.cell_len()],
            block: block.clone(),
            mirror,
            void,
            samples,
            last: Default::default(),
            force: [0.0; 3],
            dissipated: 0.0,
            displaced: 0.0,
            embedded: 0.0,
            embedded_max: 0.0,
            exclusion_work: 0.0,
            cell_work: Vec::new(),
            pay_rate: Default::default(),
            exclusion_paid: 0.0,
            share: 1.0 / (1u32 << k) as f64,
            flight,
        };
        let wide = crate::kernels::couple::occupancy_block(grid, &block);
        crate::kernels::couple::occupancy(grid, &c.body, samples, &wide, &wide, &mut c.fraction);
        Ok(c)
    }
}

/// What the projectile is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Still moving forward.
    Flying = 0,
    /// Came to rest (forward velocity <= 0) inside the target.
    Stopped = 1,
    /// Its tail has passed the target's rear face (perforation).
    Exited = 2,
    /// Part of it has left the domain.
    LeftDomain = 3,
}

/// A projectile moving forward at less than this fraction of its striking speed inside the
/// target counts as stopped (it would otherwise creep on the elastic rebound for milliseconds).
pub const STOP_FRACTION: f64 = 1e-3;

/// The flight record: target faces along the initial line of flight, the deceleration (raw and
/// low-pass filtered), the depth, and the end of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flight {
    /// Initial flight direction (unit).
    pub dir: [f64; 3],
    /// Initial nose tip, m.
    pub tip0: [f64; 3],
    /// Distance from the initial tip to the target face along `dir`, m.
    pub face: f64,
    /// Distance to the target's rear face, m (infinite if the target reaches the domain end).
    pub rear: f64,
    /// Cut-off frequency of the filter, Hz.
    pub filter_hz: f64,
    /// Filter state (output, its rate).
    pub filtered: f64,
    pub(crate) filtered_rate: f64,
    /// Deceleration along `dir` in the last step (raw), m/s^2.
    pub deceleration: f64,
    /// Deepest nose-tip depth below the face, m.
    pub depth_max: f64,
    /// Status.
    pub status: Status,
    /// Time the projectile stopped, s (NaN while flying).
    pub stop_time: f64,
    /// Striking speed along `dir`, m/s.
    pub v0: f64,
    /// Time its tail passed the rear face, s (NaN if not).
    pub exit_time: f64,
    /// Forward velocity at the exit, m/s (0 if stopped).
    pub residual_velocity: f64,
}

impl Flight {
    /// A record for a projectile flying along its initial velocity (or axis if at rest).
    pub fn new(p: &Projectile, face: f64, rear: f64, filter_hz: f64) -> Flight {
        let v = p.state.velocity;
        let n = dot(v, v).sqrt();
        let dir = if n > 0.0 { [v[0] / n, v[1] / n, v[2] / n] } else { p.state.axis };
        Flight {
            dir,
            tip0: p.tip(),
            face,
            rear,
            filter_hz,
            filtered: 0.0,
            filtered_rate: 0.0,
            deceleration: 0.0,
            depth_max: 0.0,
            status: Status::Flying,
            stop_time: f64::NAN,
            v0: n,
            exit_time: f64::NAN,
            residual_velocity: f64::NAN,
        }
    }
    /// Nose-tip depth below the target face along the initial line of flight, m.
    pub fn depth(&self, p: &Projectile) -> f64 {
        let t = p.tip();
        dot([t[0] - self.tip0[0], t[1] - self.tip0[1], t[2] - self.tip0[2]], self.dir) - self.face
    }
    /// Updates the record after a step of `dt` ending at `time`; `inside`: the body is still
    /// inside the domain.
    pub fn update(&mut self, p: &Projectile, v_before: [f64; 3], dt: f64, time: f64, inside: bool) {
        let dv = dot(
            [p.state.velocity[0] - v_before[0], p.state.velocity[1] - v_before[1], p.state.velocity[2] - v_before[2]],
            self.dir,
        );
        self.deceleration = -dv / dt;
        // critically damped second-order low-pass, backward Euler (unconditionally stable)
        let w = 2.0 * std::f64::consts::PI * self.filter_hz;
        let rate = (self.filtered_rate + dt * w * w * (self.deceleration - self.filtered))
            / (1.0 + 2.0 * w * dt + w * w * dt * dt);
        self.filtered_rate = rate;
        self.filtered += dt * rate;
        let depth = self.depth(p);
        self.depth_max = self.depth_max.max(depth);
        if self.status != Status::Flying {
            return;
        }
        let forward = dot(p.state.velocity, self.dir);
        let tail = add(p.state.centre, p.state.axis, -p.xi_cm);
        let tail_dist = dot([tail[0] - self.tip0[0], tail[1] - self.tip0[1], tail[2] - self.tip0[2]], self.dir);
        if !inside {
            self.status = Status::LeftDomain;
            self.stop_time = time;
            self.residual_velocity = forward.max(0.0);
        } else if forward <= STOP_FRACTION * self.v0 && depth > 0.0 {
            self.status = Status::Stopped;
            self.stop_time = time;
            self.residual_velocity = 0.0;
        } else if tail_dist > self.rear {
            self.status = Status::Exited;
            self.exit_time = time;
            self.stop_time = time;
            self.residual_velocity = forward;
        }
    }
}
