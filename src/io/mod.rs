//! Output: HDF5 field files with an XDMF time series (ParaView), `history.csv` and
//! `summary.json`. Every file is written under a temporary name and renamed into place, so a
//! crash never leaves a half-written file under the final name.

pub mod hdf5_fields;

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{CelError, Result};

/// Writes `bytes` to `path` atomically (temporary file in the same directory, fsync, rename).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_name(path);
    let r = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    r.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CelError::io(path, e)
    })
}

/// Temporary sibling name used for atomic writes.
pub fn tmp_name(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(format!(".tmp{}", std::process::id()));
    PathBuf::from(s)
}

/// Removes the temporary files a killed run left in `dir` (names ending in `.tmp<pid>`, which
/// `atomic_write` and the field writer use); returns how many. Never touches final names.
pub fn remove_stale_temporaries(dir: &Path) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let stale = name
            .rsplit_once(".tmp")
            .is_some_and(|(base, pid)| !base.is_empty() && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()));
        if stale && std::fs::remove_file(e.path()).is_ok() {
            n += 1;
        }
    }
    n
}

/// One row of `history.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryRow {
    /// Simulated time, s.
    pub time: f64,
    /// Cycle.
    pub cycle: u64,
    /// Step, s.
    pub dt: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Internal energy, J.
    pub internal_energy: f64,
    /// Total energy (target internal + kinetic, plus the projectile's kinetic share), J.
    pub total_energy: f64,
    /// Projectile columns, when the scene has one.
    pub projectile: Option<ProjectileRow>,
    /// Rebar columns, when the scene has bars.
    pub bars: Option<BarRow>,
}

/// The rebar's part of a history row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarRow {
    /// Largest particle displacement from its seeding position, m.
    pub max_displacement: f64,
    /// Particles updated in the step, over every box (each exactly once: the census), count.
    pub particles: u64,
    /// Their mass (summed exactly), kg.
    pub mass: f64,
}

/// The projectile's part of a history row (SI; directions in the world frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProjectileRow {
    /// Nose tip, m.
    pub tip: [f64; 3],
    /// Velocity of the centre of mass, m/s.
    pub velocity: [f64; 3],
    /// Deceleration along the initial line of flight, raw, m/s^2.
    pub deceleration: f64,
    /// The same, low-pass filtered, m/s^2.
    pub deceleration_filtered: f64,
    /// Nose-tip depth below the target face, m.
    pub depth: f64,
    /// Force on the projectile (whole body), N.
    pub force: [f64; 3],
    /// Kinetic energy of the whole body, J.
    pub kinetic_energy: f64,
    /// Target momentum plus the projectile's domain share along the flight direction, kg m/s.
    pub total_momentum: f64,
}

/// Standard gravity, m/s^2 (deceleration in g).
pub const G0: f64 = 9.80665;

/// `history.csv` text.
pub fn history_csv(rows: &[HistoryRow]) -> String {
    let with_p = rows.iter().any(|r| r.projectile.is_some());
    let mut s = String::from("time_s,cycle,dt_s,mass_kg,kinetic_energy_J,internal_energy_J,total_energy_J");
    if with_p {
        s += ",tip_x_m,tip_y_m,tip_z_m,velocity_x_m_s,velocity_y_m_s,velocity_z_m_s,deceleration_m_s2,deceleration_g,\
deceleration_filtered_m_s2,deceleration_filtered_g,depth_m,force_x_N,force_y_N,force_z_N,projectile_kinetic_energy_J,\
total_momentum_along_flight_kg_m_s";
    }
    let with_bars = rows.iter().any(|r| r.bars.is_some());
    if with_bars {
        s += ",max_bar_displacement_m,bar_particles,bar_mass_kg";
    }
    s.push('\n');
    for r in rows {
        s += &format!(
            "{:.10e},{},{:.10e},{:.15e},{:.15e},{:.15e},{:.15e}",
            r.time, r.cycle, r.dt, r.mass, r.kinetic_energy, r.internal_energy, r.total_energy
        );
        if with_p {
            let p = r.projectile.unwrap_or_default();
            s += &format!(
                ",{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.6e},{:.10e},{:.6e},{:.10e},{:.10e},{:.10e},{:.10e},{:.12e},{:.12e}",
                p.tip[0],
                p.tip[1],
                p.tip[2],
                p.velocity[0],
                p.velocity[1],
                p.velocity[2],
                p.deceleration,
                p.deceleration / G0,
                p.deceleration_filtered,
                p.deceleration_filtered / G0,
                p.depth,
                p.force[0],
                p.force[1],
                p.force[2],
                p.kinetic_energy,
                p.total_momentum
            );
        }
        if with_bars {
            let b = r.bars.unwrap_or_default();
            s += &format!(",{:.10e},{},{:.17e}", b.max_displacement, b.particles, b.mass);
        }
        s.push('\n');
    }
    s
}

