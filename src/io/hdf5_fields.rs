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

/// A field file being written, one dataset at a time, so the caller holds one field in memory
/// at a time. It is written under a temporary name and appears under its own name only on
/// [`FieldFile::finish`]; dropped unfinished, the temporary file is removed.
#[cfg_attr(not(feature = "hdf5"), allow(dead_code))]
pub struct FieldFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    cells: [usize; 3],
    #[cfg(feature = "hdf5")]
    file: Option<(hdf5::File, hdf5::Group)>,
}

#[cfg(feature = "hdf5")]
impl FieldFile {
    /// Creates the file with the mesh (`nodes`, m) and the root attributes `time` (s), `cycle`.
    pub fn create(path: &Path, time: f64, cycle: u64, nodes: [&[f64]; 3], cells: [usize; 3]) -> Result<FieldFile> {
        let tmp = super::tmp_name(path);
        let mut ff = FieldFile { path: path.to_owned(), tmp, cells, file: None };
        let io = |e: hdf5::Error| CelError::io(path, e);
        let f = hdf5::File::create(&ff.tmp).map_err(io)?;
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
        ff.file = Some((f, group));
        Ok(ff)
    }

    fn io(&self) -> impl Fn(hdf5::Error) -> CelError + '_ {
        |e| CelError::io(&self.path, e)
    }

    /// Writes cell field `fld` (shape (nz, ny, nx), x fastest; a '/' in the name makes groups).
    pub fn add_cells(&mut self, fld: &NamedField) -> Result<()> {
        let io = self.io();
        let (_, group) = self.file.as_ref().expect("created");
        let (parent, leaf) = match fld.name.rsplit_once('/') {
            Some((p, l)) => (Some(p), l),
            None => (None, fld.name),
        };
        let g = match parent {
            Some(p) => match group.group(p) {
                Ok(g) => g,
                Err(_) => group.create_group(p).map_err(&io)?,
            },
            None => group.clone(),
        };
        let c = self.cells;
        let ds = g.new_dataset::<f64>().shape((c[2], c[1], c[0])).create(leaf).map_err(&io)?;
        ds.write_raw(fld.values).map_err(&io)
    }

    /// Writes the particles' quantities under `/particles`, and `/particles/xyz` (n x 3) when
    /// `x`, `y` and `z` are among them.
    pub fn add_particles(&mut self, particles: &[NamedField]) -> Result<()> {
        if particles.is_empty() {
            return Ok(());
        }
        let io = self.io();
        let (f, _) = self.file.as_ref().expect("created");
        let g = f.create_group("particles").map_err(&io)?;
        for q in particles {
            g.new_dataset::<f64>()
                .shape(q.values.len())
                .create(q.name)
                .map_err(&io)?
                .write_raw(q.values)
                .map_err(&io)?;
        }
        let find = |n: &str| particles.iter().find(|q| q.name == n).map(|q| q.values);
        if let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) {
            let xyz: Vec<f64> = (0..x.len()).flat_map(|i| [x[i], y[i], z[i]]).collect();
            g.new_dataset::<f64>().shape((x.len(), 3)).create("xyz").map_err(&io)?.write_raw(&xyz).map_err(&io)?;
        }
        Ok(())
    }

    /// Flushes and closes the file and gives it its own name.
    pub fn finish(mut self) -> Result<()> {
        if let Some((f, group)) = self.file.take() {
            f.flush().map_err(|e| CelError::io(&self.path, e))?;
            drop(group);
            drop(f);
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| CelError::io(&self.path, e))?;
        self.tmp = std::path::PathBuf::new();
        Ok(())
    }
}

/// Without the hdf5 feature: every call reports that the build lacks HDF5.
#[cfg(not(feature = "hdf5"))]
impl FieldFile {
    /// Reports that the build lacks HDF5.
    pub fn create(path: &Path, _time: f64, _cycle: u64, _nodes: [&[f64]; 3], _cells: [usize; 3]) -> Result<FieldFile> {
        Err(CelError::new(
            crate::error::Status::ErrNotBuilt,
            format!("{}: cel3d was built without the 'hdf5' feature", path.display()),
        ))
    }
    /// Unreachable: `create` fails.
    pub fn add_cells(&mut self, _fld: &NamedField) -> Result<()> {
        unreachable!("FieldFile::create fails without hdf5")
    }
    /// Unreachable: `create` fails.
    pub fn add_particles(&mut self, _particles: &[NamedField]) -> Result<()> {
        unreachable!("FieldFile::create fails without hdf5")
    }
    /// Unreachable: `create` fails.
    pub fn finish(self) -> Result<()> {
        unreachable!("FieldFile::create fails without hdf5")
    }
}

impl Drop for FieldFile {
    fn drop(&mut self) {
        #[cfg(feature = "hdf5")]
        drop(self.file.take());
        if !self.tmp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
