//! Triangles: vertices in either orientation.

use crate::math::{Point, Real};

/// A triangle given by its three vertices `v0, v1, v2`, in either orientation.
///
/// Barycentric weight `i` belongs to vertex `i` as given, whatever the orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// The vertices, as given.
    pub vertices: [Point; 3],
}

impl Triangle {
    /// A triangle from its three vertices.
    pub fn new(a: Point, b: Point, c: Point) -> Self {
        Triangle {
            vertices: [a, b, c],
        }
    }

    /// Twice the signed area (positive for counter-clockwise vertices), rounded.
    pub fn signed_area2(&self) -> Real {
        let [a, b, c] = self.vertices;
        (b - a).perp(&(c - a))
    }

    /// Whether the three vertices are exactly collinear (or repeated), decided exactly on the
    /// given `f64` coordinates (Shewchuk's adaptive orientation predicate).
    pub fn is_degenerate(&self) -> bool {
        // Scale by a power of two (exact) so that the predicate's products neither overflow
        // nor underflow for coordinates anywhere in the f64 range.
        let size = self
            .vertices
            .iter()
            .flat_map(|v| [v.x.abs(), v.y.abs()])
            .fold(0.0, f64::max);
        if size == 0.0 {
            return true;
        }
        let k = crate::math::scale_for(size);
        let [a, b, c] = self.vertices.map(|v| robust::Coord {
            x: v.x * k,
            y: v.y * k,
        });
        robust::orient2d(a, b, c) == 0.0
    }
}

impl From<[[Real; 2]; 3]> for Triangle {
    fn from(v: [[Real; 2]; 3]) -> Self {
        Triangle::new(
            Point::new(v[0][0], v[0][1]),
            Point::new(v[1][0], v[1][1]),
            Point::new(v[2][0], v[2][1]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coordinates up to 1e308: the predicate's scale factor is `2^-1024` there, which
    /// `powi` computed as `1/∞ = 0` (every such triangle was "degenerate").
    #[test]
    fn degenerate_is_decided_near_the_top_of_the_f64_range() {
        let t = Triangle::from([
            [-2.898234246688731e307, 3.729617843440677e307],
            [1.0109528666505372e308, 2.832020110813896e307],
            [1.625440033932596e307, -8.012192901090915e307],
        ]);
        assert!(!t.is_degenerate());
        let line = Triangle::from([[-1e308, -1e308], [0.0, 0.0], [1e308, 1e308]]);
        assert!(line.is_degenerate());
        let tiny = Triangle::from([[0.0, 0.0], [5e-324, 0.0], [0.0, 5e-324]]);
        assert!(!tiny.is_degenerate());
    }
}
