//! Scenes: the TOML schema, its validation (with line and column), and the built-in scenes.
//!
//! A scene file describes the domain, the fluid blocks (rectangles or polygons) and their particle
//! spacing, the boundary solids (polygons, triangulated here, or explicit triangles), the kernel,
//! the boundary pressure model, viscosity and wall friction, gravity, the solver tolerances, the
//! end time and the output interval. See `scenes/*.toml` for commented examples.
//!
//! [`Scene::parse`] checks everything before a run: TOML syntax and types (with the line and column
//! `toml` reports), and then the meaning: positive spacing, a known kernel and boundary model,
//! polygons that are closed (the last vertex repeats the first) and simple (no self-intersection),
//! non-degenerate triangles, fluid inside the domain and not overlapping a wall.
//!
//! The parser reads the file into its schema, then validates one section at a time, each in its
//! own module: `[domain]` here, `[fluid]` (`fluid.rs`), `[physics]` and the kernel
//! (`physics.rs`), `[run]` (`run.rs`), `[solver]` (`solver.rs`), `[[boundaries]]` and the
//! triangle size (`solids.rs`), `[dam_break]` (`dam_break.rs`), `[[probes]]` (`probes.rs`).

use std::fmt;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::{self, P2, V2};

mod dam_break;
mod fluid;
mod physics;
mod probes;
mod run;
mod solids;
mod solver;

pub use dam_break::DamBreak;
pub use physics::{not_compact, scene_kernel, BoundaryModel, KernelChoice};
pub use probes::Probe;
pub use solids::{BodySpec, BoundaryTriangle, Motion, SolidSpec, SurfaceVelocity};
pub use solver::SolverParams;

/// A value of a `[reference]` table: a number or a word.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum ReferenceValue {
    Number(f64),
    Text(String),
}

/// The built-in scenes, by name, as shipped in `scenes/`.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "hydrostatic",
        include_str!("../../../scenes/hydrostatic.toml"),
    ),
    ("dam-break", include_str!("../../../scenes/dam-break.toml")),
    (
        "cavity-100",
        include_str!("../../../scenes/cavity-100.toml"),
    ),
    (
        "taylor-couette",
        include_str!("../../../scenes/taylor-couette.toml"),
    ),
    ("couette", include_str!("../../../scenes/couette.toml")),
    (
        "archimedes",
        include_str!("../../../scenes/archimedes.toml"),
    ),
    ("stirrer", include_str!("../../../scenes/stirrer.toml")),
    (
        "floating-box",
        include_str!("../../../scenes/floating-box.toml"),
    ),
    (
        "wave-maker",
        include_str!("../../../scenes/wave-maker.toml"),
    ),
    (
        "poiseuille",
        include_str!("../../../scenes/poiseuille.toml"),
    ),
    ("corner-30", include_str!("../../../scenes/corner-30.toml")),
    ("corner-45", include_str!("../../../scenes/corner-45.toml")),
    ("corner-60", include_str!("../../../scenes/corner-60.toml")),
    ("corner-90", include_str!("../../../scenes/corner-90.toml")),
    (
        "corner-120",
        include_str!("../../../scenes/corner-120.toml"),
    ),
];

// ---------------------------------------------------------------------------------------------
// The file schema.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    domain: DomainFile,
    fluid: fluid::FluidFile,
    #[serde(default)]
    boundaries: Vec<solids::BoundaryFile>,
    physics: physics::PhysicsFile,
    #[serde(default)]
    solver: solver::SolverFile,
    run: run::RunFile,
    dam_break: Option<dam_break::DamBreakFile>,
    #[serde(default)]
    probes: Vec<probes::ProbeFile>,
    /// A validation scene's analytic parameters (numbers or words by name), for the
    /// validation and any user's script; the simulator itself reads none of them.
    #[serde(default)]
    reference: std::collections::BTreeMap<String, Spanned<ReferenceValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DomainFile {
    min: Spanned<[f64; 2]>,
    max: Spanned<[f64; 2]>,
    /// The periodic axes, `["x"]`, `["y"]` or both.
    periodic: Option<Spanned<Vec<String>>>,
}

fn zero() -> Spanned<f64> {
    Spanned::new(0..0, 0.0)
}

// ---------------------------------------------------------------------------------------------
// Errors.

/// A scene that cannot be run: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The file (or built-in scene) the error is in.
    pub origin: String,
    /// 1-based line and column, when the error has a place in the file.
    pub location: Option<(usize, usize)>,
    /// The full message (with the offending line quoted when there is one).
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid scene {}: {}", self.origin, self.message)
    }
}

impl std::error::Error for SceneError {}

/// 1-based line and column of a byte offset.
pub fn line_column(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
        + 1;
    (line, col)
}

