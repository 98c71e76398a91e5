//! Scene files (TOML, docs/SCENES.md): grid, boundaries, materials, regions, initial
//! velocity and energy, controls, run control and output. A scene builds the same
//! `Simulation` that the C API builds call by call.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{CelError, Result, Status};
use crate::kernels::halo::BoundaryKind;
use crate::materials::Material;
use crate::mesh::{Axis, GradedSegment};
use crate::regions::Shape;
use crate::sim::{Deposit, Region, Simulation, Thermo, VelocityInit};

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    title: Option<String>,
    grid: GridSpec,
    #[serde(default)]
    boundaries: BoundarySpec,
    materials: Vec<MaterialSpec>,
    regions: Vec<RegionSpec>,
    #[serde(default)]
    deposits: Vec<DepositSpec>,
    #[serde(default)]
    velocity: Vec<VelocitySpec>,
    #[serde(default)]
    controls: std::collections::BTreeMap<String, f64>,
    run: RunSpecFile,
    #[serde(default)]
    output: OutputSpecFile,
    #[serde(default)]
    projectile: Option<ProjectileSpecFile>,
    #[serde(default)]
    rebar: Option<RebarSpecFile>,
}

/// `[rebar]`: reinforcing bars carried by particles (docs/SCENES.md).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RebarSpecFile {
    /// Particles per axis in each cell a bar touches (default 4).
    eta: Option<usize>,
    #[serde(default)]
    bars: Vec<BarSpecFile>,
    #[serde(default)]
    mats: Vec<MatSpecFile>,
}

/// `[[rebar.bars]]`: one straight bar.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct BarSpecFile {
    material: String,
    start: [f64; 3],
    end: [f64; 3],
    diameter: f64,
    id: Option<usize>,
}

/// `[[rebar.mats]]`: two orthogonal layers of bars near a slab face.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct MatSpecFile {
    material: String,
    /// Axis normal to the face: "x", "y" or "z".
    axis: String,
    face: f64,
    /// +1: the slab lies on the face's positive side; -1: on its negative side.
    inward: f64,
    cover: f64,
    spacing: f64,
    #[serde(default)]
    offset: f64,
    diameter: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    first_id: Option<usize>,
}