/// A written field file, for the XDMF series.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputRecord {
    /// Simulated time, s.
    pub time: f64,
    /// Cycle.
    pub cycle: u64,
    /// File name relative to the output directory.
    pub file: String,
    /// Rebar particles written in it (`/particles`; 0: none).
    pub particles: u64,
}

/// XDMF (v3) temporal collection over structured rectilinear grids (`3DRectMesh` with
/// `VXVYVZ` node coordinates), cell-centred attributes, relative paths.
pub fn xdmf(records: &[OutputRecord], cells: [usize; 3], fields: &[String]) -> String {
    let [nx, ny, nz] = cells;
    let mut s = String::from(
        "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n  <Domain>\n    <Grid Name=\"cel3d\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for r in records {
        s += &format!(
            "      <Grid Name=\"cycle_{}\" GridType=\"Uniform\">\n        <Time Value=\"{:.10e}\"/>\n",
            r.cycle, r.time
        );
        s += &format!(
            "        <Topology TopologyType=\"3DRectMesh\" Dimensions=\"{} {} {}\"/>\n",
            nz + 1,
            ny + 1,
            nx + 1
        );
        s += "        <Geometry GeometryType=\"VXVYVZ\">\n";
        for (axis, n) in [("x", nx), ("y", ny), ("z", nz)] {
            s += &format!(
                "          <DataItem Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/mesh/{axis}_nodes</DataItem>\n",
                n + 1,
                r.file
            );
        }
        s += "        </Geometry>\n";
        for f in fields {
            s += &format!(
                "        <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n          <DataItem Dimensions=\"{nz} {ny} {nx}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/cells/{f}</DataItem>\n        </Attribute>\n",
                f.replace('/', "_"),
                r.file
            );
        }
        s += "      </Grid>\n";
    }
    s += "    </Grid>\n";
    // the rebar particles: a second temporal series of polyvertex grids (ParaView shows it as
    // a second block, the bars bending)
    if records.iter().any(|r| r.particles > 0) {
        s += "    <Grid Name=\"rebar\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for r in records.iter().filter(|r| r.particles > 0) {
            let n = r.particles;
            s += &format!(
                "      <Grid Name=\"rebar_{}\" GridType=\"Uniform\">\n        <Time Value=\"{:.10e}\"/>\n        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\"/>\n        <Geometry GeometryType=\"XYZ\">\n          <DataItem Dimensions=\"{n} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/particles/xyz</DataItem>\n        </Geometry>\n",
                r.cycle, r.time, r.file
            );
            for q in crate::rebar::QUANTITIES {
                s += &format!(
                    "        <Attribute Name=\"{q}\" AttributeType=\"Scalar\" Center=\"Node\">\n          <DataItem Dimensions=\"{n}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/particles/{q}</DataItem>\n        </Attribute>\n",
                    r.file
                );
            }
            s += "      </Grid>\n";
        }
        s += "    </Grid>\n";
    }
    s += "  </Domain>\n</Xdmf>\n";
    s
}

/// Name of the field file of a cycle.
pub fn field_file_name(cycle: u64) -> String {
    format!("fields_{cycle:06}.h5")
}