struct Ctx<'a> {
    src: &'a str,
    origin: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, msg: impl fmt::Display) -> SceneError {
        if span.start == 0 && span.end == 0 {
            return SceneError {
                origin: self.origin.to_string(),
                location: None,
                message: msg.to_string(),
            };
        }
        let (line, col) = line_column(self.src, span.start);
        let text = self.src.lines().nth(line - 1).unwrap_or("");
        let width = line.to_string().len();
        let caret_len = self.src[span.start..span.end.min(self.src.len())]
            .lines()
            .next()
            .map_or(1, |s| s.chars().count().max(1));
        let message = format!(
            "error at line {line}, column {col}: {msg}\n{:w$} |\n{line} | {text}\n{:w$} | {}{}",
            "",
            "",
            " ".repeat(col - 1),
            "^".repeat(caret_len),
            w = width
        );
        SceneError {
            origin: self.origin.to_string(),
            location: Some((line, col)),
            message,
        }
    }

    fn plain(&self, msg: impl fmt::Display) -> SceneError {
        self.err(0..0, msg)
    }
}

// ---------------------------------------------------------------------------------------------
// The validated scene.

/// A validated scene at one resolution, ready to run.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Scene name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Lower-left corner of the domain.
    pub domain_min: P2,
    /// Upper-right corner of the domain.
    pub domain_max: P2,
    /// Particle spacing `Δx` of this run.
    pub spacing: f64,
    /// Rest density `ρ₀` (fluid and boundary).
    pub rest_density: f64,
    /// Initial particle positions (a square lattice per block).
    pub particles: Vec<P2>,
    /// Boundary triangles.
    pub triangles: Vec<BoundaryTriangle>,
    /// The boundary solids, in the order of `[[boundaries]]`.
    pub solids: Vec<SolidSpec>,
    /// Kernel.
    pub kernel: KernelChoice,
    /// `h / Δx`.
    pub support_factor: f64,
    /// Gravity.
    pub gravity: V2,
    /// An acceleration added to gravity in the momentum equation (`physics.body_force`: drives
    /// a channel flow; not part of the hydrostatic start or the potential energy).
    pub body_force: V2,
    /// Kinematic viscosity of paper eq. 57.
    pub viscosity: f64,
    /// Kinematic viscosity of the wall friction.
    pub wall_friction: f64,
    /// No-slip walls by the exact viscous wall term (`physics.viscous_walls = "no-slip"`).
    pub no_slip: bool,
    /// Boundary pressure model.
    pub model: BoundaryModel,
    /// Evaluate the boundary integrals in double-double (`integrals::Precision::Exact`) instead
    /// of plain `f64` (`Fast`, the default).
    pub exact_integrals: bool,
    /// Solver settings.
    pub solver: SolverParams,
    /// Simulated time to reach.
    pub end_time: f64,
    /// Time between outputs.
    pub output_interval: f64,
    /// Summary statistics are taken over `t ≥ statistics_from`.
    pub statistics_from: f64,
    /// Settling: for `t < settle_time` the velocities are damped (`v ← v / (1 + Δt/τ)`,
    /// `τ = settle_time / 20`), so a still scene reaches rest; zero (the default) for none.
    pub settle_time: f64,
    /// Dam-break measurement, if this is a dam break.
    pub dam_break: Option<DamBreak>,
    /// The `[[probes]]`: segments sampled at every output time into `probes.csv`.
    pub probes: Vec<Probe>,
    /// The `[reference]` table of a validation scene: the parameters of its analytic
    /// reference, by name (finite numbers; empty for other scenes).
    pub reference: std::collections::BTreeMap<String, f64>,
    /// The words of that table (e.g. the wave maker's `kind = "piston"`).
    pub reference_text: std::collections::BTreeMap<String, String>,
    /// Whether the domain is periodic along x and along y (`domain.periodic`).
    pub periodic: [bool; 2],
}

impl Scene {
    /// The domain's periodic axes for the solver.
    pub fn periodicity(&self) -> crate::periodic::Periodic {
        let len = [
            self.domain_max.x - self.domain_min.x,
            self.domain_max.y - self.domain_min.y,
        ];
        crate::periodic::Periodic {
            lo: self.domain_min,
            period: [0, 1].map(|a| self.periodic[a].then_some(len[a])),
        }
    }
}

impl Scene {
    /// Support radius `h = support_factor · Δx`.
    pub fn h(&self) -> f64 {
        self.support_factor * self.spacing
    }
}

