//! Running a scene: the time loop, outputs (VTK, PNG frames, GIF preview, `diagnostics.csv`,
//! `probes.csv`, `wall_forces.csv`, `summary.json`), the progress bar, and the stop on a blow-up (outputs so far are kept).

use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use integrals::Kernel;

use crate::boundary::BoundaryMesh;
use crate::martin_moyce;
use crate::output::{self, Diagnostics, Field};
use crate::probes;
use crate::render::{Frame, Preview};
use crate::scene::{KernelChoice, Scene};
use crate::solver::{BlowUp, Sim};
use crate::validate;

/// What to write and show.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Show a progress bar on the terminal.
    pub progress: bool,
    /// Write VTK files.
    pub vtk: bool,
    /// Write PNG frames and the GIF preview.
    pub frames: bool,
    /// Frame width in pixels.
    pub frame_width: usize,
    /// Points (on a wall) where the boundary pressure, the MLS extrapolation of the fluid
    /// pressures the walls use, is averaged over `t ≥ statistics_from` into
    /// [`FinalState::probe_pressure`].
    pub probes: Vec<crate::geometry::P2>,
}

impl RunOptions {
    /// Everything on, into `out_dir`.
    pub fn new(out_dir: impl Into<PathBuf>) -> RunOptions {
        RunOptions {
            out_dir: out_dir.into(),
            progress: true,
            vtk: true,
            frames: true,
            frame_width: 800,
            probes: Vec::new(),
        }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// `"ok"`, or why the run stopped early.
    pub status: String,
    /// Kernel name.
    pub kernel: String,
    /// Boundary pressure model.
    pub boundary_model: String,
    /// Particle spacing (m).
    pub spacing: f64,
    /// Support radius (m).
    pub h: f64,
    /// Boundary triangles.
    pub triangles: usize,
    /// Fluid particles.
    pub particles: usize,
    /// Time steps taken.
    pub steps: usize,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall-clock time of the whole run, outputs included (s).
    pub wall_time_s: f64,
    /// `particles · steps / wall_time_s`.
    pub particle_steps_per_s: f64,
    /// Time statistics are taken from (s).
    pub statistics_from: f64,
    /// Largest `max(ρ − ρ₀, 0)/ρ₀` of any particle at any step with `t ≥ statistics_from`.
    pub max_density_error: f64,
    /// Time average over the steps with `t ≥ statistics_from` of the mean of `max(ρ − ρ₀, 0)/ρ₀`.
    pub mean_density_error: f64,
    /// Particle-steps in which a particle was inside a boundary triangle.
    pub penetrations: usize,
    /// Particle-steps in which the contact condition (no closer than Δx/4 to a wall within a
    /// step) slowed a particle down.
    pub contact_corrections: usize,
    /// How often a diverging pressure solve restarted with half the relaxation (0 when the
    /// scene's `solver.relaxation` suits its support; see `docs/validation.md`).
    #[serde(default)]
    pub relaxation_cuts: usize,
    /// Seconds in the density solver, the rebuild (neighbours, boundary integrals, MLS), the
    /// divergence solver, and the contact condition and position update.
    pub solver_time_s: [f64; 4],
    /// Seconds of the rebuild in: sorting, boundary integrals, fluid neighbours, MLS weights.
    pub rebuild_time_s: [f64; 4],
    /// Average density-solver iterations per step.
    pub mean_density_iterations: f64,
    /// Average divergence-solver iterations per step.
    pub mean_divergence_iterations: f64,
    /// Steps in which a solver stopped at its iteration cap.
    pub iteration_cap_hits: usize,
    /// Average number of particle-triangle pairs within `h` per step (each one boundary
    /// integral; zero for `mirror`, which keeps only the sums).
    pub mean_boundary_contacts: f64,
    /// Average number of particles with a wall within `h` per step.
    pub mean_wall_particles: f64,
    /// Dam breaks: `[T, Z]` at every output, `T = t √(2g/a)`, `Z = front / a`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<Vec<[f64; 2]>>,
    /// Dam breaks: mean relative deviation of `Z` from Martin & Moyce for `T ≤ 3.5`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front_deviation: Option<f64>,
}

/// Why a run failed.
#[derive(Debug)]
pub enum RunError {
    /// An output could not be written.
    Io(PathBuf, std::io::Error),
    /// The simulation blew up; the outputs up to then (and `summary.json`) were written.
    BlowUp(BlowUp, Box<Summary>),
    /// The scene's kernel (named) has no support (the Gaussian); scene files cannot name one,
    /// a `Scene` built in code can.
    Kernel(String),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Io(p, e) => write!(f, "cannot write {}: {e}", p.display()),
            RunError::BlowUp(b, _) => write!(f, "{b} (outputs so far are kept)"),
            RunError::Kernel(k) => f.write_str(&crate::scene::not_compact(k)),
        }
    }
}

