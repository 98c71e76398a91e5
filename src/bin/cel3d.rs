//! `cel3d` runner: `cel3d run SCENE.toml [--out DIR] [--threads N]`, and the HJC
//! material-point driver `cel3d material-point --material hjc-48mpa --path hydrostatic ...`,
//! and the cavity-expansion reference `cel3d cavity-expansion --material hjc-23mpa`.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use cel3d::error::CelError;
use cel3d::scene;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cel3d", version, about = "3D coupled Eulerian-Lagrangian hydrocode (SI units)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scene file; writes fields_<cycle>.h5, fields.xmf, history.csv, summary.json.
    Run {
        /// Scene file (TOML, docs/SCENES.md).
        scene: PathBuf,
        /// Output directory (overrides the scene's output.dir).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads (overrides the scene; default CEL_NUM_THREADS or all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar or progress lines.
        #[arg(long)]
        quiet: bool,
        /// Reference cell size, m: rescales the scene's grid (needs grid.cell in the scene).
        #[arg(long)]
        cell: Option<f64>,
        /// Write a checkpoint (checkpoint_<cycle>.cel3d in the output directory) every N
        /// cycles, keeping the newest two.
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Continue the scene's run from a checkpoint (the scene gives the run control; the
        /// checkpoint must come from the same grid and materials), on any rank count: a
        /// multi-rank checkpoint is named without its `.rank<r>of<n>` suffix.
        #[arg(long, value_name = "FILE")]
        restart: Option<PathBuf>,
        /// Boxes per axis of the MPI decomposition, e.g. 2x1x1 (default: the factorisation of
        /// the rank count with the least internal face area). Only under `mpirun`.
        #[arg(long, value_name = "PXxPYxPZ")]
        decomposition: Option<String>,
    },
    /// Check a checkpoint file (framing, checksum, state) and print what it holds.
    CheckpointInfo {
        /// Checkpoint file.
        file: PathBuf,
    },
    /// Drive one HJC material point along a strain path (docs/MATERIALS.md); writes CSV with
    /// strain, mu, mu_max, pressure, stresses, von Mises, flow stress, damage, plastic strains.
    MaterialPoint {
        /// Preset (hjc-23mpa, hjc-48mpa).
        #[arg(long)]
        material: String,
        /// hydrostatic | uniaxial-strain | load-unload | triaxial.
        #[arg(long)]
        path: String,
        /// Confining pressure for triaxial, Pa.
        #[arg(long)]
        confinement: Option<f64>,
        /// Peak volumetric strain mu (hydrostatic, uniaxial-strain, load-unload) or axial strain
        /// after confinement (triaxial).
        #[arg(long)]
        to: f64,
        /// Steps per leg.
        #[arg(long, default_value_t = 100)]
        steps: usize,
        /// Strain rate, 1/s.
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Benchmark: fixed cases (gas = the CloverLeaf problem at 128^3, solid = Taylor bar,
    /// concrete = Forrestal at 16 mm, void) timed for fixed cycles, with this machine's triad
    /// bandwidth measured in the same run; JSON out (docs/PERFORMANCE.md).
    Bench {
        /// Shrink every case to seconds (checks that the command works; no meaningful timing).
        #[arg(long)]
        quick: bool,
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output JSON file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Spherical cavity expansion in an HJC preset (docs/MATERIALS.md): the wall stress at each
    /// speed and the fitted static resistance R (sigma = R + B rho V^2), against Forrestal's
    /// S fc (S = 82.6 fc^-0.544); with --projectile, the Forrestal-equation depths it implies.
    CavityExpansion {
        /// Preset (hjc-23mpa, hjc-48mpa).
        #[arg(long)]
        material: String,
        /// Cavity wall speeds, m/s.
        #[arg(long, value_delimiter = ',', default_value = "25,50,100,200")]
        speeds: Vec<f64>,
        /// Zones per initial radius next to the wall.
        #[arg(long, default_value_t = 20)]
        zones: usize,
        /// Damage of the medium before the expansion (0 virgin, 1 comminuted).
        #[arg(long, default_value_t = 0.0)]
        damage: f64,
        /// HJC parameters to change, NAME=VALUE in SI units with the names of a scene's
        /// `[materials.hjc]` table (e.g. `fc=20e6,smax=1000`); every other one keeps the preset's.
        #[arg(long, value_delimiter = ',')]
        set: Vec<String>,
        /// Rigid ogive for the implied depths: mass (kg), diameter (m), CRH.
        #[arg(long, value_delimiter = ',')]
        projectile: Option<Vec<f64>>,
        /// Striking velocities for the implied depths, m/s.
        #[arg(long, value_delimiter = ',', default_value = "139.3,200,250,283.7,336.6,378.6")]
        velocities: Vec<f64>,
    },
}

/// The runner's `log` sink: the library's warnings on stderr (its errors come back as the
/// commands' results, printed once by `main`).
struct Warnings;

impl log::Log for Warnings {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() == log::Level::Warn
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            eprintln!("cel3d: warning: {}", r.args());
        }
    }
    fn flush(&self) {}
}