/// Choices that override the scene file.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Use the quick spacing and end time.
    pub quick: bool,
    /// Replace the boundary model.
    pub model: Option<BoundaryModel>,
    /// Replace the kernel.
    pub kernel: Option<KernelChoice>,
    /// Replace the end time.
    pub end_time: Option<f64>,
    /// Replace the particle spacing.
    pub spacing: Option<f64>,
    /// Replace the boundary triangle size (`physics.triangle_size`, in particle spacings).
    pub triangle_size: Option<f64>,
    /// Replace the support radius (`physics.support`, in particle spacings).
    pub support: Option<f64>,
}

/// Where a scene comes from: a built-in name or a file.
pub fn load(name_or_path: &str, ov: &Overrides) -> Result<Scene, SceneError> {
    if let Some((_, src)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        return Scene::parse(src, &format!("`{name_or_path}` (built-in)"), ov);
    }
    let path = Path::new(name_or_path);
    match std::fs::read_to_string(path) {
        Ok(src) => Scene::parse(&src, &path.display().to_string(), ov),
        Err(e) => {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            Err(SceneError {
                origin: name_or_path.to_string(),
                location: None,
                message: format!(
                    "not a built-in scene ({}) and not a readable file: {e}",
                    names.join(", ")
                ),
            })
        }
    }
}

fn finite_pt(c: &Ctx, v: &Spanned<[f64; 2]>, what: &str) -> Result<P2, SceneError> {
    let [x, y] = *v.get_ref();
    if !(x.is_finite() && y.is_finite()) {
        return Err(c.err(v.span(), format!("{what} must be finite numbers")));
    }
    Ok(P2::new(x, y))
}

fn positive(c: &Ctx, v: &Spanned<f64>, what: &str) -> Result<f64, SceneError> {
    let x = *v.get_ref();
    if !(x.is_finite() && x > 0.0) {
        return Err(c.err(
            v.span(),
            format!("{what} must be a positive number, got {x}"),
        ));
    }
    Ok(x)
}

fn non_negative(c: &Ctx, v: &Spanned<f64>, what: &str) -> Result<f64, SceneError> {
    let x = *v.get_ref();
    if !(x.is_finite() && x >= 0.0) {
        return Err(c.err(
            v.span(),
            format!("{what} must be zero or a positive number, got {x}"),
        ));
    }
    Ok(x)
}

/// A closed ring as written (first vertex repeated at the end) → vertices without the repeat.
fn closed_ring(c: &Ctx, v: &Spanned<Vec<[f64; 2]>>, what: &str) -> Result<Vec<P2>, SceneError> {
    let pts: Vec<P2> = v.get_ref().iter().map(|p| P2::new(p[0], p[1])).collect();
    if pts.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return Err(c.err(v.span(), format!("{what}: coordinates must be finite")));
    }
    if pts.len() < 4 {
        return Err(c.err(
            v.span(),
            format!(
                "{what} has {} vertices; a closed polygon needs at least 3 distinct vertices and the first repeated at the end",
                pts.len()
            ),
        ));
    }
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    if first != last {
        return Err(c.err(
            v.span(),
            format!(
                "{what} is not closed: it ends at ({}, {}) but starts at ({}, {}); repeat the first vertex at the end",
                last.x, last.y, first.x, first.y
            ),
        ));
    }
    let ring = pts[..pts.len() - 1].to_vec();
    geometry::check_simple_ring(&ring)
        .map_err(|p| c.err(v.span(), format!("{what} is not a simple polygon: {p}")))?;
    Ok(ring)
}