impl std::error::Error for RunError {}

fn io<T>(path: &Path, r: std::io::Result<T>) -> Result<T, RunError> {
    r.map_err(|e| RunError::Io(path.to_path_buf(), e))
}

/// Runs a scene with its kernel (the one dispatch from a kernel name to a type).
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    run_full(scene, opts).map(|(s, _)| s)
}

/// The particles at the end of a run (for validation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FinalState {
    /// Positions.
    pub x: Vec<crate::geometry::P2>,
    /// Velocities.
    pub v: Vec<crate::geometry::V2>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Pressures.
    pub pressure: Vec<f64>,
    /// Masses.
    pub mass: Vec<f64>,
    /// Distance to the closest wall point (∞ without a wall within `h`).
    pub wall_dist: Vec<f64>,
    /// Pressure of each particle averaged over the steps with `t ≥ statistics_from`.
    pub mean_pressure: Vec<f64>,
    /// The MLS boundary pressure at each of [`RunOptions::probes`], averaged over the steps
    /// with `t ≥ statistics_from`.
    pub probe_pressure: Vec<f64>,
}

/// [`run`], also returning the final particle state.
pub fn run_full(scene: &Scene, opts: &RunOptions) -> Result<(Summary, FinalState), RunError> {
    match scene.kernel {
        KernelChoice::Compact(k) => integrals::with_builtin!(k, K => run_with::<K>(scene, opts)),
        KernelChoice::Gaussian(g) => Err(RunError::Kernel(g.name())),
    }
}

struct Writer<'a> {
    scene: &'a Scene,
    opts: &'a RunOptions,
    csv: fs::File,
    pvd: Vec<(f64, String)>,
    preview: Option<Preview>,
    frame_no: usize,
    tris: Vec<[crate::geometry::P2; 3]>,
    colour_scale: f64,
    /// `probes.csv`, when the scene has `[[probes]]`.
    probes: Option<std::io::BufWriter<fs::File>>,
    /// `wall_forces.csv`, and each solid's impulse and angular impulse since the last output,
    /// over `load_time`.
    forces: std::io::BufWriter<fs::File>,
    loads: Vec<(crate::geometry::V2, f64)>,
    load_time: f64,
    /// With moving solids: `bodies.csv`, the walls as one mesh with each triangle's solid (to
    /// draw and write them where they are), and the boundary's VTK frames.
    bodies: Option<std::io::BufWriter<fs::File>>,
    mesh: BoundaryMesh,
    boundary_pvd: Vec<(f64, String)>,
}

/// The columns of `bodies.csv` (scenes with moving solids): per moving solid at every output
/// time, where its reference point is, its angle (radians, counter-clockwise, from the
/// declared geometry), that point's velocity and the solid's rotation rate, and the fluid's
/// force and torque on it (as in `wall_forces.csv`).
pub const BODIES_HEADER: &str = "t,body,x,y,angle,vx,vy,omega,fx,fy,torque";

/// The columns of `wall_forces.csv`: per solid at every output time, the force and the torque
/// (about the solid's `reference`) that the fluid exerted on it, averaged over the output
/// interval (the impulse of every step since the previous output over their time; zero at
/// `t = 0`).
pub const WALL_FORCES_HEADER: &str = "t,solid,fx,fy,torque";

