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

use std::fmt;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::{self, P2, V2};

/// The built-in scenes, by name, as shipped in `scenes/`.
pub const BUILTIN: &[(&str, &str)] = &[
    ("hydrostatic", include_str!("../../scenes/hydrostatic.toml")),
    ("dam-break", include_str!("../../scenes/dam-break.toml")),
    ("corner-30", include_str!("../../scenes/corner-30.toml")),
    ("corner-45", include_str!("../../scenes/corner-45.toml")),
    ("corner-60", include_str!("../../scenes/corner-60.toml")),
    ("corner-90", include_str!("../../scenes/corner-90.toml")),
    ("corner-120", include_str!("../../scenes/corner-120.toml")),
];

/// The built-in kernels, by their `integrals` names (docs/design.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum KernelChoice {
    /// `(1-q)⁴(1+4q)`
    Wendland2,
    /// `(1-q)⁶(1+6q+35/3 q²)`
    Wendland4,
    /// `(1-q)⁸(1+8q+25q²+32q³)`
    Wendland6,
    /// The cubic B-spline.
    Cubic,
    /// The quintic B-spline.
    Quintic,
    /// `(1-q²)³`
    Poly6,
}

impl KernelChoice {
    /// Every built-in kernel.
    pub const ALL: [KernelChoice; 6] = [
        KernelChoice::Wendland2,
        KernelChoice::Wendland4,
        KernelChoice::Wendland6,
        KernelChoice::Cubic,
        KernelChoice::Quintic,
        KernelChoice::Poly6,
    ];

    /// The kernel's name, as in scene files and `integrals`.
    pub fn name(self) -> &'static str {
        match self {
            KernelChoice::Wendland2 => "wendland2",
            KernelChoice::Wendland4 => "wendland4",
            KernelChoice::Wendland6 => "wendland6",
            KernelChoice::Cubic => "cubic",
            KernelChoice::Quintic => "quintic",
            KernelChoice::Poly6 => "poly6",
        }
    }

    /// Looks a kernel up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// How the pressure on the boundary is modelled (paper §VI).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryModel {
    /// One MLS pressure per triangle and particle, at the particle's closest point on the
    /// triangle (paper eq. 53): needs `M0` and `G0` only.
    MlsContact,
    /// MLS pressures at the triangle vertices, interpolated linearly with the barycentric gradient
    /// weights `Gᵢ` (paper eq. 52): needs the full set of weights.
    MlsBarycentric,
    /// The boundary pressure mirrors the particle's own, `p_b = pᵢ`: needs `M0` and `G0` only.
    Mirror,
}

impl BoundaryModel {
    /// Every model.
    pub const ALL: [BoundaryModel; 3] = [
        BoundaryModel::MlsContact,
        BoundaryModel::MlsBarycentric,
        BoundaryModel::Mirror,
    ];

    /// The model's name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryModel::MlsContact => "mls-contact",
            BoundaryModel::MlsBarycentric => "mls-barycentric",
            BoundaryModel::Mirror => "mirror",
        }
    }

    /// Looks a model up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

