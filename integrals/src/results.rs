//! The result types of the entry points, and the choice of arithmetic: what every layer of
//! the runtime (the fast path's lanes, the entry points, the batch and mesh entry points, the
//! Gaussian) hands back.

use crate::math::{Real, Vector};

/// All integrals of one particle against one triangle: barycentric value and gradient weights.
///
/// # Formula
/// ```text
/// Vᵢ = ∫_T λᵢ(x') W(x − x', h) dx'        (dimensionless)
/// Gᵢ = ∫_T λᵢ(x') ∇ₓW(x − x', h) dx'      (units 1/h)
/// M0 = Σ Vᵢ,  G0 = Σ Gᵢ
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleIntegrals {
    pub(crate) v: [Real; 3],
    pub(crate) g: [Vector; 3],
    pub(crate) m0: Real,
    pub(crate) g0: Vector,
}

impl TriangleIntegrals {
    /// The value weights `Vᵢ = ∫_T λᵢ W`, one per vertex as given.
    pub fn value_weights(&self) -> [Real; 3] {
        self.v
    }
    /// The gradient weights `Gᵢ = ∫_T λᵢ ∇ₓW`, one per vertex as given.
    pub fn gradient_weights(&self) -> [Vector; 3] {
        self.g
    }
    /// `M0 = ∫_T W = Σ Vᵢ`.
    pub fn value(&self) -> Real {
        self.m0
    }
    /// `G0 = ∫_T ∇ₓW = Σ Gᵢ`.
    pub fn gradient(&self) -> Vector {
        self.g0
    }
    /// `Σ Aᵢ Vᵢ`: the integral of the linear field with vertex values `a` against `W`.
    pub fn field_value(&self, a: [Real; 3]) -> Real {
        a[0] * self.v[0] + a[1] * self.v[1] + a[2] * self.v[2]
    }
    /// `Σ Aᵢ Gᵢ`: the integral of the linear field with vertex values `a` against `∇ₓW`.
    pub fn field_gradient(&self, a: [Real; 3]) -> Vector {
        self.g[0] * a[0] + self.g[1] * a[1] + self.g[2] * a[2]
    }

    /// From its parts (for kernels outside the [`Kernel`] trait, such as the Gaussian).
    pub(crate) fn from_parts(v: [Real; 3], g: [Vector; 3], m0: Real, g0: Vector) -> Self {
        TriangleIntegrals { v, g, m0, g0 }
    }

    /// Whether every component is finite. (Any NaN or infinity makes the sum non-finite; a sum
    /// that overflows from finite components says "no" too, which only sends the pair down the
    /// general path.)
    #[inline]
    pub(crate) fn is_finite(&self) -> bool {
        let g = self
            .g
            .iter()
            .fold(self.g0.x + self.g0.y, |s, g| s + (g.x + g.y));
        (self.v[0] + self.v[1] + self.v[2] + g).is_finite()
    }

    #[inline]
    pub(crate) fn zero() -> Self {
        TriangleIntegrals {
            v: [0.0; 3],
            g: [Vector::zeros(); 3],
            m0: 0.0,
            g0: Vector::zeros(),
        }
    }
}

/// `M0 = ∫_T W` and `G0 = ∫_T ∇ₓW`: what a constant field over the triangle needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueGradient {
    /// `M0 = ∫_T W(x − x', h) dx'`.
    pub value: Real,
    /// `G0 = ∫_T ∇ₓW(x − x', h) dx'` (units 1/h).
    pub gradient: Vector,
}

/// How the closed forms are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Double-double throughout, rounded once at the end: right to the last digit on the
    /// ordinary cases (see `docs/accuracy.md`). The default. For every built-in the fast
    /// path's chords with every quantity in double-double (the kernels of one piece, and the
    /// B-splines as one-zone parts: 18× to 34× cheaper than the general path; four pairs in
    /// lanes in the batch entry points for the kernels of one piece), with the general path
    /// for what they leave (small elements, slivers, a particle on an edge's line, results
    /// below ~1e-16).
    #[default]
    Exact,
    /// Plain `f64` (`crate::fast`: one recurrence per edge piece on the monomial
    /// coefficients of `Φ`, in SIMD lanes; for kernels of one piece only the chords inside
    /// the support), far cheaper (`docs/speed-vs-error.md` measures how much). Absolute error
    /// within a small multiple of
    /// [`fast_error_scale`](crate::fast_error_scale) (from 1.5e-15 for `poly6` to 2.6e-12 for
    /// `wendland6`; more for the barycentric weights of thin triangles); small elements and slivers still
    /// take the double-double direct forms. Enough for a simulation, not for a reference.
    Fast,
}