impl Writer<'_> {
    /// Adds the last step (of `dt`) to the solids' impulses since the last output.
    fn accumulate<K: Kernel>(&mut self, sim: &Sim<K>, dt: f64) {
        for (l, s) in self.loads.iter_mut().zip(&sim.solids) {
            l.0 += s.force * dt;
            l.1 += s.torque * dt;
        }
        self.load_time += dt;
    }

    fn output<K: Kernel>(&mut self, sim: &Sim<K>, row: &Diagnostics) -> Result<(), RunError> {
        let out = &self.opts.out_dir;
        let path = out.join("diagnostics.csv");
        io(&path, writeln!(self.csv, "{}", row.row()))?;
        if let Some(file) = &mut self.probes {
            let path = out.join("probes.csv");
            io(
                &path,
                probes::write_rows::<K>(
                    file,
                    sim.time,
                    &self.scene.probes,
                    &sim.fluid,
                    sim.h,
                    &sim.periodic,
                )
                .and_then(|()| file.flush()),
            )?;
        }
        let path = out.join("wall_forces.csv");
        let over = if self.load_time > 0.0 {
            1.0 / self.load_time
        } else {
            0.0
        };
        let bodies_path = out.join("bodies.csv");
        for (s, l) in sim.solids.iter().zip(&mut self.loads) {
            let name = crate::csv::field(&s.name);
            let (f, t) = (l.0 * over, l.1 * over);
            io(
                &path,
                writeln!(self.forces, "{},{name},{},{},{t}", sim.time, f.x, f.y),
            )?;
            if let (Some(file), true) = (&mut self.bodies, s.moves()) {
                let (x, v) = (s.reference, s.velocity.at(s.reference));
                io(
                    &bodies_path,
                    writeln!(
                        file,
                        "{},{name},{},{},{},{},{},{},{},{},{t}",
                        sim.time, x.x, x.y, s.pose.angle, v.x, v.y, s.velocity.omega, f.x, f.y
                    ),
                )?;
            }
            *l = Default::default();
        }
        self.load_time = 0.0;
        io(&path, self.forces.flush())?;
        if let Some(file) = &mut self.bodies {
            io(&bodies_path, file.flush())?;
        }
        // The walls where they are now (for the frames and the boundary's VTK files).
        if self.bodies.is_some() && (self.opts.vtk || self.opts.frames) {
            let world: Vec<_> = (0..self.mesh.tris.len())
                .map(|t| {
                    let s = &sim.solids[self.scene.triangles[t].solid];
                    self.mesh.corners[t].map(|p| s.to_world(p))
                })
                .collect();
            if self.opts.vtk {
                let mut vertices = self.mesh.vertices.clone();
                for (t, tri) in self.mesh.tris.iter().enumerate() {
                    for k in 0..3 {
                        vertices[tri[k] as usize] = world[t][k];
                    }
                }
                let name = format!("boundary_{:05}.vtp", self.frame_no);
                let path = out.join(&name);
                io(
                    &path,
                    output::write_vtp(&path, &vertices, Some(&self.mesh.tris), &[]),
                )?;
                self.boundary_pvd.push((sim.time, name));
                let path = out.join("boundary.pvd");
                io(&path, output::write_pvd(&path, &self.boundary_pvd))?;
            }
            self.tris = world;
        }
        let pressure = sim.pressure();
        if self.opts.vtk {
            let name = format!("particles_{:05}.vtp", self.frame_no);
            let path = out.join(&name);
            io(
                &path,
                output::write_vtp(
                    &path,
                    &sim.fluid.x,
                    None,
                    &[
                        Field::Vector("velocity", &sim.fluid.v),
                        Field::Scalar("density", &sim.fluid.rho),
                        Field::Scalar("pressure", &pressure),
                        Field::Scalar(
                            "id",
                            &sim.fluid.id.iter().map(|&i| i as f64).collect::<Vec<_>>(),
                        ),
                    ],
                ),
            )?;
            self.pvd.push((sim.time, name));
            let path = out.join("particles.pvd");
            io(&path, output::write_pvd(&path, &self.pvd))?;
        }
        if self.opts.frames {
            let mut frame = Frame::new(
                self.scene.domain_min,
                self.scene.domain_max,
                self.opts.frame_width,
            );
            frame.draw_triangles(&self.tris);
            let values: Vec<f64> = if self.scene.dam_break.is_some() {
                sim.fluid.v.iter().map(|v| v.norm()).collect()
            } else {
                pressure
            };
            frame.draw_particles(&sim.fluid.x, &values, 0.0, self.colour_scale, sim.dx);
            let path = out.join(format!("frame_{:05}.png", self.frame_no));
            io(&path, frame.write_png(&path))?;
            if self.preview.is_none() {
                let step = (frame.width / 400).max(1);
                let path = out.join("preview.gif");
                self.preview = Some(io(
                    &path,
                    Preview::create(&path, frame.width, frame.height, step),
                )?);
            }
            if let Some(p) = &mut self.preview {
                let path = out.join("preview.gif");
                io(&path, p.push(&frame, 8))?;
            }
        }
        self.frame_no += 1;
        Ok(())
    }
}

#[derive(Default)]
struct Stats {
    mean_sum: f64,
    max: f64,
    samples: usize,
    density_iterations: usize,
    divergence_iterations: usize,
    cap_hits: usize,
    contacts: usize,
    wall_particles: usize,
}