// ---------------------------------------------------------------------------------------------
// The file schema.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    domain: DomainFile,
    fluid: FluidFile,
    #[serde(default)]
    boundaries: Vec<BoundaryFile>,
    physics: PhysicsFile,
    #[serde(default)]
    solver: SolverFile,
    run: RunFile,
    dam_break: Option<DamBreakFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DomainFile {
    min: Spanned<[f64; 2]>,
    max: Spanned<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FluidFile {
    spacing: Spanned<f64>,
    quick_spacing: Option<Spanned<f64>>,
    #[serde(default = "default_density")]
    rest_density: Spanned<f64>,
    blocks: Spanned<Vec<BlockFile>>,
}

fn default_density() -> Spanned<f64> {
    Spanned::new(0..0, 1000.0)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BlockFile {
    min: Option<Spanned<[f64; 2]>>,
    max: Option<Spanned<[f64; 2]>>,
    polygon: Option<Spanned<Vec<[f64; 2]>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundaryFile {
    #[serde(default)]
    name: Option<String>,
    polygon: Option<Spanned<Vec<[f64; 2]>>>,
    triangles: Option<Spanned<Vec<[[f64; 2]; 3]>>>,
    max_edge: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhysicsFile {
    kernel: Spanned<String>,
    #[serde(default = "default_support")]
    support: Spanned<f64>,
    gravity: Spanned<[f64; 2]>,
    #[serde(default = "zero")]
    viscosity: Spanned<f64>,
    #[serde(default = "zero")]
    wall_friction: Spanned<f64>,
    boundary_model: Spanned<String>,
    #[serde(default = "d_tri")]
    triangle_size: Spanned<f64>,
    #[serde(default)]
    exact_integrals: bool,
}

fn d_tri() -> Spanned<f64> {
    Spanned::new(0..0, 1.0)
}

fn zero() -> Spanned<f64> {
    Spanned::new(0..0, 0.0)
}

fn default_support() -> Spanned<f64> {
    Spanned::new(0..0, 2.5)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SolverFile {
    #[serde(default = "d_cfl")]
    cfl: Spanned<f64>,
    #[serde(default = "d_dens")]
    density_tolerance: Spanned<f64>,
    #[serde(default = "d_div")]
    divergence_tolerance: Spanned<f64>,
    #[serde(default = "d_iter")]
    max_iterations: Spanned<i64>,
    #[serde(default = "d_relax")]
    relaxation: Spanned<f64>,
    #[serde(default = "zero")]
    momentum: Spanned<f64>,
    max_dt: Option<Spanned<f64>>,
}

fn d_relax() -> Spanned<f64> {
    Spanned::new(0..0, 0.7)
}

fn d_cfl() -> Spanned<f64> {
    Spanned::new(0..0, 0.4)
}
fn d_dens() -> Spanned<f64> {
    Spanned::new(0..0, 5e-4)
}
fn d_div() -> Spanned<f64> {
    Spanned::new(0..0, 1e-3)
}
fn d_iter() -> Spanned<i64> {
    Spanned::new(0..0, 100)
}

impl Default for SolverFile {
    fn default() -> Self {
        SolverFile {
            cfl: d_cfl(),
            density_tolerance: d_dens(),
            divergence_tolerance: d_div(),
            max_iterations: d_iter(),
            relaxation: d_relax(),
            momentum: zero(),
            max_dt: None,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunFile {
    end_time: Spanned<f64>,
    output_interval: Spanned<f64>,
    quick_end_time: Option<Spanned<f64>>,
    #[serde(default = "zero")]
    statistics_from: Spanned<f64>,
    #[serde(default = "zero")]
    settle_time: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DamBreakFile {
    a: Spanned<f64>,
    #[serde(default)]
    back_wall: f64,
    #[serde(default)]
    floor: f64,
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

/// Solver settings (DFSPH, Bender & Koschier 2015).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SolverParams {
    /// `Δt ≤ cfl · Δx / max|v|`.
    pub cfl: f64,
    /// Average density error `mean(max(ρ*−ρ₀, 0))/ρ₀` at which the density solver stops.
    pub density_tolerance: f64,
    /// Average `mean(max(Dρ/Dt, 0))·Δt/ρ₀` at which the divergence solver stops.
    pub divergence_tolerance: f64,
    /// Iteration cap of each solver.
    pub max_iterations: usize,
    /// Relaxation factor ω of the Jacobi pressure updates.
    pub relaxation: f64,
    /// Momentum β of the density solver's updates (heavy ball: each update adds
    /// `β (κᵏ − κᵏ⁻¹)`), in `[0, 1)`; speeds up the slow, smooth pressure modes of deep fluid.
    pub momentum: f64,
    /// Upper bound of the time step.
    pub max_dt: f64,
}

/// A boundary triangle with its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryTriangle {
    /// Counter-clockwise vertices.
    pub vertices: [P2; 3],
    /// Index of the boundary solid it belongs to.
    pub solid: usize,
}

/// Measurement settings of a dam break (Martin & Moyce normalisation, docs/design.md §4).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DamBreak {
    /// Column width `a`.
    pub a: f64,
    /// `x` of the back wall.
    pub back_wall: f64,
    /// `y` of the floor.
    pub floor: f64,
}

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
    /// Names of the boundary solids.
    pub solids: Vec<String>,
    /// Kernel.
    pub kernel: KernelChoice,
    /// `h / Δx`.
    pub support_factor: f64,
    /// Gravity.
    pub gravity: V2,
    /// Kinematic viscosity of paper eq. 57.
    pub viscosity: f64,
    /// Kinematic viscosity of the wall friction.
    pub wall_friction: f64,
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

        // Domain.
        let dmin = finite_pt(&c, &file.domain.min, "domain.min")?;
        let dmax = finite_pt(&c, &file.domain.max, "domain.max")?;
        if !(dmax.x > dmin.x && dmax.y > dmin.y) {
            return Err(c.err(
                file.domain.max.span(),
                format!(
                    "domain.max ({}, {}) must be above and to the right of domain.min ({}, {})",
                    dmax.x, dmax.y, dmin.x, dmin.y
                ),
            ));
        }

        // Fluid.
        let mut spacing = positive(&c, &file.fluid.spacing, "fluid.spacing")?;
        if ov.quick {
            if let Some(q) = &file.fluid.quick_spacing {
                spacing = positive(&c, q, "fluid.quick_spacing")?;
            } else {
                spacing *= 4.0;
            }
        }
        if let Some(s) = ov.spacing {
            if !(s.is_finite() && s > 0.0) {
                return Err(c.plain(format!("the spacing must be a positive number, got {s}")));
            }
            spacing = s;
        }
        let rest_density = positive(&c, &file.fluid.rest_density, "fluid.rest_density")?;

        // Physics.
        let kernel = match ov.kernel {
            Some(k) => k,
            None => KernelChoice::from_name(file.physics.kernel.get_ref()).ok_or_else(|| {
                c.err(
                    file.physics.kernel.span(),
                    format!(
                        "unknown kernel `{}`; the built-in kernels are {}",
                        file.physics.kernel.get_ref(),
                        KernelChoice::ALL.map(|k| k.name()).join(", ")
                    ),
                )
            })?,
        };
        let model = match ov.model {
            Some(m) => m,
            None => BoundaryModel::from_name(file.physics.boundary_model.get_ref()).ok_or_else(
                || {
                    c.err(
                        file.physics.boundary_model.span(),
                        format!(
                            "unknown boundary model `{}`; expected one of {}",
                            file.physics.boundary_model.get_ref(),
                            BoundaryModel::ALL.map(|k| k.name()).join(", ")
                        ),
                    )
                },
            )?,
        };
        let mut support_factor = positive(&c, &file.physics.support, "physics.support")?;
        if let Some(f) = ov.support {
            support_factor = f;
        }
        if !(1.0..=6.0).contains(&support_factor) {
            return Err(c.err(
                file.physics.support.span(),
                format!(
                    "physics.support (h / spacing) must be between 1 and 6, got {support_factor}"
                ),
            ));
        }
        let [gx, gy] = *file.physics.gravity.get_ref();
        if !(gx.is_finite() && gy.is_finite()) {
            return Err(c.err(file.physics.gravity.span(), "gravity must be finite"));
        }
        let viscosity = non_negative(&c, &file.physics.viscosity, "physics.viscosity")?;
        let wall_friction = non_negative(&c, &file.physics.wall_friction, "physics.wall_friction")?;

        // Run.
        let mut end_time = positive(&c, &file.run.end_time, "run.end_time")?;
        if ov.quick {
            if let Some(q) = &file.run.quick_end_time {
                end_time = positive(&c, q, "run.quick_end_time")?;
            }
        }
        if let Some(t) = ov.end_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(c.plain(format!("the end time must be positive, got {t}")));
            }
            end_time = t;
        }
        let output_interval = positive(&c, &file.run.output_interval, "run.output_interval")?;
        let statistics_from = non_negative(&c, &file.run.statistics_from, "run.statistics_from")?;
        let settle_time = non_negative(&c, &file.run.settle_time, "run.settle_time")?;
        if settle_time > 0.0 && statistics_from < settle_time {
            return Err(c.err(
                file.run.statistics_from.span(),
                format!(
                    "run.statistics_from ({statistics_from}) must not be before the end of the settling (run.settle_time = {settle_time})"
                ),
            ));
        }

        // Solver.
        let s = &file.solver;
        let cfl = positive(&c, &s.cfl, "solver.cfl")?;
        if cfl > 1.0 {
            return Err(c.err(
                s.cfl.span(),
                format!("solver.cfl must be at most 1, got {cfl}"),
            ));
        }
        let density_tolerance = positive(&c, &s.density_tolerance, "solver.density_tolerance")?;
        let divergence_tolerance =
            positive(&c, &s.divergence_tolerance, "solver.divergence_tolerance")?;
        let max_iterations = *s.max_iterations.get_ref();
        if !(2..=10_000).contains(&max_iterations) {
            return Err(c.err(
                s.max_iterations.span(),
                format!("solver.max_iterations must be between 2 and 10000, got {max_iterations}"),
            ));
        }

        let relaxation = positive(&c, &s.relaxation, "solver.relaxation")?;
        if relaxation > 1.0 {
            return Err(c.err(
                s.relaxation.span(),
                format!("solver.relaxation must be in (0, 1], got {relaxation}"),
            ));
        }

        let momentum = non_negative(&c, &s.momentum, "solver.momentum")?;
        if momentum >= 1.0 {
            return Err(c.err(
                s.momentum.span(),
                format!("solver.momentum must be in [0, 1), got {momentum}"),
            ));
        }

        let mut triangle_size = positive(&c, &file.physics.triangle_size, "physics.triangle_size")?;
        if let Some(t) = ov.triangle_size {
            triangle_size = t;
        }
        if !(0.2..=1e6).contains(&triangle_size) {
            return Err(c.err(
                file.physics.triangle_size.span(),
                format!(
                    "physics.triangle_size must be at least 0.2 (spacings), got {triangle_size}"
                ),
            ));
        }
        if model == BoundaryModel::MlsBarycentric && ov.triangle_size.is_none() {
            // The barycentric model needs triangles no larger than the spacing (paper §VII).
            triangle_size = triangle_size.min(1.0);
        }

        // Boundaries.
        let h = support_factor * spacing;
        let mut triangles = Vec::new();
        let mut solids = Vec::new();
        let mut rings: Vec<(usize, Vec<P2>, Range<usize>)> = Vec::new();
        for (bi, b) in file.boundaries.iter().enumerate() {
            let label = b
                .name
                .clone()
                .unwrap_or_else(|| format!("boundary {}", bi + 1));
            let what = format!("boundary `{label}`");
            let max_edge = match &b.max_edge {
                Some(m) => Some(positive(&c, m, &format!("{what}: max_edge"))?),
                // By default triangles of `triangle_size` spacings: the barycentric model
                // needs them no larger than the spacing (paper §VII), and MLS contact
                // pressures need several triangles per support to carry a pressure gradient
                // along a wall.
                None => Some(triangle_size * spacing),
            };
            match (&b.polygon, &b.triangles) {
                (Some(poly), None) => {
                    let ring = closed_ring(&c, poly, &format!("{what}: polygon"))?;
                    let tris = geometry::triangulate_ring(&ring, max_edge)
                        .map_err(|e| c.err(poly.span(), format!("{what}: {e}")))?;
                    triangles.extend(tris.into_iter().map(|v| BoundaryTriangle {
                        vertices: v,
                        solid: bi,
                    }));
                    rings.push((bi, ring, poly.span()));
                }
                (None, Some(tris)) => {
                    if tris.get_ref().is_empty() {
                        return Err(c.err(tris.span(), format!("{what}: no triangles given")));
                    }
                    for (ti, t) in tris.get_ref().iter().enumerate() {
                        let v = t.map(|p| P2::new(p[0], p[1]));
                        if v.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                            return Err(c.err(
                                tris.span(),
                                format!("{what}: triangle {ti} has a non-finite coordinate"),
                            ));
                        }
                        let a2 = geometry::orient(v[0], v[1], v[2]);
                        if a2 == 0.0 {
                            return Err(
                                c.err(tris.span(), format!("{what}: triangle {ti} has zero area"))
                            );
                        }
                        let v = if a2 < 0.0 { [v[0], v[2], v[1]] } else { v };
                        triangles.push(BoundaryTriangle {
                            vertices: v,
                            solid: bi,
                        });
                    }
                }
                _ => {
                    let span = b
                        .polygon
                        .as_ref()
                        .map(|p| p.span())
                        .or_else(|| b.triangles.as_ref().map(|t| t.span()))
                        .unwrap_or(0..0);
                    return Err(c.err(
                        span,
                        format!("{what} needs exactly one of `polygon` or `triangles`"),
                    ));
                }
            }
            solids.push(label);
        }
        // Boundary polygons must not overlap each other.
        for (i, (bi, ri, _)) in rings.iter().enumerate() {
            for (bj, rj, span) in rings.iter().skip(i + 1) {
                if rings_overlap(ri, rj) {
                    return Err(c.err(
                        span.clone(),
                        format!(
                            "boundaries `{}` and `{}` overlap; boundary solids must not overlap",
                            solids[*bi], solids[*bj]
                        ),
                    ));
                }
            }
        }

        // Fluid particles.
        let mut particles = Vec::new();
        let mut block_of = Vec::new();
        let mut block_spans = Vec::new();
        for (k, b) in file.fluid.blocks.get_ref().iter().enumerate() {
            let what = format!("fluid block {}", k + 1);
            let (pts, span) = match (&b.min, &b.max, &b.polygon) {
                (Some(mn), Some(mx), None) => {
                    let lo = finite_pt(&c, mn, &format!("{what}: min"))?;
                    let hi = finite_pt(&c, mx, &format!("{what}: max"))?;
                    if !(hi.x > lo.x && hi.y > lo.y) {
                        return Err(c.err(
                            mx.span(),
                            format!("{what}: max must be above and to the right of min"),
                        ));
                    }
                    (
                        lattice_rect(lo, hi, spacing),
                        mn.span().start..mx.span().end,
                    )
                }
                (None, None, Some(poly)) => {
                    let ring = closed_ring(&c, poly, &format!("{what}: polygon"))?;
                    (lattice_ring(&ring, spacing), poly.span())
                }
                _ => {
                    return Err(c.err(
                        file.fluid.blocks.span(),
                        format!("{what} needs either `min` and `max` or `polygon`"),
                    ))
                }
            };
            if pts.is_empty() {
                return Err(c.err(
                    span,
                    format!("{what} is smaller than the particle spacing {spacing}: it holds no particle"),
                ));
            }
            if particles.len() + pts.len() > 20_000_000 {
                return Err(c.err(span, "more than 20 million particles: use a larger spacing"));
            }
            block_of.extend(std::iter::repeat_n(k, pts.len()));
            particles.extend(pts);
            block_spans.push(span);
        }
        if particles.is_empty() {
            return Err(c.err(file.fluid.blocks.span(), "the scene has no fluid"));
        }
        // Fluid inside the domain.
        for (p, &k) in particles.iter().zip(&block_of) {
            if p.x < dmin.x || p.y < dmin.y || p.x > dmax.x || p.y > dmax.y {
                return Err(c.err(
                    block_spans[k].clone(),
                    format!(
                        "fluid block {} reaches outside the domain: particle at ({:.6}, {:.6})",
                        k + 1,
                        p.x,
                        p.y
                    ),
                ));
            }
        }
        // Blocks must not overlap each other.
        if let Some((i, j)) = overlapping_pair(&particles, 0.5 * spacing) {
            let (bi, bj) = (block_of[i], block_of[j]);
            return Err(c.err(
                block_spans[bi.max(bj)].clone(),
                format!(
                    "fluid blocks {} and {} overlap near ({:.6}, {:.6})",
                    bi.min(bj) + 1,
                    bi.max(bj) + 1,
                    particles[i].x,
                    particles[i].y
                ),
            ));
        }
        // Fluid must not overlap a wall.
        if let Some((pi, ti)) = fluid_in_wall(&particles, &triangles, spacing) {
            let k = block_of[pi];
            let p = particles[pi];
            return Err(c.err(
                block_spans[k].clone(),
                format!(
                    "fluid block {} overlaps the wall `{}`: the particle at ({:.6}, {:.6}) is inside it (or closer than a quarter spacing)",
                    k + 1,
                    solids[triangles[ti].solid],
                    p.x,
                    p.y
                ),
            ));
        }

        let max_dt = match &s.max_dt {
            Some(m) => positive(&c, m, "solver.max_dt")?,
            None => {
                // A velocity scale from the fluid height: free fall over it.
                let (lo, hi) = geometry::bbox(&particles);
                let g = (gx * gx + gy * gy).sqrt();
                let height = (hi.y - lo.y).max(hi.x - lo.x).max(spacing);
                let v = (2.0 * g * height).sqrt().max(1e-3);
                cfl * spacing / v
            }
        };
        let dam_break = match &file.dam_break {
            Some(d) => Some(DamBreak {
                a: positive(&c, &d.a, "dam_break.a")?,
                back_wall: d.back_wall,
                floor: d.floor,
            }),
            None => None,
        };
        let _ = h;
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
            kernel,
            support_factor,
            gravity: V2::new(gx, gy),
            viscosity,
            wall_friction,
            model,
            exact_integrals: file.physics.exact_integrals,
            solver: SolverParams {
                cfl,
                density_tolerance,
                divergence_tolerance,
                max_iterations: max_iterations as usize,
                relaxation,
                momentum,
                max_dt,
            },
            end_time,
            output_interval,
            statistics_from,
            settle_time,
            dam_break,
        })
    }
}

