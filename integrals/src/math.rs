//! The one scalar alias and the nalgebra types used everywhere (runtime and generated code).

/// The floating-point type of every computation.
pub type Real = f64;
/// A point in the plane.
pub type Point = nalgebra::Point2<Real>;
/// A vector in the plane.
pub type Vector = nalgebra::Vector2<Real>;
/// A 2×2 matrix (the symmetric tensor `G1`).
pub type Matrix = nalgebra::Matrix2<Real>;
