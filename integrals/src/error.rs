//! Errors for invalid input: a clear message, never a panic or a NaN.

use std::fmt;

/// Why an integral could not be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegralError {
    /// A coordinate of the particle or of a vertex is NaN or infinite.
    NonFiniteCoordinate {
        /// Which input: `"x"`, `"tri[0]"`, ...
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The support radius is not a positive finite number.
    BadSupport {
        /// The offending value.
        h: f64,
    },
    /// A result is beyond the `f64` range: the normalised coordinates `(v - x)/h` overflow
    /// or exceed 1e150 (e.g. `h = 1e-300` with `|v - x| = 1e-140`), or a gradient (units
    /// `1/h`) does.
    Overflow,
    /// A triangle index beyond the mesh (`integrals::mesh`).
    TriangleIndex {
        /// The offending index.
        index: u32,
        /// The number of triangles in the mesh.
        triangles: usize,
    },
}

impl fmt::Display for IntegralError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegralError::NonFiniteCoordinate { what, value } => {
                write!(f, "coordinate {what} is not finite ({value})")
            }
            IntegralError::BadSupport { h } => {
                write!(f, "support radius h must be positive and finite, got {h}")
            }
            IntegralError::Overflow => write!(
                f,
                "a result is beyond the f64 range: (v - x)/h or a gradient (units 1/h) overflows"
            ),
            IntegralError::TriangleIndex { index, triangles } => write!(
                f,
                "triangle index {index} is beyond the mesh ({triangles} triangles)"
            ),
        }
    }
}

impl std::error::Error for IntegralError {}