static WARNINGS: Warnings = Warnings;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if log::set_logger(&WARNINGS).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
    let result = match cli.cmd {
        Cmd::Run { scene, out, threads, quiet, cell, checkpoint_every, restart, decomposition } => {
            // Under the `mpi` feature the runner is the host: it initialises MPI (serialized
            // threading: the library calls MPI from its pool's driver thread) and finalises it
            // when `universe` drops, after the simulation is gone.
            #[cfg(feature = "mpi")]
            let universe = mpi::initialize_with_threading(mpi::Threading::Serialized).map(|(u, _)| u);
            #[cfg(feature = "mpi")]
            let comm = match &universe {
                Some(u) => {
                    use mpi::raw::AsRaw;
                    use mpi::topology::Communicator;
                    // SAFETY: the world communicator of the MPI just initialised.
                    unsafe { cel3d::comm::Comm::duplicate(u.world().as_raw()) }.map(|c| (c, u.world().size() as usize))
                }
                None => Err(CelError::new(cel3d::error::Status::ErrMpi, "MPI could not be initialised")),
            };
            #[cfg(not(feature = "mpi"))]
            let comm: Result<(cel3d::comm::Comm, usize), CelError> = Ok((cel3d::comm::Comm::serial(), 1));
            let r = comm.and_then(|(comm, _)| {
                run(RunArgs { path: scene, out, threads, quiet, cell, checkpoint_every, restart, decomposition, comm })
            });
            #[cfg(feature = "mpi")]
            drop(universe);
            r
        }
        Cmd::Bench { quick, threads, out } => bench(quick, threads, &out),
        Cmd::CheckpointInfo { file } => checkpoint_info(&file),
        Cmd::CavityExpansion { material, speeds, zones, damage, set, projectile, velocities } => {
            cavity_expansion(&material, &speeds, zones, damage, &set, projectile, &velocities)
        }
        Cmd::MaterialPoint { material, path, confinement, to, steps, rate, out } => {
            material_point(&material, &path, confinement, to, steps, rate, &out)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cel3d: error: {e}");
            ExitCode::from(2)
        }
    }
}