impl Scene {
    /// Parses and validates a scene file. `origin` names it in error messages.
    ///
    /// The sections are validated in a fixed order (so a file with several errors reports the
    /// same first one): the name, the domain, the spacing and rest density, the physics, the run,
    /// the solver, the triangle size, the boundaries, the fluid blocks, the time step bound, the
    /// dam break, the probes.
    pub fn parse(src: &str, origin: &str, ov: &Overrides) -> Result<Scene, SceneError> {
        let c = Ctx { src, origin };
        let file: SceneFile = toml::from_str(src).map_err(|e| {
            let location = e.span().map(|s| line_column(src, s.start));
            SceneError {
                origin: origin.to_string(),
                location,
                message: e.to_string().trim_end().to_string(),
            }
        })?;

        let name = file.name.get_ref().trim().to_string();
        if name.is_empty() {
            return Err(c.err(file.name.span(), "the scene name must not be empty"));
        }

        let (dmin, dmax) = domain(&c, &file.domain)?;
        let (spacing, rest_density) = fluid::spacing_and_density(&c, &file.fluid, ov)?;
        let physics = physics::physics(&c, &file.physics, ov)?;
        let run = run::run(&c, &file.run, ov)?;
        let mut solver = solver::solver(&c, &file.solver)?;
        let triangle_size =
            solids::triangle_size(&c, &file.physics.triangle_size, physics.model, ov)?;
        let (triangles, solids) = solids::solids(&c, &file.boundaries, triangle_size, spacing)?;
        let particles =
            fluid::particles(&c, &file.fluid, spacing, (dmin, dmax), &triangles, &solids)?;
        solver.max_dt = solver::max_dt(
            &c,
            &file.solver,
            &particles,
            physics.gravity,
            solver.cfl,
            spacing,
        )?;
        let periodic = periodic_axes(
            &c,
            &file.domain,
            (dmin, dmax),
            physics.support_factor * spacing,
            &triangles,
            &solids,
        )?;
        let dam_break = dam_break::dam_break(&c, &file.dam_break)?;
        let probes = probes::probes(&c, &file.probes, (dmin, dmax))?;
        let mut reference = std::collections::BTreeMap::new();
        let mut reference_text = std::collections::BTreeMap::new();
        for (key, value) in &file.reference {
            match value.get_ref() {
                ReferenceValue::Number(v) if !v.is_finite() => {
                    return Err(c.err(value.span(), format!("reference.{key} must be finite")));
                }
                ReferenceValue::Number(v) => {
                    reference.insert(key.clone(), *v);
                }
                ReferenceValue::Text(t) => {
                    reference_text.insert(key.clone(), t.clone());
                }
            }
        }
        Ok(Scene {
            name,
            description: file.description,
            domain_min: dmin,
            domain_max: dmax,
            spacing,
            rest_density,
            particles,
            triangles,
            solids,
            kernel: physics.kernel,
            support_factor: physics.support_factor,
            gravity: physics.gravity,
            body_force: physics.body_force,
            viscosity: physics.viscosity,
            wall_friction: physics.wall_friction,
            no_slip: physics.no_slip,
            model: physics.model,
            exact_integrals: file.physics.exact_integrals,
            solver,
            end_time: run.end_time,
            output_interval: run.output_interval,
            statistics_from: run.statistics_from,
            settle_time: run.settle_time,
            dam_break,
            probes,
            reference,
            reference_text,
            periodic,
        })
    }
}

/// Validates `domain.periodic`: known axes, each at least `3h` long, with every wall inside the
/// domain along it (a periodic domain repeats its walls: one reaching across the seam would
/// overlap its own image).
fn periodic_axes(
    c: &Ctx,
    d: &DomainFile,
    (dmin, dmax): (P2, P2),
    h: f64,
    triangles: &[BoundaryTriangle],
    solids: &[SolidSpec],
) -> Result<[bool; 2], SceneError> {
    let mut axes = [false; 2];
    let Some(list) = &d.periodic else {
        return Ok(axes);
    };
    for name in list.get_ref() {
        let a = match name.as_str() {
            "x" => 0,
            "y" => 1,
            other => {
                return Err(c.err(
                    list.span(),
                    format!("domain.periodic: unknown axis `{other}`; expected \"x\" or \"y\""),
                ))
            }
        };
        if axes[a] {
            return Err(c.err(list.span(), format!("domain.periodic: `{name}` twice")));
        }
        axes[a] = true;
        let (lo, hi) = (dmin[a], dmax[a]);
        if hi - lo < 3.0 * h {
            return Err(c.err(
                list.span(),
                format!(
                    "domain.periodic: the domain is {} long along {name}, less than 3 support \
                     radii ({})",
                    hi - lo,
                    3.0 * h
                ),
            ));
        }
        let eps = 1e-9 * (hi - lo);
        for t in triangles {
            if let Some(p) = t
                .vertices
                .iter()
                .find(|p| p[a] < lo - eps || p[a] > hi + eps)
            {
                return Err(c.err(
                    list.span(),
                    format!(
                        "domain.periodic: the wall `{}` reaches across the periodic boundary \
                         along {name} (a vertex at ({}, {})); keep walls within the domain \
                         along a periodic axis, whose images the particles see",
                        solids[t.solid].name, p.x, p.y
                    ),
                ));
            }
        }
    }
    Ok(axes)
}

/// Validates the `[domain]` section: its corners.
fn domain(c: &Ctx, d: &DomainFile) -> Result<(P2, P2), SceneError> {
    let dmin = finite_pt(c, &d.min, "domain.min")?;
    let dmax = finite_pt(c, &d.max, "domain.max")?;
    if !(dmax.x > dmin.x && dmax.y > dmin.y) {
        return Err(c.err(
            d.max.span(),
            format!(
                "domain.max ({}, {}) must be above and to the right of domain.min ({}, {})",
                dmax.x, dmax.y, dmin.x, dmin.y
            ),
        ));
    }

    Ok((dmin, dmax))
}
