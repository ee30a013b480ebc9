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

mod dam_break;
mod hydrostatic;
pub mod waves;

pub use dam_break::{dimensionless_time, front};
pub use hydrostatic::{floor_probes, hydrostatic, Hydrostatic};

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

/// The built-in corner scenes (a column falling into a wedge of each angle), in the order the
/// validation runs and reports them.
pub const CORNER_SCENES: [&str; 5] = [
    "corner-30",
    "corner-45",
    "corner-60",
    "corner-90",
    "corner-120",
];

/// Runs the validation scenes and writes the figures and `results.json` / `results.md`.
pub fn validate(opts: &ValidateOptions) -> Result<Vec<Entry>, ValidateError> {
    fs::create_dir_all(&opts.out).map_err(out_err)?;
    let mut entries = Vec::new();
    let q = if opts.quick { " --quick" } else { "" };
    let mut jobs: Vec<(String, Option<BoundaryModel>)> =
        vec![("hydrostatic".into(), None), ("dam-break".into(), None)];
    for c in CORNER_SCENES {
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
            let frames = png_frames(&dir);
            if let Some(f) = frames.get(frames.len() * 3 / 4) {
                fs::copy(f, opts.out.join("dam-break-frame.png")).map_err(out_err)?;
            }
        }
        if name.starts_with("corner") && model.is_none() {
            let frames = png_frames(&dir);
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

/// The PNG frames of a run's directory, sorted by name (none when it cannot be read).
fn png_frames(dir: &Path) -> Vec<PathBuf> {
    fs::read_dir(dir)
        .map(|d| {
            let mut v: Vec<PathBuf> = d
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "png"))
                .collect();
            v.sort();
            v
        })
        .unwrap_or_default()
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
