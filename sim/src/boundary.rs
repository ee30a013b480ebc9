//! The boundary mesh: triangles with shared vertices, the solid's surface edges (for the closest
//! point of a particle that got into a wall), and MLS pressure extrapolation (Band et al. 2018).

use std::collections::HashMap;

use crate::geometry::{self, P2, V2};
use crate::scene::BoundaryTriangle;

/// Boundary triangles with shared vertex indices.
#[derive(Debug, Clone)]
pub struct BoundaryMesh {
    /// Distinct vertices.
    pub vertices: Vec<P2>,
    /// Counter-clockwise vertex indices.
    pub tris: Vec<[u32; 3]>,
    /// The triangles' vertex positions (same order as `tris`).
    pub corners: Vec<[P2; 3]>,
    /// For triangle `t` and edge `k` (vertex `k` to `k + 1`): whether the edge lies on the surface
    /// of the solid (belongs to no other triangle).
    pub surface: Vec<[bool; 3]>,
    /// Which solid each triangle belongs to.
    pub solid: Vec<usize>,
}

impl BoundaryMesh {
    /// Builds the mesh, merging vertices with identical coordinates.
    pub fn new(triangles: &[BoundaryTriangle]) -> BoundaryMesh {
        let mut index: HashMap<(u64, u64), u32> = HashMap::new();
        let mut vertices = Vec::new();
        let mut tris = Vec::with_capacity(triangles.len());
        for t in triangles {
            let ids = t.vertices.map(|p| {
                // +0.0 folds -0.0 onto 0.0 so both hash alike.
                let key = ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    vertices.push(p);
                    (vertices.len() - 1) as u32
                })
            });
            tris.push(ids);
        }
        let mut edge_count: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edge_count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let surface = tris
            .iter()
            .map(|t| {
                std::array::from_fn(|k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edge_count[&(a.min(b), a.max(b))] == 1
                })
            })
            .collect();
        let corners = triangles.iter().map(|t| t.vertices).collect();
        BoundaryMesh {
            vertices,
            tris,
            corners,
            surface,
            solid: triangles.iter().map(|t| t.solid).collect(),
        }
    }

    /// The closest point on the solid's surface among the surface edges of `candidates`
    /// (all triangles when none of them has a surface edge), with the outward unit normal there.
    pub fn closest_surface_point(&self, p: P2, candidates: &[u32]) -> Option<(P2, V2)> {
        let mut best: Option<(f64, P2, V2)> = None;
        let mut visit = |t: usize| {
            let c = &self.corners[t];
            let mut any = false;
            for k in 0..3 {
                if !self.surface[t][k] {
                    continue;
                }
                any = true;
                let (a, b) = (c[k], c[(k + 1) % 3]);
                let q = geometry::closest_on_segment(p, a, b);
                let d = (q - p).norm_squared();
                if best.is_none_or(|(bd, _, _)| d < bd) {
                    let e = b - a;
                    // Counter-clockwise triangle: the solid is to the left of a → b.
                    let n = V2::new(e.y, -e.x).normalize();
                    best = Some((d, q, n));
                }
            }
            any
        };
        let mut found = false;
        for &t in candidates {
            found |= visit(t as usize);
        }
        if !found {
            for t in 0..self.tris.len() {
                visit(t);
            }
        }
        best.map(|(_, q, n)| (q, n))
    }
}

/// One term of an MLS extrapolation: `p(x_b) ≈ Σ c_j p_j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MlsTerm {
    /// Particle index.
    pub j: u32,
    /// Coefficient.
    pub c: f64,
}

/// Linear MLS extrapolation weights (Band et al. 2018) at `xb` from samples `(j, x_j − xb, w_j)`,
/// `w_j = W(|x_j − xb|) · V_j`: the coefficients `c_j` with `p(xb) ≈ Σ c_j p_j` of the weighted
/// least-squares plane `p(x) = a + b·(x − xb)`. Falls back to Shepard weights `w_j / Σ w` when the
/// samples do not determine a plane (fewer than three, nearly collinear). `h` scales the offsets.
pub fn mls_coefficients(samples: &[(u32, V2, f64)], h: f64, out: &mut Vec<MlsTerm>) {
    out.clear();
    let sw: f64 = samples.iter().map(|s| s.2).sum();
    if samples.is_empty() || sw <= 0.0 {
        return;
    }
    let inv_h = 1.0 / h;
    let (mut a00, mut a01, mut a02, mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(_, d, w) in samples {
        let (dx, dy) = (d.x * inv_h, d.y * inv_h);
        a00 += w;
        a01 += w * dx;
        a02 += w * dy;
        a11 += w * dx * dx;
        a12 += w * dx * dy;
        a22 += w * dy * dy;
    }
    // First row of the inverse of the symmetric 3 × 3 moment matrix (cofactors).
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    let scale = a00 * a11 * a22;
    if samples.len() >= 3 && scale > 0.0 && det > 0.05 * scale {
        let inv = 1.0 / det;
        for &(j, d, w) in samples {
            let (dx, dy) = (d.x * inv_h, d.y * inv_h);
            out.push(MlsTerm {
                j,
                c: w * (c00 + c01 * dx + c02 * dy) * inv,
            });
        }
    } else {
        for &(j, _, w) in samples {
            out.push(MlsTerm { j, c: w / sw });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mls_reproduces_a_plane() {
        // Samples on one side of the point, as at a wall.
        let mut samples = Vec::new();
        for i in 0..5 {
            for j in 1..4 {
                let d = V2::new(i as f64 * 0.3 - 0.6, j as f64 * 0.3);
                samples.push((samples.len() as u32, d, 1.0 - d.norm() / 1.5));
            }
        }
        let mut terms = Vec::new();
        mls_coefficients(&samples, 1.0, &mut terms);
        let p = |d: V2| 2.0 + 0.5 * d.x - 3.0 * d.y;
        let est: f64 = terms.iter().map(|t| t.c * p(samples[t.j as usize].1)).sum();
        assert!((est - 2.0).abs() < 1e-12, "{est}");
    }

    #[test]
    fn mesh_finds_surface_edges() {
        let t = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| BoundaryTriangle {
            vertices: [
                P2::new(a[0], a[1]),
                P2::new(b[0], b[1]),
                P2::new(c[0], c[1]),
            ],
            solid: 0,
        };
        let mesh = BoundaryMesh::new(&[
            t([0.0, 0.0], [1.0, 0.0], [1.0, 1.0]),
            t([0.0, 0.0], [1.0, 1.0], [0.0, 1.0]),
        ]);
        assert_eq!(mesh.vertices.len(), 4);
        assert_eq!(mesh.surface[0], [true, true, false]);
        let (q, n) = mesh
            .closest_surface_point(P2::new(0.5, 0.9), &[0, 1])
            .unwrap();
        assert!((q - P2::new(0.5, 1.0)).norm() < 1e-15);
        assert!((n - V2::new(0.0, 1.0)).norm() < 1e-15);
    }
}
