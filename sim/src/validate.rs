//! `sim validate`: the validation runs and the figures of `docs/validation.md`.
//!
//! - `hydrostatic`: the pressure profile against `ρ₀ g (H − y)` (with `H` the height of the
//!   column at rest density, `Σm / (ρ₀ W)`), the bottom pressure against `ρ₀ g H`, the density
//!   next to the walls, and the density error over time;
//! - `dam-break`: the surge front against Martin & Moyce (1952);
//! - the corner scenes: penetrations and density errors.
//!
//! Every figure is an SVG written by `plotters`; the numbers go to `results.json` and a
//! Markdown table `results.md`.

use std::fs;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::martin_moyce;
use crate::output::{read_diagnostics, Diagnostics};
use crate::run::{self, FinalState, RunError, RunOptions, Summary};
use crate::scene::{self, BoundaryModel, Overrides, Scene};

/// Hydrostatic measurements of a final state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hydrostatic {
    /// Height of the column at rest density, `Σm / (ρ₀ W)`.
    pub height: f64,
    /// `ρ₀ g H`.
    pub expected_bottom_pressure: f64,
    /// The pressure at the floor, from a least-squares line through the time-averaged pressures
    /// (over `t ≥ statistics_from`) of the particles deeper than `2h` below the surface and at
    /// least `h` from the side walls.
    pub bottom_pressure: f64,
    /// `bottom_pressure / (ρ₀ g H) − 1`.
    pub bottom_pressure_error: f64,
    /// Slope of that line over `−ρ₀ g` (1 for a hydrostatic profile).
    pub gradient_ratio: f64,
    /// The pressure the floor carries in the model: the boundary (MLS) pressure at the floor,
    /// averaged over time (`t ≥ statistics_from`) and over the probe points of
    /// [`floor_probes`] (every spacing along the floor, at least `h` from the side walls).
    pub wall_pressure: f64,
    /// `wall_pressure / (ρ₀ g H) − 1`.
    pub wall_pressure_error: f64,
    /// Mean of `ρ/ρ₀` of the particles within one spacing of a wall and deeper than `2h`.
    pub wall_density_mean: f64,
    /// Minimum of the same.
    pub wall_density_min: f64,
    /// Mean distance of those particles from the wall, in spacings (0.5 on the initial lattice).
    pub wall_distance_mean: f64,
    /// Root-mean-square velocity at the end (m/s).
    pub rms_velocity: f64,
}

/// Probe points on the floor of the hydrostatic tank: every spacing along it, at least `h`
/// from the side walls (the tank's floor is half a spacing below the lowest particles).
pub fn floor_probes(scene: &Scene) -> Vec<crate::geometry::P2> {
    let (lo, hi) = crate::geometry::bbox(&scene.particles);
    let (dx, h) = (scene.spacing, scene.h());
    let floor = lo.y - 0.5 * dx;
    let (x0, x1) = (lo.x - 0.5 * dx + h, hi.x + 0.5 * dx - h);
    let n = ((x1 - x0) / dx).floor().max(0.0) as usize;
    (0..=n)
        .map(|k| crate::geometry::P2::new(x0 + k as f64 * dx, floor))
        .collect()
}

