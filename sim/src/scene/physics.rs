//! The `[physics]` section: the kernel, the boundary pressure model, the support radius, gravity,
//! viscosity and wall friction (the triangle size is the solids' business: `solids.rs`).

use serde::Deserialize;
use toml::Spanned;

use crate::geometry::V2;
use integrals::kernels::BuiltIn;
pub use integrals::kernels::KernelChoice;

use super::{non_negative, positive, zero, Ctx, Overrides, SceneError};

/// Why the kernel `name` (a Gaussian) cannot run: the one wording of that error.
pub fn not_compact(name: &str) -> String {
    format!(
        "kernel `{name}`: the simulator needs a compact kernel ({}); the Gaussian has no support",
        BuiltIn::names()
    )
}

/// The kernel named `name` in a scene file or on the command line: a built-in compact kernel,
/// chosen through the library's [`KernelChoice`] (the type the `integrals` command line and
/// report share); the Gaussian is refused, since the neighbour search needs a support.
pub fn scene_kernel(name: &str) -> Result<KernelChoice, String> {
    match KernelChoice::from_name(name) {
        Ok(k @ KernelChoice::Compact(_)) => Ok(k),
        Ok(KernelChoice::Gaussian(_)) => Err(not_compact(name)),
        Err(_) => Err(format!(
            "unknown kernel `{name}`; the built-in kernels are {}",
            BuiltIn::names()
        )),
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

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PhysicsFile {
    pub kernel: Spanned<String>,
    #[serde(default = "default_support")]
    pub support: Spanned<f64>,
    pub gravity: Spanned<[f64; 2]>,
    /// An acceleration added to gravity (a body force driving a channel flow).
    pub body_force: Option<Spanned<[f64; 2]>>,
    #[serde(default = "zero")]
    pub viscosity: Spanned<f64>,
    #[serde(default = "zero")]
    pub wall_friction: Spanned<f64>,
    /// `"no-slip"`: the exact viscous wall term (`forces/no_slip.rs`) instead of the friction.
    pub viscous_walls: Option<Spanned<String>>,
    pub boundary_model: Spanned<String>,
    #[serde(default = "d_tri")]
    pub triangle_size: Spanned<f64>,
    #[serde(default)]
    pub exact_integrals: bool,
}

fn d_tri() -> Spanned<f64> {
    Spanned::new(0..0, 1.0)
}

fn default_support() -> Spanned<f64> {
    Spanned::new(0..0, 2.5)
}

/// The validated `[physics]` section (but the triangle size).
pub(super) struct Physics {
    pub kernel: KernelChoice,
    pub model: BoundaryModel,
    pub support_factor: f64,
    pub gravity: V2,
    pub body_force: V2,
    pub viscosity: f64,
    pub wall_friction: f64,
    pub no_slip: bool,
}

/// Validates the `[physics]` section (but the triangle size), with the overrides.
pub(super) fn physics(c: &Ctx, file: &PhysicsFile, ov: &Overrides) -> Result<Physics, SceneError> {
    let kernel = match ov.kernel {
        Some(k) => k,
        None => scene_kernel(file.kernel.get_ref()).map_err(|e| c.err(file.kernel.span(), e))?,
    };
    let model = match ov.model {
        Some(m) => m,
        None => BoundaryModel::from_name(file.boundary_model.get_ref()).ok_or_else(|| {
            c.err(
                file.boundary_model.span(),
                format!(
                    "unknown boundary model `{}`; expected one of {}",
                    file.boundary_model.get_ref(),
                    BoundaryModel::ALL.map(|k| k.name()).join(", ")
                ),
            )
        })?,
    };
    let mut support_factor = positive(c, &file.support, "physics.support")?;
    if let Some(f) = ov.support {
        support_factor = f;
    }
    if !(1.0..=6.0).contains(&support_factor) {
        return Err(c.err(
            file.support.span(),
            format!("physics.support (h / spacing) must be between 1 and 6, got {support_factor}"),
        ));
    }
    let [gx, gy] = *file.gravity.get_ref();
    if !(gx.is_finite() && gy.is_finite()) {
        return Err(c.err(file.gravity.span(), "gravity must be finite"));
    }
    let body_force = match &file.body_force {
        None => V2::zeros(),
        Some(f) => {
            let [fx, fy] = *f.get_ref();
            if !(fx.is_finite() && fy.is_finite()) {
                return Err(c.err(f.span(), "physics.body_force must be finite"));
            }
            V2::new(fx, fy)
        }
    };
    let viscosity = non_negative(c, &file.viscosity, "physics.viscosity")?;
    let wall_friction = non_negative(c, &file.wall_friction, "physics.wall_friction")?;
    let no_slip = match &file.viscous_walls {
        None => false,
        Some(v) => {
            if v.get_ref() != "no-slip" {
                return Err(c.err(
                    v.span(),
                    format!(
                        "unknown physics.viscous_walls `{}`; expected \"no-slip\" (or leave it \
                         out for the wall friction of physics.wall_friction)",
                        v.get_ref()
                    ),
                ));
            }
            if viscosity <= 0.0 {
                return Err(c.err(
                    v.span(),
                    "physics.viscous_walls = \"no-slip\" needs a physics.viscosity > 0",
                ));
            }
            if wall_friction > 0.0 {
                return Err(c.err(
                    file.wall_friction.span(),
                    "physics.wall_friction and physics.viscous_walls = \"no-slip\" are two \
                     models of the same wall term: choose one",
                ));
            }
            let twin = match kernel {
                KernelChoice::Compact(k) => k.laplacian().is_some(),
                KernelChoice::Gaussian(_) => false,
            };
            if !twin {
                return Err(c.err(
                    v.span(),
                    format!(
                        "physics.viscous_walls = \"no-slip\" needs a kernel whose k'(q)/q is a \
                         polynomial (its Laplacian twin: wendland2, wendland4, wendland6, poly6); \
                         the kernel is {}",
                        kernel.name()
                    ),
                ));
            }
            true
        }
    };

    Ok(Physics {
        kernel,
        model,
        support_factor,
        gravity: V2::new(gx, gy),
        body_force,
        viscosity,
        wall_friction,
        no_slip,
    })
}