/// A square lattice filling `[lo, hi]`, the first row and column half a spacing inside.
fn lattice_rect(lo: P2, hi: P2, dx: f64) -> Vec<P2> {
    let nx = ((hi.x - lo.x) / dx + 1e-9).floor() as usize;
    let ny = ((hi.y - lo.y) / dx + 1e-9).floor() as usize;
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            out.push(P2::new(
                lo.x + (i as f64 + 0.5) * dx,
                lo.y + (j as f64 + 0.5) * dx,
            ));
        }
    }
    out
}

/// The lattice points of the polygon's bounding box that lie inside it.
fn lattice_ring(ring: &[P2], dx: f64) -> Vec<P2> {
    let (lo, hi) = geometry::bbox(ring);
    lattice_rect(lo, hi, dx)
        .into_iter()
        .filter(|p| geometry::point_in_ring(*p, ring))
        .collect()
}

fn rings_overlap(a: &[P2], b: &[P2]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if geometry::segments_cross_properly(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb]) {
                return true;
            }
        }
    }
    let strictly_inside = |p: P2, ring: &[P2]| {
        geometry::point_in_ring(p, ring)
            && (0..ring.len())
                .all(|k| geometry::segment_distance(p, ring[k], ring[(k + 1) % ring.len()]) > 0.0)
    };
    a.iter().any(|p| strictly_inside(*p, b)) || b.iter().any(|p| strictly_inside(*p, a))
}

