//! The built-in kernels (docs/design.md §1), each declared with [`crate::kernel!`], and
//! [`BuiltIn`], their run-time selection by name.
//!
//! File names follow the kernels' usual names (`wendland_c2.rs` declares `Wendland2`, whose
//! command-line name is `wendland2`).

mod choice;
mod cubic_spline;
pub mod gaussian;
pub use gaussian::Gaussian;
mod poly6;
mod quintic_spline;
mod wendland_c2;
mod wendland_c4;
mod wendland_c6;

pub use choice::KernelChoice;
pub use cubic_spline::Cubic;
pub use poly6::{Poly6, Poly6Laplacian};
pub use quintic_spline::Quintic;
pub use wendland_c2::{Wendland2, Wendland2Laplacian};
pub use wendland_c4::{Wendland4, Wendland4Laplacian};
pub use wendland_c6::{Wendland6, Wendland6Laplacian};

use crate::kernel::{Kernel, KernelInfo, Laplacian};
use crate::math::{Point, Real};
use crate::{IntegralError, Pair, Precision, Triangle, TriangleIntegrals};

/// A built-in kernel chosen at run time (CLI, scene files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuiltIn {
    /// [`Wendland2`].
    Wendland2,
    /// [`Wendland4`].
    Wendland4,
    /// [`Wendland6`].
    Wendland6,
    /// [`Cubic`].
    Cubic,
    /// [`Quintic`].
    Quintic,
    /// [`Poly6`].
    Poly6,
}

/// Calls `$body` with `$k` bound to the kernel type of a [`BuiltIn`] value.
#[macro_export]
macro_rules! with_builtin {
    ($kernel:expr, $k:ident => $body:expr) => {
        match $kernel {
            $crate::kernels::BuiltIn::Wendland2 => {
                type $k = $crate::kernels::Wendland2;
                $body
            }
            $crate::kernels::BuiltIn::Wendland4 => {
                type $k = $crate::kernels::Wendland4;
                $body
            }
            $crate::kernels::BuiltIn::Wendland6 => {
                type $k = $crate::kernels::Wendland6;
                $body
            }
            $crate::kernels::BuiltIn::Cubic => {
                type $k = $crate::kernels::Cubic;
                $body
            }
            $crate::kernels::BuiltIn::Quintic => {
                type $k = $crate::kernels::Quintic;
                $body
            }
            $crate::kernels::BuiltIn::Poly6 => {
                type $k = $crate::kernels::Poly6;
                $body
            }
        }
    };
}

impl BuiltIn {
    /// All built-in kernels, in the order of the table of docs/design.md §1.
    pub const ALL: [BuiltIn; 6] = [
        BuiltIn::Wendland2,
        BuiltIn::Wendland4,
        BuiltIn::Wendland6,
        BuiltIn::Cubic,
        BuiltIn::Quintic,
        BuiltIn::Poly6,
    ];

    /// The kernel called `name` (`"wendland4"`, …), if any.
    pub fn from_name(name: &str) -> Option<BuiltIn> {
        BuiltIn::ALL.into_iter().find(|k| k.info().name == name)
    }

    /// Name, normalisation and pieces.
    pub fn info(self) -> KernelInfo {
        with_builtin!(self, K => K::INFO)
    }

    /// The Laplacian twin of the kernel ([`Laplacian`]) for a kernel chosen at run time: the
    /// Wendland functions and `poly6`; `None` for the B-splines.
    pub fn laplacian(self) -> Option<LaplacianWeights> {
        match self {
            BuiltIn::Wendland2 => Some(LaplacianWeights::of::<Wendland2>()),
            BuiltIn::Wendland4 => Some(LaplacianWeights::of::<Wendland4>()),
            BuiltIn::Wendland6 => Some(LaplacianWeights::of::<Wendland6>()),
            BuiltIn::Poly6 => Some(LaplacianWeights::of::<Poly6>()),
            BuiltIn::Cubic | BuiltIn::Quintic => None,
        }
    }