fn run_with<K: Kernel>(
    scene: &Scene,
    opts: &RunOptions,
) -> Result<(Summary, FinalState), RunError> {
    let started = Instant::now();
    let out = &opts.out_dir;
    io(out, fs::create_dir_all(out))?;
    let mut sim = Sim::<K>::new(scene);
    // The walls as one mesh (shared vertices merged across the solids).
    let mesh = BoundaryMesh::new(&scene.triangles);
    if opts.vtk {
        let path = out.join("boundary.vtp");
        io(
            &path,
            output::write_vtp(&path, &mesh.vertices, Some(&mesh.tris), &[]),
        )?;
    }
    let csv_path = out.join("diagnostics.csv");
    let mut csv = io(&csv_path, fs::File::create(&csv_path))?;
    io(&csv_path, writeln!(csv, "{}", Diagnostics::HEADER))?;
    let g = scene.gravity.norm();
    let (lo, hi) = crate::geometry::bbox(&scene.particles);
    let height = (hi.y - lo.y + scene.spacing).max(scene.spacing);
    let colour_scale = if scene.dam_break.is_some() {
        sim.v_ref
    } else {
        (scene.rest_density * g * height).max(1e-9)
    };
    let probes = if scene.probes.is_empty() {
        None
    } else {
        let path = out.join("probes.csv");
        let mut file = std::io::BufWriter::new(io(&path, fs::File::create(&path))?);
        io(&path, writeln!(file, "{}", probes::HEADER))?;
        Some(file)
    };
    let forces_path = out.join("wall_forces.csv");
    let mut forces = std::io::BufWriter::new(io(&forces_path, fs::File::create(&forces_path))?);
    io(&forces_path, writeln!(forces, "{WALL_FORCES_HEADER}"))?;
    let bodies = if sim.solids.iter().any(|s| s.moves()) {
        let path = out.join("bodies.csv");
        let mut file = std::io::BufWriter::new(io(&path, fs::File::create(&path))?);
        io(&path, writeln!(file, "{BODIES_HEADER}"))?;
        Some(file)
    } else {
        None
    };
    let tris = mesh.corners.clone();
    let mut w = Writer {
        scene,
        opts,
        probes,
        forces,
        bodies,
        mesh,
        boundary_pvd: Vec::new(),
        loads: vec![Default::default(); sim.solids.len()],
        load_time: 0.0,
        csv,
        pvd: Vec::new(),
        preview: None,
        frame_no: 0,
        tris,
        colour_scale,
    };
    let bar = if opts.progress {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} {msg} [{bar:30}] {percent:>3}% {elapsed_precise} ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_message(format!("{} ({} particles)", scene.name, sim.len()));
        b
    } else {
        ProgressBar::hidden()
    };

    let mut stats = Stats::default();
    let mut pressure_sum = vec![0.0; sim.len()];
    let mut probe_sum = vec![0.0; opts.probes.len()];
    let mut fronts: Vec<[f64; 2]> = Vec::new();
    let mut last = Default::default();
    let diag = |sim: &Sim<K>, last: &crate::solver::StepStats| {
        let (mean, max) = sim.density_error();
        Diagnostics {
            time: sim.time,
            dt: last.dt,
            steps: sim.steps,
            density_iterations: last.density_iterations,
            divergence_iterations: last.divergence_iterations,
            mean_density_error: mean,
            max_density_error: max,
            kinetic_energy: sim.kinetic_energy(),
            potential_energy: sim.potential_energy(),
            front: validate::front(&sim.fluid.x, &sim.fluid.neighbours, scene),
            penetrations: sim.penetrations,
        }
    };
    let row = diag(&sim, &last);
    if scene.dam_break.is_some() {
        fronts.push([0.0, row.front]);
    }
    w.output(&sim, &row)?;

    let mut next_output = 1usize;
    let eps = 1e-9 * scene.output_interval;
    let mut failure = None;
    while sim.time < scene.end_time - eps {
        let t_out = (next_output as f64 * scene.output_interval).min(scene.end_time);
        let rem = t_out - sim.time;
        let (dt_cfl, _) = sim.cfl_dt();
        let limit = if rem <= dt_cfl {
            rem
        } else if rem < 2.0 * dt_cfl {
            0.5 * rem
        } else {
            f64::INFINITY
        };
        match sim.step(limit) {
            Ok(s) => last = s,
            Err(b) => {
                failure = Some(b);
                break;
            }
        }
        w.accumulate(&sim, last.dt);
        stats.density_iterations += last.density_iterations;
        stats.divergence_iterations += last.divergence_iterations;
        stats.cap_hits += last.hit_iteration_cap as usize;
        let (pairs, near) = sim.contact_count();
        stats.contacts += pairs;
        stats.wall_particles += near;
        if sim.time >= scene.statistics_from - eps {
            let (mean, max) = sim.density_error();
            stats.mean_sum += mean;
            stats.max = stats.max.max(max);
            stats.samples += 1;
            // Time-averaged pressure per particle (by original index).
            for ((id, k), r) in sim
                .fluid
                .id
                .iter()
                .zip(&sim.fluid.kappa)
                .zip(&sim.fluid.rho)
            {
                pressure_sum[*id as usize] += k * r * r;
            }
            if !opts.probes.is_empty() {
                for (s, p) in probe_sum.iter_mut().zip(sim.mls_pressure(&opts.probes)) {
                    *s += p;
                }
            }
        }
        if sim.time >= t_out - eps {
            let row = diag(&sim, &last);
            if scene.dam_break.is_some() {
                fronts.push([validate::dimensionless_time(scene, sim.time), row.front]);
            }
            w.output(&sim, &row)?;
            next_output += 1;
        }
        bar.set_position(((sim.time / scene.end_time) * 1000.0).round() as u64);
    }
    if failure.is_some() {
        // Keep the state at the failure for inspection.
        let row = diag(&sim, &last);
        w.output(&sim, &row)?;
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let steps = sim.steps.max(1) as f64;
    let front_deviation = scene
        .dam_break
        .and_then(|_| martin_moyce::mean_deviation(&fronts, 3.5));
    let summary = Summary {
        scene: scene.name.clone(),
        status: failure
            .as_ref()
            .map_or_else(|| "ok".to_string(), |b| b.to_string()),
        kernel: scene.kernel.name().to_string(),
        boundary_model: scene.model.name().to_string(),
        spacing: scene.spacing,
        h: scene.h(),
        triangles: w.mesh.tris.len(),
        particles: sim.len(),
        steps: sim.steps,
        sim_time: sim.time,
        wall_time_s: wall,
        particle_steps_per_s: sim.len() as f64 * sim.steps as f64 / wall.max(1e-9),
        statistics_from: scene.statistics_from,
        max_density_error: stats.max,
        mean_density_error: stats.mean_sum / stats.samples.max(1) as f64,
        penetrations: sim.penetrations,
        contact_corrections: sim.contact_corrections,
        relaxation_cuts: sim.relaxation_cuts(),
        solver_time_s: sim.timing.as_array(),
        rebuild_time_s: sim.rebuild_timing.as_array(),
        mean_density_iterations: stats.density_iterations as f64 / steps,
        mean_divergence_iterations: stats.divergence_iterations as f64 / steps,
        iteration_cap_hits: stats.cap_hits,
        mean_boundary_contacts: stats.contacts as f64 / steps,
        mean_wall_particles: stats.wall_particles as f64 / steps,
        front: scene.dam_break.map(|_| fronts.clone()),
        front_deviation,
    };
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary)
        .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    io(&path, fs::write(&path, json + "\n"))?;
    match failure {
        Some(b) => Err(RunError::BlowUp(b, Box::new(summary))),
        None => {
            let state = FinalState {
                pressure: sim.pressure(),
                x: sim.fluid.x,
                v: sim.fluid.v,
                rho: sim.fluid.rho,
                mass: sim.fluid.mass,
                wall_dist: sim.wall.dist,
                mean_pressure: sim
                    .fluid
                    .id
                    .iter()
                    .map(|id| pressure_sum[*id as usize] / stats.samples.max(1) as f64)
                    .collect(),
                probe_pressure: probe_sum
                    .iter()
                    .map(|s| s / stats.samples.max(1) as f64)
                    .collect(),
            };
            let path = out.join("final.csv");
            io(&path, write_final(&path, &state))?;
            Ok((summary, state))
        }
    }
}

/// `final.csv`: the particles at the end of the run, one row each.
fn write_final(path: &Path, s: &FinalState) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(fs::File::create(path)?);
    writeln!(
        f,
        "x,y,vx,vy,density,pressure,mean_pressure,mass,wall_distance"
    )?;
    for i in 0..s.x.len() {
        writeln!(
            f,
            "{},{},{},{},{},{},{},{},{}",
            s.x[i].x,
            s.x[i].y,
            s.v[i].x,
            s.v[i].y,
            s.rho[i],
            s.pressure[i],
            s.mean_pressure[i],
            s.mass[i],
            s.wall_dist[i]
        )?;
    }
    f.flush()
}