/// Measures a settled hydrostatic state (`state.probe_pressure` from a run with
/// [`floor_probes`] as its probes).
pub fn hydrostatic(scene: &Scene, state: &FinalState) -> Hydrostatic {
    let rho0 = scene.rest_density;
    let g = scene.gravity.norm();
    let h = scene.h();
    let dx = scene.spacing;
    let (lo, hi) = crate::geometry::bbox(&scene.particles);
    let width = hi.x - lo.x + dx;
    let floor = lo.y - 0.5 * dx;
    let total_mass: f64 = state.mass.iter().sum();
    let height = total_mass / (rho0 * width);
    let surface = floor + height;
    let (x0, x1) = (lo.x - 0.5 * dx + h, hi.x + 0.5 * dx - h);
    let bulk: Vec<(f64, f64)> = state
        .x
        .iter()
        .zip(&state.mean_pressure)
        .filter(|(p, _)| p.y < surface - 2.0 * h && p.x > x0 && p.x < x1)
        .map(|(p, pr)| (p.y - floor, *pr))
        .collect();
    let (a, b) = line_fit(&bulk);
    let expected = rho0 * g * height;
    let near: Vec<(f64, f64)> = state
        .rho
        .iter()
        .zip(&state.wall_dist)
        .zip(&state.x)
        .filter(|((_, d), p)| **d < dx && p.y < surface - 2.0 * h)
        .map(|((r, d), _)| (r / rho0, d / dx))
        .collect();
    let n = near.len().max(1) as f64;
    let rms = (state.v.iter().map(|v| v.norm_squared()).sum::<f64>() / state.v.len().max(1) as f64)
        .sqrt();
    let wall_pressure = if state.probe_pressure.is_empty() {
        f64::NAN
    } else {
        state.probe_pressure.iter().sum::<f64>() / state.probe_pressure.len() as f64
    };
    Hydrostatic {
        wall_pressure,
        wall_pressure_error: wall_pressure / expected - 1.0,
        height,
        expected_bottom_pressure: expected,
        bottom_pressure: a,
        bottom_pressure_error: a / expected - 1.0,
        gradient_ratio: -b / (rho0 * g),
        wall_density_mean: near.iter().map(|t| t.0).sum::<f64>() / n,
        wall_density_min: near.iter().map(|t| t.0).fold(f64::INFINITY, f64::min),
        wall_distance_mean: near.iter().map(|t| t.1).sum::<f64>() / n,
        rms_velocity: rms,
    }
}

/// Least-squares line `y = a + b x` through `(x, y)` pairs.
fn line_fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// One validation run: summary and extra measurements.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Entry {
    /// Scene name.
    pub scene: String,
    /// The exact command that reproduces the run.
    pub command: String,
    /// `summary.json` of the run.
    pub summary: Summary,
    /// Hydrostatic measurements (the hydrostatic scene only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hydrostatic: Option<Hydrostatic>,
}

/// Settings of `sim validate`.
#[derive(Debug, Clone)]
pub struct ValidateOptions {
    /// Where figures and `results.*` go.
    pub out: PathBuf,
    /// Where the runs' own outputs go.
    pub runs: PathBuf,
    /// Use the quick resolutions.
    pub quick: bool,
    /// Also run every corner scene with every boundary model.
    pub all_models: bool,
    /// Show progress bars.
    pub progress: bool,
    /// Run only these scenes (all when empty); their entries replace those of the existing
    /// `results.json`.
    pub only: Vec<String>,
}

/// Errors of `sim validate`.
#[derive(Debug)]
pub enum ValidateError {
    /// A scene did not load.
    Scene(scene::SceneError),
    /// A run failed.
    Run(String, RunError),
    /// A figure or result file could not be written.
    Output(String),
}