/// `[projectile]`: a rigid projectile (docs/SCENES.md).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ProjectileSpecFile {
    /// "ogive" (needs crh), "hemisphere" or "flat".
    nose: String,
    crh: Option<f64>,
    diameter: f64,
    length: f64,
    mass: f64,
    /// Nose tip position, m.
    tip: [f64; 3],
    /// Axis direction (tail to tip); default along the velocity.
    axis: Option<[f64; 3]>,
    velocity: [f64; 3],
    #[serde(default)]
    angular_velocity: Option<[f64; 3]>,
    /// Axial and transverse moments of inertia about the centre of mass, kg m^2.
    inertia: Option<[f64; 2]>,
    #[serde(default)]
    friction: Option<f64>,
    samples: Option<usize>,
    filter_hz: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct GridSpec {
    /// Reference (finest) cell size of the scene, m: `cel3d run --cell H` scales every cell
    /// size of the grid by H / cell.
    cell: Option<f64>,
    x: AxisSpec,
    y: AxisSpec,
    z: AxisSpec,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct AxisSpec {
    lo: Option<f64>,
    hi: Option<f64>,
    cells: Option<usize>,
    /// [[start, end, size_start, size_end], ...]
    segments: Option<Vec<[f64; 4]>>,
    nodes: Option<Vec<f64>>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct BoundarySpec {
    default: Option<String>,
    x_lo: Option<String>,
    x_hi: Option<String>,
    y_lo: Option<String>,
    y_hi: Option<String>,
    z_lo: Option<String>,
    z_hi: Option<String>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct MaterialSpec {
    name: String,
    model: Option<String>,
    preset: Option<String>,
    gamma: Option<f64>,
    rho0: Option<f64>,
    c0: Option<f64>,
    gamma0: Option<f64>,
    a: Option<f64>,
    s1: Option<f64>,
    s2: Option<f64>,
    s3: Option<f64>,
    strength: Option<StrengthSpec>,
    /// HJC parameters (model = "hjc"): `base` = an HJC preset to start from, then any of
    /// `hjc::PARAMETER_NAMES` to set or override.
    hjc: Option<toml::Table>,
    priority: Option<i32>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct StrengthSpec {
    model: String,
    shear_modulus: f64,
    yield_stress: Option<f64>,
    #[serde(rename = "A")]
    a: Option<f64>,
    #[serde(rename = "B")]
    b: Option<f64>,
    n: Option<f64>,
    #[serde(rename = "C")]
    c: Option<f64>,
    m: Option<f64>,
    reference_rate: Option<f64>,
    room_temperature: Option<f64>,
    melt_temperature: Option<f64>,
    specific_heat: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RegionSpec {
    material: String,
    shape: String,
    lo: Option<[f64; 3]>,
    hi: Option<[f64; 3]>,
    centre: Option<[f64; 3]>,
    radius: Option<f64>,
    base: Option<[f64; 3]>,
    axis: Option<[f64; 3]>,
    density: Option<f64>,
    sie: Option<f64>,
    pressure: Option<f64>,
    velocity: Option<[f64; 3]>,
    /// STL file (shape = "stl"), relative to the scene file.
    file: Option<String>,
    /// Metres per STL unit (shape = "stl"; default 1).
    scale: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct DepositSpec {
    centre: [f64; 3],
    #[serde(default)]
    radius: f64,
    energy: f64,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct VelocitySpec {
    kind: String,
    centre: [f64; 3],
    speed: f64,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RunSpecFile {
    end_time: f64,
    max_cycles: Option<u64>,
    threads: Option<usize>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct OutputSpecFile {
    dir: Option<String>,
    every_time: Option<f64>,
    every_cycles: Option<u64>,
}

/// Run control and output of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Title.
    pub title: String,
    /// End time, s.
    pub end_time: f64,
    /// Stop after this many cycles.
    pub max_cycles: Option<u64>,
    /// Output directory (relative paths resolve against the current directory).
    pub output_dir: PathBuf,
    /// Simulated time between field files, s.
    pub every_time: Option<f64>,
    /// Cycles between field files.
    pub every_cycles: Option<u64>,
}

fn scene_err(path: &Path, msg: impl std::fmt::Display) -> CelError {
    CelError::new(Status::ErrScene, format!("{}: {msg}", path.display()))
}

/// A scene error about `what` ("regions[1]", "grid.x", "controls.cfl", "materials[0]"), with
/// the line of the key it concerns (named by `what` or by the message's `argument 'key'` /
/// `needs key`) or else of the table: `file:line: what: message`.
fn scene_err_at(path: &Path, text: &str, what: &str, msg: &str) -> CelError {
    match locate(text, what, msg) {
        Some(line) => CelError::new(Status::ErrScene, format!("{}:{line}: {what}: {msg}", path.display())),
        None => scene_err(path, format!("{what}: {msg}")),
    }
}

/// 1-based line of the table (and key) an error names; see [`scene_err_at`].
fn locate(text: &str, what: &str, msg: &str) -> Option<usize> {
    let (table, index, mut key) = match what.split_once('[') {
        Some((t, rest)) => {
            let (i, tail) = rest.split_once(']')?;
            (t, i.parse::<usize>().ok()?, tail.strip_prefix('.').map(str::to_string))
        }
        None => match what.split_once('.') {
            Some((t, k)) => (t, 0, Some(k.to_string())),
            None => (what, 0, None),
        },
    };
    let quoted = |after: &str| -> Option<String> {
        let rest = msg.split(after).nth(1)?;
        let k: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        (!k.is_empty()).then_some(k)
    };
    if key.is_none() {
        key = quoted("argument '").or_else(|| quoted("needs "));
    }
    let lines: Vec<&str> = text.lines().collect();
    let is_header = |l: &str| {
        let l = l.split('#').next().unwrap_or("").trim();
        l == format!("[[{table}]]") || l == format!("[{table}]")
    };
    let start = lines.iter().enumerate().filter(|(_, l)| is_header(l)).nth(index).map(|(i, _)| i)?;
    let end = (start + 1..lines.len()).find(|&i| lines[i].trim_start().starts_with('[')).unwrap_or(lines.len());
    let key_line = key.and_then(|k| {
        (start + 1..end).find(|&i| {
            let l = lines[i].trim_start();
            l.strip_prefix(k.as_str()).is_some_and(|r| r.trim_start().starts_with('='))
        })
    });
    Some(key_line.unwrap_or(start) + 1)
}

/// Parses a scene file into a described (not yet initialised) simulation and its run spec.
pub fn load(path: &Path) -> Result<(Simulation, RunSpec)> {
    let text = std::fs::read_to_string(path).map_err(|e| CelError::io(path, e))?;
    parse(&text, path)
}

/// Parses scene text; `path` is used in messages.
pub fn parse(text: &str, path: &Path) -> Result<(Simulation, RunSpec)> {
    parse_scaled(text, path, None)
}

/// Loads a scene with its grid rescaled to the reference cell size `cell` (m; the scene's
/// `grid.cell` must be set): uniform axes get round(cells * grid.cell / cell) cells, graded
/// segments have their sizes multiplied by cell / grid.cell.
pub fn load_scaled(path: &Path, cell: Option<f64>) -> Result<(Simulation, RunSpec)> {
    let text = std::fs::read_to_string(path).map_err(|e| CelError::io(path, e))?;
    parse_scaled(&text, path, cell)
}

/// See [`load_scaled`].
pub fn parse_scaled(text: &str, path: &Path, cell: Option<f64>) -> Result<(Simulation, RunSpec)> {
    let f: SceneFile = toml::from_str(text).map_err(|e| scene_err(path, e))?;
    let ctx = |what: String| move |e: CelError| scene_err_at(path, text, &what, &e.message);
    let at = |what: &str, msg: String| scene_err_at(path, text, what, &msg);
    let mut sim = Simulation::new();
    let factor = match (cell, f.grid.cell) {
        (None, _) => 1.0,
        (Some(h), Some(h0)) if h.is_finite() && h > 0.0 && h0.is_finite() && h0 > 0.0 => h / h0,
        (Some(h), Some(_)) => return Err(scene_err(path, format!("--cell must be finite and > 0, got {h}"))),
        (Some(_), None) => {
            return Err(scene_err(path, "the scene has no grid.cell (reference cell size) to rescale"));
        }
    };
    for (d, (name, a)) in [("x", &f.grid.x), ("y", &f.grid.y), ("z", &f.grid.z)].into_iter().enumerate() {
        let axis = match (a.lo, a.hi, a.cells, &a.segments, &a.nodes) {
            (Some(lo), Some(hi), Some(n), None, None) => {
                Axis::uniform(lo, hi, ((n as f64 / factor).round() as usize).max(1))
            }
            (None, None, None, Some(s), None) => Axis::graded(
                &s.iter()
                    .map(|v| GradedSegment {
                        start: v[0],
                        end: v[1],
                        size_start: v[2] * factor,
                        size_end: v[3] * factor,
                    })
                    .collect::<Vec<_>>(),
            ),
            (None, None, None, None, Some(_)) if factor != 1.0 => {
                Err(CelError::arg("nodes", "an axis given by its nodes cannot be rescaled with --cell"))
            }
            (None, None, None, None, Some(n)) => {
                if n.len() < 2 || n.windows(2).any(|w| !(w[1] > w[0]) || !w[0].is_finite() || !w[1].is_finite()) {
                    Err(CelError::arg("nodes", "need at least 2 finite, strictly increasing coordinates"))
                } else {
                    Ok(Axis { nodes: n.clone() })
                }
            }
            _ => Err(CelError::arg("grid", "give either lo, hi and cells, or segments, or nodes")),
        }
        .map_err(ctx(format!("grid.{name}")))?;
        sim.set_axis(d, axis).map_err(ctx(format!("grid.{name}")))?;
    }
    let b = &f.boundaries;
    let faces = [[&b.x_lo, &b.x_hi], [&b.y_lo, &b.y_hi], [&b.z_lo, &b.z_hi]];
    for (d, pair) in faces.iter().enumerate() {
        for (side, v) in pair.iter().enumerate() {
            let name = v.as_ref().or(b.default.as_ref());
            if let Some(n) = name {
                let kind = BoundaryKind::from_name(n).ok_or_else(|| {
                    at("boundaries", format!("unknown kind '{n}' (symmetry, outflow, non_reflecting)"))
                })?;
                sim.set_boundary(d, side, kind).map_err(ctx("boundaries".into()))?;
            }
        }
    }
    for (i, m) in f.materials.iter().enumerate() {
        let what = format!("materials[{i}] ('{}')", m.name);
        let need = |v: Option<f64>, key: &str| v.ok_or_else(|| at(&what, format!("needs {key}")));
        let mut mat = match (m.model.as_deref(), m.preset.as_deref()) {
            (Some("ideal_gas"), None) => Material::ideal_gas(&m.name, need(m.gamma, "gamma")?),
            (Some("void"), None) => Material::void(&m.name),
            (Some("mie_gruneisen"), None) => Material::mie_gruneisen(
                &m.name,
                crate::materials::MieGruneisen {
                    rho0: need(m.rho0, "rho0")?,
                    c0: need(m.c0, "c0")?,
                    gamma0: need(m.gamma0, "gamma0")?,
                    a: m.a.unwrap_or(0.0),
                    s1: need(m.s1, "s1")?,
                    s2: m.s2.unwrap_or(0.0),
                    s3: m.s3.unwrap_or(0.0),
                },
            ),
            (Some("hjc"), None) => {
                let t =
                    m.hjc.as_ref().ok_or_else(|| at(&what, "model 'hjc' needs a [materials.hjc] table".to_string()))?;
                Material::hjc(&m.name, hjc_params(t).map_err(|e| at(&what, format!("hjc: {e}")))?)
            }
            (None, Some(p)) => crate::presets::material(p, &m.name),
            (Some(other), None) => {
                return Err(scene_err(
                    path,
                    format!("{what}: unknown model '{other}' (ideal_gas, mie_gruneisen, hjc, void)"),
                ));
            }
            _ => return Err(at(&what, "give exactly one of model and preset".to_string())),
        }
        .map_err(ctx(what.clone()))?;
        if m.hjc.is_some() && m.model.as_deref() != Some("hjc") {
            return Err(at(&what, "an hjc table needs model = \"hjc\"".to_string()));
        }
        if let Some(st) = &m.strength {
            let need = |v: Option<f64>, key: &str| v.ok_or_else(|| at(&what, format!("strength needs {key}")));
            let s = match st.model.as_str() {
                "elastic_plastic" => crate::materials::Strength::ElasticPlastic {
                    shear_modulus: st.shear_modulus,
                    yield_stress: need(st.yield_stress, "yield_stress")?,
                },
                "johnson_cook" => crate::materials::Strength::JohnsonCook(crate::materials::JohnsonCook {
                    shear_modulus: st.shear_modulus,
                    a: need(st.a, "A")?,
                    b: need(st.b, "B")?,
                    n: need(st.n, "n")?,
                    c: need(st.c, "C")?,
                    m: need(st.m, "m")?,
                    rate0: st.reference_rate.unwrap_or(1.0),
                    t_room: need(st.room_temperature, "room_temperature")?,
                    t_melt: need(st.melt_temperature, "melt_temperature")?,
                    specific_heat: need(st.specific_heat, "specific_heat")?,
                }),
                other => {
                    return Err(scene_err(
                        path,
                        format!("{what}: unknown strength model '{other}' (elastic_plastic, johnson_cook)"),
                    ));
                }
            };
            mat = mat.with_strength(s).map_err(ctx(what.clone()))?;
        }
        if let Some(p) = m.priority {
            mat.priority = p;
        }
        sim.add_material(mat).map_err(ctx(what))?;
    }
    // controls before the regions: fills computed while describing (STL) use fill_samples
    // cfl_unchecked first: it decides which cfl values the others may set
    let (first, rest): (Vec<_>, Vec<_>) = f.controls.iter().partition(|(k, _)| k.as_str() == "cfl_unchecked");
    for (k, v) in first.into_iter().chain(rest) {
        sim.set_control(k, *v).map_err(ctx(format!("controls.{k}")))?;
    }
    for (i, r) in f.regions.iter().enumerate() {
        let what = format!("regions[{i}]");
        let need3 =
            |v: Option<[f64; 3]>, key: &str| v.ok_or_else(|| at(&what, format!("shape '{}' needs {key}", r.shape)));
        let need = |v: Option<f64>, key: &str| v.ok_or_else(|| at(&what, format!("shape '{}' needs {key}", r.shape)));
        // an STL region is its surface's sampled fractions; the others are analytic shapes
        enum Fill {
            Shape(Shape),
            Surface(crate::stl::Surface),
        }
        let fill = match r.shape.as_str() {
            "stl" => {
                let file = r.file.as_ref().ok_or_else(|| at(&what, "shape 'stl' needs file".to_string()))?;
                let full = path.parent().unwrap_or(Path::new(".")).join(file);
                let (sf, notes) = crate::stl::read(&full, r.scale.unwrap_or(1.0)).map_err(ctx(what.clone()))?;
                if notes.degenerate > 0 {
                    log::warn!("{}: {} zero-area triangles dropped", full.display(), notes.degenerate);
                }
                Fill::Surface(sf)
            }
            "all" => Fill::Shape(Shape::All),
            "box" => Fill::Shape(Shape::Box { lo: need3(r.lo, "lo")?, hi: need3(r.hi, "hi")? }),
            "sphere" => {
                Fill::Shape(Shape::Sphere { centre: need3(r.centre, "centre")?, radius: need(r.radius, "radius")? })
            }
            "cylinder" => Fill::Shape(Shape::Cylinder {
                base: need3(r.base, "base")?,
                axis: need3(r.axis, "axis")?,
                radius: need(r.radius, "radius")?,
            }),
            other => {
                return Err(at(&what, format!("unknown shape '{other}' (all, box, sphere, cylinder, stl)")));
            }
        };
        let material = sim.material_id(&r.material).map_err(ctx(what.clone()))?;
        let thermo = match (r.sie, r.pressure) {
            (Some(e), None) => Thermo::Sie(e),
            (None, Some(p)) => Thermo::Pressure(p),
            (None, None) => Thermo::Sie(0.0),
            _ => return Err(at(&what, "give sie or pressure, not both".to_string())),
        };
        let density = if sim.materials[material].is_void() { 0.0 } else { need(r.density, "density")? };
        let velocity = r.velocity.unwrap_or([0.0; 3]);
        match fill {
            Fill::Shape(shape) => sim.add_region(Region { material, shape, density, thermo, velocity }),
            Fill::Surface(sf) => sim.add_surface_region(material, &sf, density, thermo, velocity),
        }
        .map_err(ctx(what))?;
    }
    if let Some((i, why)) = sim.region_outside_grid() {
        return Err(at(&format!("regions[{i}]"), why));
    }
    for (i, d) in f.deposits.iter().enumerate() {
        sim.add_deposit(Deposit { centre: d.centre, radius: d.radius, energy: d.energy })
            .map_err(ctx(format!("deposits[{i}]")))?;
    }
    for (i, v) in f.velocity.iter().enumerate() {
        if v.kind != "radial" {
            return Err(at(&format!("velocity[{i}]"), format!("unknown kind '{}' (radial)", v.kind)));
        }
        sim.add_velocity(VelocityInit::Radial { centre: v.centre, speed: v.speed })
            .map_err(ctx(format!("velocity[{i}]")))?;
    }
    if let Some(t) = f.run.threads {
        sim.threads = t;
    }
    if let Some(p) = &f.projectile {
        let ctx_p = |e: CelError| at("projectile", e.message);
        let nose = match (p.nose.as_str(), p.crh) {
            ("ogive", Some(crh)) => crate::projectile::Nose::Ogive { crh },
            ("ogive", None) => return Err(scene_err(path, "projectile: an ogive nose needs crh")),
            ("hemisphere", _) => crate::projectile::Nose::Hemisphere,
            ("flat", _) => crate::projectile::Nose::Flat,
            (other, _) => {
                return Err(at("projectile.nose", format!("unknown nose '{other}' (ogive, hemisphere, flat)")));
            }
        };
        let geometry = crate::projectile::Geometry { diameter: p.diameter, length: p.length, nose, mass: p.mass };
        let body = crate::projectile::Projectile::new(
            geometry,
            p.tip,
            p.axis.unwrap_or(p.velocity),
            p.velocity,
            p.angular_velocity.unwrap_or([0.0; 3]),
            p.inertia.map(|i| (i[0], i[1])),
            p.friction.unwrap_or(0.0),
        )
        .map_err(ctx_p)?;
        sim.set_projectile(body).map_err(ctx_p)?;
        let spec = sim.projectile.as_mut().unwrap();
        if let Some(n) = p.samples {
            if !(1..=16).contains(&n) {
                return Err(at("projectile.samples", format!("must be in 1..=16, got {n}")));
            }
            spec.samples = n;
        }
        if let Some(fh) = p.filter_hz {
            if !(fh.is_finite() && fh > 0.0) {
                return Err(at("projectile.filter_hz", format!("must be > 0, got {fh}")));
            }
            spec.filter_hz = fh;
        }
    }
    if let Some(r) = &f.rebar {
        let mat_id =
            |sim: &Simulation, name: &str, what: String| sim.material_id(name).map_err(|e| at(&what, e.message));
        let mut next_id = 0usize;
        for (i, b) in r.bars.iter().enumerate() {
            let what = format!("rebar.bars[{i}]");
            let material = mat_id(&sim, &b.material, what.clone())?;
            let id = b.id.unwrap_or(next_id);
            next_id = id + 1;
            let bar = crate::rebar::Bar { start: b.start, end: b.end, diameter: b.diameter, material, id };
            sim.add_bar(bar).map_err(|e| at(&what, e.message))?;
        }
        for (i, m) in r.mats.iter().enumerate() {
            let what = format!("rebar.mats[{i}]");
            let material = mat_id(&sim, &m.material, what.clone())?;
            let axis = match m.axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => return Err(at(&format!("{what}.axis"), format!("must be x, y or z, got '{other}'"))),
            };
            let mat = crate::rebar::Mat {
                axis,
                face: m.face,
                inward: m.inward,
                cover: m.cover,
                spacing: m.spacing,
                offset: m.offset,
                diameter: m.diameter,
                lo: m.lo,
                hi: m.hi,
                material,
                first_id: m.first_id.unwrap_or(next_id),
            };
            let n = sim.add_rebar_mat(mat).map_err(|e| at(&what, e.message))?;
            next_id = mat.first_id + n;
        }
        if let Some(eta) = r.eta {
            sim.set_rebar_eta(eta).map_err(|e| at("rebar.eta", e.message))?;
        }
    }
    if !(f.run.end_time.is_finite() && f.run.end_time > 0.0) {
        return Err(at("run.end_time", format!("must be finite and > 0, got {}", f.run.end_time)));
    }
    if let Some(t) = f.output.every_time
        && !(t.is_finite() && t > 0.0)
    {
        return Err(at("output.every_time", format!("must be > 0, got {t}")));
    }
    if f.output.every_cycles == Some(0) {
        return Err(scene_err(path, "output.every_cycles must be >= 1"));
    }
    let spec = RunSpec {
        title: f
            .title
            .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()),
        end_time: f.run.end_time,
        max_cycles: f.run.max_cycles,
        output_dir: PathBuf::from(f.output.dir.unwrap_or_else(|| "output".into())),
        every_time: f.output.every_time,
        every_cycles: f.output.every_cycles,
    };
    Ok((sim, spec))
}

/// HJC parameters from a scene table: `base` preset (optional), then named overrides; every
/// parameter must end up set.
fn hjc_params(t: &toml::Table) -> std::result::Result<crate::hjc::HjcParams, String> {
    use crate::hjc::PARAMETER_NAMES;
    let mut v = [f64::NAN; 20];
    if let Some(b) = t.get("base") {
        let name = b.as_str().ok_or("base must be a preset name")?;
        match crate::presets::material(name, "base").map_err(|e| e.message)?.model {
            crate::materials::Model::Hjc(h) => v = h.p.as_array(),
            _ => return Err(format!("base '{name}' is not an HJC preset (hjc-23mpa, hjc-48mpa)")),
        }
    }
    for (k, val) in t {
        if k == "base" {
            continue;
        }
        let i = PARAMETER_NAMES
            .iter()
            .position(|n| n == k)
            .ok_or_else(|| format!("unknown parameter '{k}' (known: base, {})", PARAMETER_NAMES.join(", ")))?;
        v[i] = val
            .as_float()
            .or_else(|| val.as_integer().map(|x| x as f64))
            .ok_or_else(|| format!("{k} must be a number"))?;
    }
    if let Some(i) = v.iter().position(|x| x.is_nan()) {
        return Err(format!("parameter '{}' is not set (give it, or a base preset)", PARAMETER_NAMES[i]));
    }
    Ok(crate::hjc::HjcParams::from_array(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = r#"
[grid]
x = { lo = 0.0, hi = 1.0, cells = 4 }
y = { lo = 0.0, hi = 1.0, cells = 1 }
z = { lo = 0.0, hi = 1.0, cells = 1 }
[[materials]]
name = "gas"
model = "ideal_gas"
gamma = 1.4
[[regions]]
material = "gas"
shape = "all"
density = 1.0
pressure = 1.0
[run]
end_time = 0.1
"#;

    #[test]
    fn minimal_scene_parses() {
        let (sim, spec) = parse(MIN, Path::new("min.toml")).unwrap();
        assert_eq!(sim.materials.len(), 1);
        assert_eq!(spec.end_time, 0.1);
    }

    #[test]
    fn unknown_key_names_file_and_line() {
        let bad = MIN.replace("gamma = 1.4", "gama = 1.4");
        let e = parse(&bad, Path::new("bad.toml")).err().unwrap();
        assert_eq!(e.status, Status::ErrScene);
        assert!(
            e.message.contains("bad.toml") && e.message.contains("gama") && e.message.contains("line"),
            "{}",
            e.message
        );
    }

    #[test]
    fn bad_gamma_names_the_material() {
        let bad = MIN.replace("gamma = 1.4", "gamma = 0.5");
        let e = parse(&bad, Path::new("bad.toml")).err().unwrap();
        assert!(e.message.contains("materials[0]") && e.message.contains("gamma"), "{}", e.message);
    }
}
