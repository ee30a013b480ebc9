//! The [`Kernel`] trait: what the `kernel!` macro generates for each declared kernel.
//!
//! # Zones and edge antiderivatives
//!
//! With the particle at the origin and unit support, the radial axis is cut into *zones*: zone
//! `j < PIECES` is the annulus `BREAKPOINTS[j-1] ≤ r ≤ BREAKPOINTS[j]` (with `BREAKPOINTS[-1] = 0`,
//! and `BREAKPOINTS[PIECES-1] = 1`), and zone `PIECES` is everything outside the support.
//! In each zone the radial antiderivative `Φ_P(R) = ∫₀ᴿ f_P(r) r dr` of each primitive
//! `P ∈ {M0, M1, G0, G1}` (docs/design.md §1–2) is one polynomial in `R` (a constant outside).
//!
//! For an edge in its own frame (signed distance `d`, coordinate `s` along it,
//! `ρ = √(d² + s²)`), the edge integrand `(d/ρ²)·Y(û)·Φ_P(ρ)` has the closed-form
//! antiderivative `A(s, d, ρ) + T(d)·atan(s/d) + L(d)·ln(s + ρ)` in each zone.
//! The `*_alg` functions evaluate the algebraic part `A` at one end of a sub-interval; the
//! `*_trans` functions give the coefficients `[T(d), L(d)]` (functions of `d` only), which the
//! runtime multiplies by carefully computed *differences* of `atan` and `ln`.
//! Vector components are `(ν, e)` (edge normal, edge direction); the tensor `G1` gives
//! `(νν, νe, ee)`.

use crate::math::Real;
use crate::scalar::Scalar;

/// Static description of a declared kernel (CLI, docs, JSON).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelInfo {
    /// Lower-case name used by the CLI, e.g. `"wendland4"`.
    pub name: &'static str,
    /// The exact normalisation `C`, e.g. `"9/π"`.
    pub normalization: &'static str,
    /// `C` rounded once to the nearest `f64`.
    pub normalization_f64: Real,
    /// The pieces as declared.
    pub pieces: &'static [PieceInfo],
}

/// One declared piece of a kernel shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PieceInfo {
    /// Left end, exact text (`"0"`, `"1/2"`).
    pub from: &'static str,
    /// Right end, exact text.
    pub to: &'static str,
    /// `k(q)` on this piece as declared.
    pub k: &'static str,
    /// `k(q)` expanded in monomials, exact.
    pub expanded: &'static str,
}

/// Seals [`Kernel`]: only the `kernel!` macro implements it (generated code names it through
/// the hidden `__private` module).
pub trait Sealed {}