impl std::fmt::Display for ValidateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ValidateError::Scene(e) => write!(f, "{e}"),
            ValidateError::Run(s, e) => write!(f, "{s}: {e}"),
            ValidateError::Output(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ValidateError {}

fn out_err(e: impl std::fmt::Display) -> ValidateError {
    ValidateError::Output(e.to_string())
}

/// Runs the validation scenes and writes the figures and `results.json` / `results.md`.
pub fn validate(opts: &ValidateOptions) -> Result<Vec<Entry>, ValidateError> {
    fs::create_dir_all(&opts.out).map_err(out_err)?;
    let mut entries = Vec::new();
    let q = if opts.quick { " --quick" } else { "" };
    let mut jobs: Vec<(String, Option<BoundaryModel>)> =
        vec![("hydrostatic".into(), None), ("dam-break".into(), None)];
    for c in [
        "corner-30",
        "corner-45",
        "corner-60",
        "corner-90",
        "corner-120",
    ] {
        if opts.all_models {
            for m in BoundaryModel::ALL {
                jobs.push((c.into(), Some(m)));
            }
        } else {
            jobs.push((c.into(), None));
        }
    }
    if !opts.only.is_empty() {
        jobs.retain(|(n, _)| opts.only.iter().any(|o| o == n));
    }
    for (name, model) in jobs {
        let ov = Overrides {
            quick: opts.quick,
            model,
            ..Default::default()
        };
        let scene = scene::load(&name, &ov).map_err(ValidateError::Scene)?;
        let dir = opts.runs.join(match model {
            Some(m) => format!("{name}-{}", m.name()),
            None => name.clone(),
        });
        let mut ro = RunOptions::new(&dir);
        if name == "hydrostatic" {
            ro.probes = floor_probes(&scene);
        }
        ro.progress = opts.progress;
        ro.vtk = false;
        ro.frames = name != "hydrostatic";
        let (summary, state) =
            run::run_full(&scene, &ro).map_err(|e| ValidateError::Run(name.clone(), e))?;
        let command = format!(
            "sim run {name}{q}{} --out {}",
            model
                .map(|m| format!(" --model {}", m.name()))
                .unwrap_or_default(),
            dir.display()
        );
        let diags = fs::read_to_string(dir.join("diagnostics.csv"))
            .map(|t| read_diagnostics(&t))
            .unwrap_or_default();
        let mut hydro = None;
        if name == "hydrostatic" {
            let hs = hydrostatic(&scene, &state);
            plot_pressure(
                &opts.out.join("hydrostatic-pressure.svg"),
                &scene,
                &state,
                &hs,
            )?;
            plot_density_error(
                &opts.out.join("hydrostatic-density-error.svg"),
                "hydrostatic: density error",
                &diags,
            )?;
            hydro = Some(hs);
        }
        if name == "dam-break" {
            if let Some(front) = &summary.front {
                plot_front(&opts.out.join("dam-break-front.svg"), front)?;
            }
            plot_density_error(
                &opts.out.join("dam-break-density-error.svg"),
                "dam break: density error",
                &diags,
            )?;
            // Keep one frame of the run beside the figures.
            let frames: Vec<PathBuf> = fs::read_dir(&dir)
                .map(|d| {
                    let mut v: Vec<PathBuf> = d
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.extension().is_some_and(|e| e == "png"))
                        .collect();
                    v.sort();
                    v
                })
                .unwrap_or_default();
            if let Some(f) = frames.get(frames.len() * 3 / 4) {
                fs::copy(f, opts.out.join("dam-break-frame.png")).map_err(out_err)?;
            }
        }
        if name.starts_with("corner") && model.is_none() {
            let frames: Vec<PathBuf> = fs::read_dir(&dir)
                .map(|d| {
                    let mut v: Vec<PathBuf> = d
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.extension().is_some_and(|e| e == "png"))
                        .collect();
                    v.sort();
                    v
                })
                .unwrap_or_default();
            if let Some(f) = frames.get(frames.len() * 9 / 10) {
                fs::copy(f, opts.out.join(format!("{name}-frame.png"))).map_err(out_err)?;
            }
        }
        entries.push(Entry {
            scene: name,
            command,
            summary,
            hydrostatic: hydro,
        });
    }
    if !opts.only.is_empty() {
        // A partial validation updates its scenes' entries of the existing results.
        let path = opts.out.join("results.json");
        if let Some(mut old) = fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<Vec<Entry>>(&t).ok())
        {
            for e in entries {
                let same = |o: &Entry| {
                    o.scene == e.scene && o.summary.boundary_model == e.summary.boundary_model
                };
                match old.iter().position(same) {
                    Some(k) => old[k] = e,
                    None => old.push(e),
                }
            }
            entries = old;
        }
    }
    let json = serde_json::to_string_pretty(&entries).map_err(out_err)?;
    fs::write(opts.out.join("results.json"), json + "\n").map_err(out_err)?;
    fs::write(opts.out.join("results.md"), results_table(&entries)).map_err(out_err)?;
    Ok(entries)
}

/// The Markdown table of a validation.
pub fn results_table(entries: &[Entry]) -> String {
    let mut s = String::from(
        "| scene | model | particles | steps | particle-steps/s | mean density error | max density error | penetrations | contact corrections | front deviation (T ≤ 3.5) |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for e in entries {
        let m = &e.summary;
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.3e} | {:.3} % | {:.2} % | {} | {} | {} |\n",
            e.scene,
            m.boundary_model,
            m.particles,
            m.steps,
            m.particle_steps_per_s,
            100.0 * m.mean_density_error,
            100.0 * m.max_density_error,
            m.penetrations,
            m.contact_corrections,
            m.front_deviation
                .map(|d| format!("{:.1} %", 100.0 * d))
                .unwrap_or_else(|| "–".into())
        ));
    }
    for e in entries {
        if let Some(h) = &e.hydrostatic {
            s.push_str(&format!("\n{h}\n"));
        }
    }
    s
}

