//! Exact boundary integrals of SPH kernels over triangles in 2D.
//!
//! Declare a kernel by its polynomial with [`kernel!`]; the macro derives, in exact rational
//! arithmetic, the closed-form antiderivatives of every boundary sub-integral and emits them as
//! Rust. At run time, [`integrate`] (and the cheaper [`value`] and [`value_and_gradient`])
//! evaluates the integrals of one particle against one triangle; [`integrate_many`] (and
//! [`value_many`], [`value_and_gradient_many`]) those of many pairs at once, four to the SIMD
//! lanes with [`Precision::Fast`], with the same results.
//!
//! # Example
//! ```
//! use integrals::{Triangle, kernels::Wendland4};
//! use nalgebra::Point2;
//! let tri = Triangle::new(Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0));
//! let r = integrals::integrate::<Wendland4>(&tri, Point2::new(0.2, 0.3), 0.5)?;
//! println!("M0 = {}, G0 = {:?}", r.value(), r.gradient());
//! # Ok::<(), integrals::IntegralError>(())
//! ```

#![warn(missing_docs)]

extern crate self as integrals;

mod dd;
mod edge;
mod error;
mod fast;
mod frame;
#[doc(hidden)]
pub mod gauss_legendre;
mod geometry;
mod integrate;
mod kernel;
pub mod kernels;
mod lane;
mod many;
pub mod math;
pub mod mesh;
pub mod quadrature;
mod reject;
mod results;
mod scalar;
#[allow(unsafe_code)]
mod simd;
mod sliver;
mod small_element;
mod special;

pub use error::IntegralError;
pub use fast::fast_error_scale;
pub use geometry::Triangle;
pub use integrate::{
    integrate, integrate_with, value, value_and_gradient, value_and_gradient_with, value_with,
};
pub use kernel::{Kernel, KernelInfo, Laplacian, PieceInfo};
pub use many::{integrate_many, value_and_gradient_many, value_many, Pair};
pub use results::{Precision, TriangleIntegrals, ValueGradient};
pub use simd::lanes as simd_lanes;

/// Declares SPH kernels by their polynomial shape. Requires the `macros` feature (default).
#[cfg(feature = "macros")]
pub use integrals_macros::kernel;

/// Items used by generated code; not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use crate::dd::DD;
    pub use crate::kernel::{Kernel, KernelInfo, Laplacian, PieceInfo, Sealed};
    pub use crate::math::Real;
    pub use crate::scalar::Scalar;
    /// Special functions, for their tests (`owens_t`).
    pub use crate::special::owens_t;
}