fn bench(quick: bool, threads: Option<usize>, out: &std::path::Path) -> Result<(), CelError> {
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        return Err(CelError::arg("threads", "must be at least 1"));
    }
    let report = cel3d::bench::run(quick, threads, |name| eprintln!("bench: {name} ..."))?;
    println!(
        "triad bandwidth {:.2} GB/s ({} threads, {} elements per array)",
        report.triad_bytes_per_second / 1e9,
        report.threads,
        report.triad_elements
    );
    println!(
        "case       cells      steps  wall_s    cell-updates/s  per_thread  B/update  eff_GB/s  of_triad  peak_MiB"
    );
    for c in &report.cases {
        println!(
            "{:<10} {:>9}  {:>5}  {:>7.3}  {:>12.4e}  {:>10.4e}  {:>8}  {:>8.2}  {:>7.1}%  {:>8.0}",
            c.name,
            c.cells,
            c.steps,
            c.wall_seconds,
            c.cell_updates_per_second,
            c.cell_updates_per_second_per_thread,
            c.bytes_per_cell_update,
            c.effective_bandwidth_bytes_per_second / 1e9,
            100.0 * c.fraction_of_triad_bandwidth,
            c.peak_memory_bytes as f64 / (1 << 20) as f64
        );
        let mut shares: Vec<_> = c.kernel_share.iter().filter(|(_, v)| **v > 0.0).collect();
        shares.sort_by(|a, b| b.1.total_cmp(a.1));
        let s: Vec<String> = shares.iter().map(|(k, v)| format!("{k} {:.1}%", 100.0 * *v)).collect();
        println!("          kernels: {}", s.join(", "));
        if c.particles > 0 {
            println!("          particles: {}, {:.4e} particle-updates/s", c.particles, c.particle_updates_per_second);
        }
    }
    let rounds: Vec<String> = report.concrete_to_gas_each.iter().map(|r| format!("{:.1}%", 100.0 * r)).collect();
    println!(
        "concrete / gas per cell-update: {:.1}% (median of the rounds: {}; target >= 35%)",
        100.0 * report.concrete_to_gas,
        rounds.join(", ")
    );
    for s in &report.skipped {
        println!("{:<9} not run: {}", s.name, s.reason);
    }
    let text = serde_json::to_string_pretty(&report).map_err(|e| CelError::arg("out", e.to_string()))?;
    cel3d::io::atomic_write(out, text.as_bytes())?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn checkpoint_info(file: &std::path::Path) -> Result<(), CelError> {
    let sim = cel3d::checkpoint::read(file, 1, 0)?;
    let s = sim.running("checkpoint-info")?;
    let c = sim.cells()?;
    println!(
        "{}: cel3d checkpoint format {} | cycle {} | t = {:.9e} s | dt {:.6e} s | {}x{}x{} cells | materials: {} | projectile: {} | {} history rows, {} field files",
        file.display(),
        cel3d::checkpoint::FORMAT_VERSION,
        s.cycle,
        s.time,
        s.dt_last,
        c[0],
        c[1],
        c[2],
        sim.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", "),
        s.projectile.as_ref().map_or("none".to_string(), |p| format!("{:?}", p.flight.status)),
        sim.history.len(),
        sim.outputs.len()
    );
    Ok(())
}

fn cavity_expansion(
    material: &str,
    speeds: &[f64],
    zones: usize,
    damage: f64,
    set: &[String],
    projectile: Option<Vec<f64>>,
    velocities: &[f64],
) -> Result<(), CelError> {
    use cel3d::cavity::{Options, expand, fit, forrestal_depth, forrestal_s};
    use cel3d::hjc::{Hjc, HjcParams, PARAMETER_NAMES};
    let m = cel3d::presets::material(material, "target")?;
    let cel3d::materials::Model::Hjc(mut h) = m.model else {
        return Err(CelError::arg("material", format!("'{material}' is not an HJC material")));
    };
    if !set.is_empty() {
        // the preset with the named parameters changed, validated as a scene's would be
        let mut values = h.p.as_array();
        for pair in set {
            let bad = || {
                CelError::arg("set", format!("'{pair}': give NAME=VALUE, NAME one of {}", PARAMETER_NAMES.join(", ")))
            };
            let (name, value) = pair.split_once('=').ok_or_else(bad)?;
            let i = PARAMETER_NAMES.iter().position(|n| *n == name.trim()).ok_or_else(bad)?;
            values[i] = value.trim().parse::<f64>().map_err(|_| bad())?;
        }
        h = Hjc::new(HjcParams::from_array(values))?;
        println!("# {material} with {}", set.join(", "));
    }
    if speeds.len() < 2 || speeds.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(CelError::arg("speeds", "give at least two positive speeds (m/s)"));
    }
    if zones < 4 {
        return Err(CelError::arg("zones", format!("at least 4 zones per initial radius (got {zones})")));
    }
    if !(0.0..=1.0).contains(&damage) {
        return Err(CelError::arg("damage", format!("must lie in [0, 1] (got {damage})")));
    }
    let opt = Options { zones_per_a0: zones, initial_damage: damage, ..Options::default() };
    let mut runs = Vec::new();
    println!("speed_m_s\twall_stress_Pa\tcomminuted_radius_over_a\tplastic_radius_over_a\tzones\tsteps");
    for &v in speeds {
        let e = expand(h, v, opt);
        println!(
            "{v}\t{:.6e}\t{:.3}\t{:.3}\t{}\t{}",
            e.wall_stress, e.comminuted_ratio, e.plastic_ratio, e.zones, e.steps
        );
        runs.push(e);
    }
    let (r, b) = fit(h.p.density, &runs);
    let s = forrestal_s(h.p.fc);
    println!(
        "R = {:.4e} Pa = {:.3} fc, B = {b:.3} (fit sigma = R + B rho0 V^2); Forrestal: S fc = {:.4e} Pa (S = {s:.3})",
        r,
        r / h.p.fc,
        s * h.p.fc
    );
    if let Some(pj) = projectile {
        let [mass, d, psi] = pj[..] else {
            return Err(CelError::arg("projectile", "give mass (kg), diameter (m) and CRH: --projectile 13,0.0762,3"));
        };
        if !(mass > 0.0 && d > 0.0 && psi >= 0.5) {
            return Err(CelError::arg("projectile", "mass > 0 kg, diameter > 0 m, CRH >= 0.5"));
        }
        println!("V0_m_s\tdepth_with_model_R_m\tdepth_with_Forrestal_S_m");
        for &v in velocities {
            let a = 0.5 * d;
            println!(
                "{v}\t{:.4}\t{:.4}",
                forrestal_depth(mass, a, psi, h.p.density, r, v),
                forrestal_depth(mass, a, psi, h.p.density, s * h.p.fc, v)
            );
        }
    }
    Ok(())
}