    /// The names of all built-in kernels, comma-separated (for error messages).
    pub fn names() -> String {
        BuiltIn::ALL.map(|k| k.info().name).join(", ")
    }
}

/// The SPH Laplacian's weight `F(r) = −w'(q)/(q h⁴)` of a kernel with a [`Laplacian`] twin, and
/// its triangle integrals, for a kernel chosen at run time: `F = scale/h² · W_ψ(r, h)`, so
/// `∫_T F = scale/h² · M0_ψ` and `∫_T λᵢ F = scale/h² · Vᵢ_ψ` from the twin's closed forms.
///
/// # Example
/// ```
/// use integrals::kernels::BuiltIn;
/// use integrals::{Precision, Triangle};
/// use nalgebra::Point2;
/// let lap = BuiltIn::Wendland4.laplacian().unwrap();
/// let tri = Triangle::new(Point2::new(0.0, -1.0), Point2::new(1.0, -1.0), Point2::new(0.0, 0.0));
/// let (x, h) = (Point2::new(0.1, 0.1), 0.5);
/// let r = lap.integrate(&tri, x, h, Precision::Exact).unwrap();
/// // The twin's M0 scaled: the integral of F over the triangle (1/h² units), and its split.
/// let f0 = lap.scale * r.value() / (h * h);
/// let fk: f64 = r.value_weights().iter().sum::<f64>() * lap.scale / (h * h);
/// assert!(f0 > 0.0 && (f0 - fk).abs() <= 1e-14 * f0);
/// let f = lap.weight(0.5 * h, h);
/// assert!((f - lap.scale * (lap.twin_w)(0.5) / h.powi(4)).abs() <= 1e-15 * f);
/// ```
#[derive(Clone, Copy)]
pub struct LaplacianWeights {
    /// `C/C_ψ` ([`Laplacian::TWIN_SCALE`]).
    pub scale: Real,
    /// The twin's `w_ψ(q)` on unit support.
    pub twin_w: fn(Real) -> Real,
    integrate: fn(&Triangle, Point, Real, Precision) -> Result<TriangleIntegrals, IntegralError>,
    integrate_many: fn(&[Pair], Precision, &mut Vec<PairResult>),
}

/// One pair's result from the batch entry points.
type PairResult = Result<TriangleIntegrals, IntegralError>;

impl core::fmt::Debug for LaplacianWeights {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("LaplacianWeights")
            .field("scale", &self.scale)
            .finish_non_exhaustive()
    }
}

impl LaplacianWeights {
    /// The twin of `K`.
    pub fn of<K: Laplacian>() -> LaplacianWeights {
        LaplacianWeights {
            scale: K::TWIN_SCALE,
            twin_w: K::Twin::w,
            integrate: crate::integrate_with::<K::Twin>,
            integrate_many: crate::integrate_many::<K::Twin>,
        }
    }

    /// `F(r) = −w'(q)/(q h⁴) = scale · w_ψ(r/h) / h⁴` (zero for `r ≥ h`).
    #[inline]
    pub fn weight(&self, r: Real, h: Real) -> Real {
        let ih2 = 1.0 / (h * h);
        self.scale * (self.twin_w)(r / h) * ih2 * ih2
    }

    /// The twin's integrals over one triangle ([`crate::integrate_with`]).
    pub fn integrate(
        &self,
        tri: &Triangle,
        x: Point,
        h: Real,
        precision: Precision,
    ) -> Result<TriangleIntegrals, IntegralError> {
        (self.integrate)(tri, x, h, precision)
    }

    /// The twin's integrals over many pairs ([`crate::integrate_many`]).
    pub fn integrate_many(&self, pairs: &[Pair], precision: Precision, out: &mut Vec<PairResult>) {
        (self.integrate_many)(pairs, precision, out)
    }
}
