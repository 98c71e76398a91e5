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
}

/// `history.csv` text.
pub fn history_csv(rows: &[HistoryRow]) -> String {
    let mut s = String::from("time_s,cycle,dt_s,mass_kg,kinetic_energy_J,internal_energy_J,total_energy_J\n");
    for r in rows {
        s += &format!(
            "{:.10e},{},{:.10e},{:.15e},{:.15e},{:.15e},{:.15e}\n",
            r.time,
            r.cycle,
            r.dt,
            r.mass,
            r.kinetic_energy,
            r.internal_energy,
            r.kinetic_energy + r.internal_energy
        );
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
    s += "    </Grid>\n  </Domain>\n</Xdmf>\n";
    s
}

/// Name of the field file of a cycle.
pub fn field_file_name(cycle: u64) -> String {
    format!("fields_{cycle:06}.h5")
}