fn material_point(
    material: &str,
    path: &str,
    confinement: Option<f64>,
    to: f64,
    steps: usize,
    rate: f64,
    out: &std::path::Path,
) -> Result<(), CelError> {
    use cel3d::material_point::{PathKind, run, write_csv};
    let m = cel3d::presets::material(material, "point")?;
    let cel3d::materials::Model::Hjc(h) = m.model else {
        return Err(CelError::arg("material", format!("'{material}' is not an HJC material")));
    };
    let kind = match (path, confinement) {
        ("hydrostatic", None) => PathKind::Hydrostatic,
        ("uniaxial-strain", None) => PathKind::UniaxialStrain,
        ("load-unload", None) => PathKind::LoadUnload,
        ("triaxial", Some(c)) => PathKind::Triaxial { confinement: c },
        ("triaxial", None) => return Err(CelError::arg("confinement", "triaxial needs --confinement P (Pa)")),
        (_, Some(_)) if ["hydrostatic", "uniaxial-strain", "load-unload"].contains(&path) => {
            return Err(CelError::arg("confinement", "only the triaxial path takes a confinement"));
        }
        (other, _) => {
            return Err(CelError::arg(
                "path",
                format!("unknown path '{other}' (known: hydrostatic, uniaxial-strain, load-unload, triaxial)"),
            ));
        }
    };
    let rows = run(h, kind, to, steps, rate)?;
    println!("{}", cel3d::material_point::HEADER.replace(',', "\t"));
    let show = (rows.len() / 20).max(1);
    for r in rows.iter().filter(|r| r.step % show == 0 || r.step + 1 == rows.len()) {
        println!(
            "{:5}  strain_x {:+.4e}  mu {:+.4e}  P {:+.4e} Pa  sigma_vm {:.4e} Pa  D {:.4}  mu_max {:.4e}  eps_p {:.4e}",
            r.step, r.strain_x, r.mu, r.pressure, r.von_mises, r.damage, r.mu_max, r.plastic_strain
        );
    }
    write_csv(&rows, out)?;
    eprintln!("wrote {} rows to {}", rows.len(), out.display());
    Ok(())
}

/// Options of `cel3d run`.
struct RunArgs {
    path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
    quiet: bool,
    cell: Option<f64>,
    checkpoint_every: Option<u64>,
    restart: Option<PathBuf>,
    decomposition: Option<String>,
    comm: cel3d::comm::Comm,
}

/// Parses `PXxPYxPZ`.
fn parse_decomposition(s: &str) -> Result<[usize; 3], CelError> {
    let v: Vec<usize> = s.split('x').map(|p| p.trim().parse::<usize>()).collect::<Result<_, _>>().map_err(|_| {
        CelError::arg("decomposition", format!("expected boxes per axis as PXxPYxPZ (e.g. 2x1x1), got '{s}'"))
    })?;
    match v[..] {
        [a, b, c] if a > 0 && b > 0 && c > 0 => Ok([a, b, c]),
        _ => Err(CelError::arg("decomposition", format!("expected three positive counts PXxPYxPZ, got '{s}'"))),
    }
}