/// A compact, piecewise-polynomial SPH kernel with closed-form triangle integrals.
///
/// Implemented by the [`kernel!`](crate::kernel!) macro, and sealed: its closed-form machinery
/// (the zone tables and edge antiderivatives the runtime evaluates) is hidden. What a user
/// reads is [`Kernel::INFO`] (name, normalisation, pieces) and the shape [`Kernel::w`],
/// [`Kernel::dw`].
///
/// # Example
/// ```
/// use integrals::{kernels::Wendland4, Kernel};
/// assert_eq!(Wendland4::INFO.name, "wendland4");
/// assert_eq!(Wendland4::w(1.0), 0.0);
/// assert!(Wendland4::w(0.0) > 0.0 && Wendland4::dw(0.5) < 0.0);
/// ```
pub trait Kernel: Sealed + Copy + Default + core::fmt::Debug + Send + Sync + 'static {
    /// Name, normalisation, pieces.
    const INFO: KernelInfo;
    #[doc(hidden)]
    /// Outer radius of each zone inside the support (ascending, the last is `1`).
    const BREAKPOINTS: &'static [Real];
    #[doc(hidden)]
    /// The rounding errors of [`Kernel::BREAKPOINTS`] (`1/3 = hi + lo`), for double-double use.
    const BREAKPOINTS_LO: &'static [Real];
    #[doc(hidden)]
    /// `Φ_P(1)` for `P = M0, M1, G0, G1` (the outside-zone constants).
    const PHI_ONE: [Real; 4];
    #[doc(hidden)]
    /// `π·Φ_G1(1)`: the whole support disc has `G1 = G1_DISC · I` (a rational, rounded once).
    const G1_DISC: Real;
    #[doc(hidden)]
    /// `[Φ_M0, Φ_M1, Φ_G0, Φ_G1]` per zone (the outside zone last) as monomial coefficients in
    /// `ρ` (index = power), each rounded once to `f64`: the input of the plain-`f64` evaluator
    /// (`Precision::Fast`).
    const PHI_POLY: &'static [[&'static [Real]; 4]];
    /// The rounding errors of `PHI_POLY`'s `Φ_M0` rows (`hi + lo` to about 106 bits).
    const PHI_POLY_LO: &'static [&'static [Real]];

    /// `w(q) = C·k(q)` on unit support (zero for `q ≥ 1`).
    fn w(q: Real) -> Real;
    /// `w'(q) = C·k'(q)` on unit support (zero for `q ≥ 1`).
    fn dw(q: Real) -> Real;

    #[doc(hidden)]
    /// `[w, w'](q)` in `zone` (zero in the outside zone), in any [`Scalar`].
    fn shape<T: Scalar>(zone: usize, q: T) -> [T; 2];
    #[doc(hidden)]
    /// `[Φ_M0, Φ_M1, Φ_G0, Φ_G1](ρ)` in `zone` (for the Gauss–Legendre path of short edge pieces).
    fn phi<T: Scalar>(zone: usize, rho: T) -> [T; 4];
    #[doc(hidden)]
    /// Algebraic part of the `M0` edge antiderivative in `zone`.
    fn m0_alg<T: Scalar>(zone: usize, s: T, d: T, rho: T) -> T;
    #[doc(hidden)]
    /// Transcendental coefficients `[atan, ln]` of the `M0` edge antiderivative in `zone`.
    fn m0_trans<T: Scalar>(zone: usize, d: T) -> [T; 2];
    #[doc(hidden)]
    /// Algebraic part of the `M1` edge antiderivative, components `(ν, e)`.
    fn m1_alg<T: Scalar>(zone: usize, s: T, d: T, rho: T) -> [T; 2];
    #[doc(hidden)]
    /// Transcendental coefficients of `M1`, components `(ν, e)`.
    fn m1_trans<T: Scalar>(zone: usize, d: T) -> [[T; 2]; 2];
    #[doc(hidden)]
    /// Algebraic part of the `G0` edge antiderivative, components `(ν, e)`.
    fn g0_alg<T: Scalar>(zone: usize, s: T, d: T, rho: T) -> [T; 2];
    #[doc(hidden)]
    /// Transcendental coefficients of `G0`, components `(ν, e)`.
    fn g0_trans<T: Scalar>(zone: usize, d: T) -> [[T; 2]; 2];
    #[doc(hidden)]
    /// Algebraic part of the `G1` edge antiderivative, components `(νν, νe, ee)`.
    fn g1_alg<T: Scalar>(zone: usize, s: T, d: T, rho: T) -> [T; 3];
    #[doc(hidden)]
    /// Transcendental coefficients of `G1`, components `(νν, νe, ee)`.
    fn g1_trans<T: Scalar>(zone: usize, d: T) -> [[T; 2]; 3];
}

/// A kernel whose viscous weight `−k'(q)/q` is itself a polynomial kernel, its *Laplacian
/// twin* [`Laplacian::Twin`], derived by the engine (`#[kernel(laplacian = Name)]` on the
/// declaration; the Wendland functions and `poly6` among the built-ins; the B-splines have
/// none: `k'(q)/q` is not a polynomial on their outer pieces).
///
/// The SPH Laplacian `∇²f(x) ≈ 2 ∫ (f(x') − f(x)) F(|x − x'|) dx'` (Brookshaw) has the weight
/// `F(r) = −(x − x')·∇ₓW / r² = −w'(q)/(q h⁴)` (`q = r/h`), and
/// `−w'(q)/q = TWIN_SCALE · w_ψ(q)`: the weight is `TWIN_SCALE / h²` times the twin's
/// `W(r, h)`, so the wall integrals `∫_T F` and `∫_T λᵢ F` are the twin's `M0` and `Vᵢ` times
/// `TWIN_SCALE / h²`, exact in closed form like any integral of a kernel
/// (`integrals-codegen/src/laplacian.rs`).
///
/// # Example
/// ```
/// use integrals::{kernels::Wendland2, Kernel, Laplacian};
/// type Psi = <Wendland2 as Laplacian>::Twin;
/// // Wendland2: k = (1 − q)⁴(1 + 4q), −k'/q = 20(1 − q)³, C = 7/π, C_ψ = 1/(2π).
/// assert_eq!(Wendland2::TWIN_SCALE_TEXT, "14");
/// // (Both sides in monomial form: agreement to rounding of the largest term, 1e-13 of F(0).)
/// let f0 = Wendland2::TWIN_SCALE * Psi::w(0.0);
/// for q in [0.1, 0.5, 0.9] {
///     let want = -Wendland2::dw(q) / q;
///     assert!((Wendland2::TWIN_SCALE * Psi::w(q) - want).abs() <= 1e-13 * f0);
/// }
/// ```
pub trait Laplacian: Kernel {
    /// The twin `ψ = −k'/q`, normalised like any kernel.
    type Twin: Kernel;
    /// `C/C_ψ` (a rational, rounded once): `−w'(q)/q = TWIN_SCALE · Twin::w(q)`.
    const TWIN_SCALE: Real;
    /// `C/C_ψ`, exact.
    const TWIN_SCALE_TEXT: &'static str;
}