fn plot_front(path: &Path, front: &[[f64; 2]]) -> Result<(), ValidateError> {
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(out_err)?;
    let tmax = 6.5;
    let mut chart = ChartBuilder::on(&root)
        .caption("dam break: surge front", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..tmax, 0.0..10.0)
        .map_err(out_err)?;
    chart
        .configure_mesh()
        .x_desc("T = t √(2g/a)")
        .y_desc("Z = front / a")
        .draw()
        .map_err(out_err)?;
    chart
        .draw_series(LineSeries::new(
            front
                .iter()
                .filter(|p| p[1].is_finite() && p[0] <= tmax)
                .map(|p| (p[0], p[1])),
            BLUE.stroke_width(2),
        ))
        .map_err(out_err)?
        .label("simulation")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(
            martin_moyce::DATA
                .iter()
                .map(|d| Circle::new((d[0], d[1]), 5, RED.filled())),
        )
        .map_err(out_err)?
        .label("Martin & Moyce (1952)")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(out_err)?;
    root.present().map_err(out_err)
}

fn plot_pressure(
    path: &Path,
    scene: &Scene,
    state: &FinalState,
    hs: &Hydrostatic,
) -> Result<(), ValidateError> {
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(out_err)?;
    let (lo, _) = crate::geometry::bbox(&scene.particles);
    let floor = lo.y - 0.5 * scene.spacing;
    let pmax = hs.expected_bottom_pressure * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "hydrostatic: time-averaged pressure against height",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..pmax, 0.0..hs.height * 1.1)
        .map_err(out_err)?;
    chart
        .configure_mesh()
        .x_desc("pressure (Pa)")
        .y_desc("height above the floor (m)")
        .draw()
        .map_err(out_err)?;
    chart
        .draw_series(
            state
                .x
                .iter()
                .zip(&state.mean_pressure)
                .map(|(p, pr)| Circle::new((*pr, p.y - floor), 1, BLUE.mix(0.5).filled())),
        )
        .map_err(out_err)?
        .label("particles (mean over t ≥ 1 s)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
    chart
        .draw_series(LineSeries::new(
            [(hs.expected_bottom_pressure, 0.0), (0.0, hs.height)],
            RED.stroke_width(2),
        ))
        .map_err(out_err)?
        .label("ρ₀ g (H − y)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(out_err)?;
    root.present().map_err(out_err)
}

fn plot_density_error(path: &Path, title: &str, d: &[Diagnostics]) -> Result<(), ValidateError> {
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(out_err)?;
    let tmax = d.iter().map(|r| r.time).fold(1e-9, f64::max);
    let emax = d
        .iter()
        .map(|r| 100.0 * r.max_density_error)
        .fold(1e-3, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..tmax, (1e-4..emax * 2.0).log_scale())
        .map_err(out_err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("density error (%)")
        .draw()
        .map_err(out_err)?;
    let series = |f: fn(&Diagnostics) -> f64| {
        d.iter()
            .map(move |r| (r.time, (100.0 * f(r)).max(1e-4)))
            .collect::<Vec<_>>()
    };
    chart
        .draw_series(LineSeries::new(
            series(|r| r.mean_density_error),
            BLUE.stroke_width(2),
        ))
        .map_err(out_err)?
        .label("mean")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            series(|r| r.max_density_error),
            RED.stroke_width(2),
        ))
        .map_err(out_err)?
        .label("max")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(out_err)?;
    root.present().map_err(out_err)
}

impl std::fmt::Display for Hydrostatic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Hydrostatic: H = {:.4} m, ρ₀gH = {:.1} Pa; floor (wall MLS) pressure {:.1} Pa ({:+.2} %); bulk line fit at the floor {:.1} Pa ({:+.2} %), gradient ratio {:.4}; wall density mean {:.5} ρ₀ (min {:.5}), wall distance {:.3} Δx, rms velocity {:.2e} m/s",
            self.height,
            self.expected_bottom_pressure,
            self.wall_pressure,
            100.0 * self.wall_pressure_error,
            self.bottom_pressure,
            100.0 * self.bottom_pressure_error,
            self.gradient_ratio,
            self.wall_density_mean,
            self.wall_density_min,
            self.wall_distance_mean,
            self.rms_velocity
        )
    }
}