/// Replaces the scene's freshly described simulation by the checkpointed one, after checking
/// that both describe the same grid and materials.
fn restart_from(
    file: &std::path::Path,
    scene_sim: &cel3d::sim::Simulation,
) -> Result<cel3d::sim::Simulation, CelError> {
    // under MPI each rank reads its own file of the checkpoint (FILE.rank<r>of<n>); written on
    // another rank count or decomposition (--decomposition), it is redistributed
    let sim = cel3d::checkpoint::read_on_boxes(
        file,
        scene_sim.threads,
        scene_sim.memory_limit,
        scene_sim.comm.clone(),
        scene_sim.decomposition,
    )?;
    let names = |s: &cel3d::sim::Simulation| s.materials.iter().map(|m| m.name.clone()).collect::<Vec<_>>();
    if sim.cells()? != scene_sim.cells()? || names(&sim) != names(scene_sim) || sim.axes != scene_sim.axes {
        return Err(CelError::arg(
            "restart",
            format!(
                "{} was written for another grid or material set ({:?} cells, materials {:?}) than the scene ({:?}, {:?})",
                file.display(),
                sim.cells()?,
                names(&sim),
                scene_sim.cells()?,
                names(scene_sim)
            ),
        ));
    }
    Ok(sim)
}

fn run(args: RunArgs) -> Result<(), CelError> {
    let RunArgs { path, out, threads, quiet, cell, checkpoint_every, restart, decomposition, comm } = args;
    if checkpoint_every == Some(0) {
        return Err(CelError::arg("checkpoint-every", "must be at least 1 cycle"));
    }
    let (mut sim, spec) = scene::load_scaled(&path, cell)?;
    if let Some(t) = threads {
        sim.threads = t;
    }
    let ranks = comm.size();
    // rank 0 speaks for the run; the others only report their own errors
    let root = comm.is_root();
    let quiet = quiet || !root;
    sim.set_communicator(comm)?;
    if let Some(d) = &decomposition {
        sim.decomposition = Some(parse_decomposition(d)?);
    }

    let dir = out.unwrap_or(spec.output_dir.clone());
    let cells = sim.cells()?;
    let ncell: usize = cells.iter().product();
    let mem = ncell as f64 * cel3d::fields::bytes_per_cell(&sim.materials) as f64 / (1 << 20) as f64;
    if root {
        eprintln!(
            "cel3d {} | scene {} ({}) | {}x{}x{} = {} cells | materials: {} | threads {} | ranks {ranks} | fields ~{:.0} MiB | output {}",
            cel3d::VERSION,
            path.display(),
            spec.title,
            cells[0],
            cells[1],
            cells[2],
            ncell,
            sim.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", "),
            cel3d::sim::resolve_threads(sim.threads),
            mem,
            dir.display()
        );
    }
    if root && dir.is_dir() {
        let n = cel3d::io::remove_stale_temporaries(&dir);
        if n > 0 {
            eprintln!("removed {n} temporary file(s) left in {} by an interrupted run", dir.display());
        }
    }
    match &restart {
        Some(file) => {
            sim = restart_from(file, &sim)?;
            let s = sim.running("run")?;
            if root {
                eprintln!("restarted from {} at cycle {} (t = {:.6e} s)", file.display(), s.cycle, s.time);
            }
        }
        None => sim.initialize()?,
    }
    let bar = if !quiet && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% t={msg} eta {eta}")
                .unwrap_or(indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let wall = Instant::now();
    let mut last_line = Instant::now();
    let mut next_out = spec.every_time.unwrap_or(f64::INFINITY);
    {
        // the output times already passed (a restart), by the same additions as the first run
        let t = sim.running("run")?.time;
        while t >= next_out * (1.0 - 1e-12) {
            next_out += spec.every_time.unwrap();
        }
    }
    loop {
        let (t, cycle) = {
            let s = sim.running("run")?;
            (s.time, s.cycle)
        };
        if t >= spec.end_time * (1.0 - 1e-12) || spec.max_cycles.is_some_and(|m| cycle >= m) {
            break;
        }
        let s = sim.running("run")?;
        if let Some(pc) = &s.projectile
            && pc.flight.status != cel3d::projectile::Status::Flying
        {
            eprintln!("projectile {:?} at t = {:.6e} s: run complete", pc.flight.status, t);
            break;
        }
        let target = spec.end_time.min(next_out);
        sim.step(target - t)?;
        let s = sim.running("run")?;
        let (t, cycle, dt) = (s.time, s.cycle, s.dt_last);
        if let Some(b) = &bar {
            b.set_position((1000.0 * t / spec.end_time) as u64);
            b.set_message(format!("{t:.4e} s cycle {cycle} dt {dt:.3e}"));
        } else if !quiet && last_line.elapsed().as_secs_f64() > 2.0 {
            let frac = t / spec.end_time;
            let el = wall.elapsed().as_secs_f64();
            eprintln!(
                "cycle {cycle:>7}  t = {t:.5e} s  dt = {dt:.3e} s  {:5.1}%  eta {:.0} s",
                100.0 * frac,
                el / frac.max(1e-12) - el
            );
            // the cell that sets the next step (prepare leaves the state as it is); serial runs
            // only, since only rank 0 prints and prepare is collective
            if s.edges.comm.size() == 1 {
                sim.stable_dt()?;
                if let Some(r) = sim.running("run")?.dt_limit_report() {
                    eprintln!("    step limit: {r}");
                }
            }
            last_line = Instant::now();
        }
        let due_time = t >= next_out * (1.0 - 1e-12);
        let due_cycle = spec.every_cycles.is_some_and(|n| cycle % n == 0);
        if due_time || due_cycle {
            sim.write_output(&dir)?;
            if due_time {
                next_out += spec.every_time.unwrap();
            }
        }
        if checkpoint_every.is_some_and(|n| cycle % n == 0) {
            cel3d::checkpoint::write_periodic(&sim, &dir, 2)?;
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    sim.write_output(&dir)?;
    let s = sim.running("run")?;
    let pool = sim.pool.as_ref().unwrap();
    let t = pool.install(|| s.totals());
    let absorbed = s.energy_absorbed_total();
    let (mass_in, momentum_in, energy_in) = s.crossing_total();
    if !root {
        return Ok(());
    }
    let rel = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { a - b };
    eprintln!(
        "done: t = {:.6e} s, {} cycles, {:.2} s wall, {:.3e} cell-updates/s | mass error {:.2e} | energy error {:.2e} | output in {}",
        s.time,
        s.cycle,
        sim.wall_seconds,
        ncell as f64 * s.cycle as f64 / sim.wall_seconds.max(1e-12),
        rel(t.mass - mass_in, s.initial.mass),
        rel(t.total_energy() + absorbed - energy_in, s.initial.total_energy()),
        dir.display()
    );
    if let Some(pc) = &s.projectile {
        let f = &pc.flight;
        let (m0, m1) = (s.initial.total_momentum(), t.total_momentum());
        let p0 = pc.share * pc.body.geometry.mass * cel3d::projectile::dot(pc.body.initial.velocity, f.dir);
        let change = cel3d::projectile::dot([m1[0] - m0[0], m1[1] - m0[1], m1[2] - m0[2]], f.dir);
        eprintln!(
            "projectile: {:?} | depth of penetration {:.4} m | velocity {:.2} m/s | residual {:.2} m/s | stop/exit {:.4e} s | total momentum along the flight changed by {:.2e} of the projectile's initial, {:.2e} with what crossed the open faces taken off",
            f.status,
            f.depth_max,
            cel3d::projectile::dot(pc.body.state.velocity, f.dir),
            f.residual_velocity,
            f.stop_time,
            change / p0,
            (change - cel3d::projectile::dot(momentum_in, f.dir)) / p0,
        );
    }
    if ranks > 1 {
        let b = sim.comm.halo_bytes() as f64;
        eprintln!(
            "halo exchange: {:.1} MB sent by rank 0 ({:.1} kB per cycle), boxes {}x{}x{}",
            b / 1e6,
            b / 1e3 / (s.cycle.max(1) as f64),
            s.decomposition.dims[0],
            s.decomposition.dims[1],
            s.decomposition.dims[2]
        );
    }
    let total: f64 = s.timers.iter().sum();
    for (k, v) in cel3d::driver::KERNELS.iter().zip(s.timers) {
        eprintln!("  {k:<12} {v:8.3} s  {:5.1}%", 100.0 * v / total.max(1e-12));
    }
    Ok(())
}