/// A pair of particles closer than `r`, if any (hash grid).
fn overlapping_pair(pts: &[P2], r: f64) -> Option<(usize, usize)> {
    use std::collections::HashMap;
    let cell = |p: &P2| ((p.x / r).floor() as i64, (p.y / r).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        let (cx, cy) = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(list) = grid.get(&(cx + dx, cy + dy)) {
                    for &j in list {
                        if (pts[j] - p).norm() < r {
                            return Some((j, i));
                        }
                    }
                }
            }
        }
        grid.entry((cx, cy)).or_default().push(i);
    }
    None
}

/// A particle inside (or within a quarter spacing of) a boundary triangle, if any.
fn fluid_in_wall(pts: &[P2], tris: &[BoundaryTriangle], dx: f64) -> Option<(usize, usize)> {
    use std::collections::HashMap;
    let cs = dx * 4.0;
    let cell = |p: &P2| ((p.x / cs).floor() as i64, (p.y / cs).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i);
    }
    let margin = 0.25 * dx;
    for (ti, t) in tris.iter().enumerate() {
        let (lo, hi) = geometry::bbox(&t.vertices);
        let (x0, y0) = cell(&P2::new(lo.x - margin, lo.y - margin));
        let (x1, y1) = cell(&P2::new(hi.x + margin, hi.y + margin));
        if (x1 - x0 + 1) * (y1 - y0 + 1) > grid.len() as i64 * 4 {
            // A huge triangle: test every particle.
            if let Some(pi) = pts
                .iter()
                .position(|p| geometry::triangle_distance(*p, &t.vertices) < margin)
            {
                return Some((pi, ti));
            }
            continue;
        }
        for cx in x0..=x1 {
            for cy in y0..=y1 {
                if let Some(list) = grid.get(&(cx, cy)) {
                    for &pi in list {
                        if geometry::triangle_distance(pts[pi], &t.vertices) < margin {
                            return Some((pi, ti));
                        }
                    }
                }
            }
        }
    }
    None
}
