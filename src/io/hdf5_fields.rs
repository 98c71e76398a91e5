//! HDF5 field file: `/mesh/{x,y,z}_nodes` (m), `/cells/<name>` of shape (nz, ny, nx), x fastest,
//! root attributes `time` (s) and `cycle`; with rebar, `/particles/<quantity>` (one value per
//! particle) and `/particles/xyz` (n x 3 centres, m). System libhdf5 through the `hdf5-metno` crate.

use std::path::Path;

use crate::error::{CelError, Result};

/// A cell field to write: name (may contain '/', giving groups) and values, x fastest.
pub struct NamedField<'a> {
    /// Dataset path under `/cells`.
    pub name: &'a str,
    /// Values.
    pub values: &'a [f64],
}

/// Writes one field file atomically.
#[cfg(feature = "hdf5")]
pub fn write(
    path: &Path,
    time: f64,
    cycle: u64,
    nodes: [&[f64]; 3],
    cells: [usize; 3],
    fields: &[NamedField],
    particles: &[NamedField],
) -> Result<()> {
    let tmp = super::tmp_name(path);
    let io = |e: hdf5::Error| CelError::io(path, e);
    {
        let f = hdf5::File::create(&tmp).map_err(io)?;
        f.new_attr::<f64>().create("time").map_err(io)?.write_scalar(&time).map_err(io)?;
        f.new_attr::<u64>().create("cycle").map_err(io)?.write_scalar(&cycle).map_err(io)?;
        let mesh = f.create_group("mesh").map_err(io)?;
        for (axis, x) in ["x", "y", "z"].iter().zip(nodes) {
            mesh.new_dataset::<f64>()
                .shape(x.len())
                .create(format!("{axis}_nodes").as_str())
                .map_err(io)?
                .write_raw(x)
                .map_err(io)?;
        }
        let group = f.create_group("cells").map_err(io)?;
        for fld in fields {
            let (parent, leaf) = match fld.name.rsplit_once('/') {
                Some((p, l)) => (Some(p), l),
                None => (None, fld.name),
            };
            let g = match parent {
                Some(p) => match group.group(p) {
                    Ok(g) => g,
                    Err(_) => group.create_group(p).map_err(io)?,
                },
                None => group.clone(),
            };
            let ds = g.new_dataset::<f64>().shape((cells[2], cells[1], cells[0])).create(leaf).map_err(io)?;
            ds.write_raw(fld.values).map_err(io)?;
        }
        if !particles.is_empty() {
            let g = f.create_group("particles").map_err(io)?;
            for q in particles {
                g.new_dataset::<f64>()
                    .shape(q.values.len())
                    .create(q.name)
                    .map_err(io)?
                    .write_raw(q.values)
                    .map_err(io)?;
            }
            let find = |n: &str| particles.iter().find(|q| q.name == n).map(|q| q.values);
            if let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) {
                let xyz: Vec<f64> = (0..x.len()).flat_map(|i| [x[i], y[i], z[i]]).collect();
                g.new_dataset::<f64>().shape((x.len(), 3)).create("xyz").map_err(io)?.write_raw(&xyz).map_err(io)?;
            }
        }
        f.flush().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(|e| CelError::io(path, e))
}

/// Without the hdf5 feature: reports that the build lacks HDF5.
#[cfg(not(feature = "hdf5"))]
pub fn write(
    path: &Path,
    _time: f64,
    _cycle: u64,
    _nodes: [&[f64]; 3],
    _cells: [usize; 3],
    _fields: &[NamedField],
    _particles: &[NamedField],
) -> Result<()> {
    Err(CelError::new(
        crate::error::Status::ErrNotBuilt,
        format!("{}: cel3d was built without the 'hdf5' feature", path.display()),
    ))
}
