//! The direct method for small triangles in a smooth zone: collapsed (Duffy) tensor
//! Gauss–Legendre over the triangle in its own barycentric coordinates, with adaptive
//! subdivision into four (see the [module docs](super)).

use super::gauss_legendre::{self, Rule};
use super::{add, dd, deviation, Acc, Geometry, Options, Outcome, Values, IABSG, IABSV, N, NOISE};
use super::{MAX_STALLS, STALL_RATIO};
use crate::kernel::Kernel;
use crate::math::{Real, Vector};

/// Points per direction of the collapsed rule (exact for polynomials of degree 15).
const ORDER: usize = 8;

/// Below this diameter (in units of `h`) the direct method also takes triangles that straddle
/// a breakpoint or the support circle.
const TINY: Real = 1e-3;

/// The triangle must be this many diameters away from the particle (the branch point of
/// `|u|`), so that the rule converges fast.
const SEPARATION: Real = 4.0;

fn segment_distance(a: Vector, b: Vector) -> Real {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        (-a.dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).norm()
}

/// Whether the direct method applies: the particle outside the triangle, at least
/// [`SEPARATION`] diameters away, and the whole triangle inside one zone between consecutive
/// circles (so that `W` is one polynomial in `|u|` over it, analytic away from the particle),
/// or the triangle tiny ([`TINY`]).
pub(super) fn applicable<K: Kernel>(geo: &Geometry) -> bool {
    if geo.edges.iter().all(|&(_, c)| c >= 0.0) {
        return false; // the particle is inside or on the boundary
    }
    let u = geo.u;
    let near = (0..3)
        .map(|i| segment_distance(u[i], u[(i + 1) % 3]))
        .fold(Real::INFINITY, Real::min);
    let far = u.iter().map(|v| v.norm()).fold(0.0, Real::max);
    let diameter = (0..3)
        .map(|i| (u[(i + 1) % 3] - u[i]).norm())
        .fold(0.0, Real::max);
    if !(near < 1.0 && near >= SEPARATION * diameter) {
        return false;
    }
    // Tiny triangles may straddle a circle: the kink (a jump in a high derivative of `w`, or
    // the support edge where `w ~ (1 − q)^m` meets 0) then lies inside the triangle, but the
    // adaptive subdivision resolves it in a few levels when the triangle is this small, and
    // polar coordinates could not keep the relative accuracy.
    if diameter <= TINY {
        return true;
    }
    match K::BREAKPOINTS.iter().position(|&b| near < b) {
        Some(zone) => far <= K::BREAKPOINTS[zone],
        None => false,
    }
}

/// A sub-triangle by its corners in the barycentric coordinates `(λ₁, λ₂)` of the triangle.
#[derive(Debug, Clone, Copy)]
struct Cell([[Real; 2]; 3]);

impl Cell {
    fn children(&self) -> [Cell; 4] {
        let [a, b, c] = self.0;
        let mid = |p: [Real; 2], q: [Real; 2]| [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
        [
            Cell([a, ab, ca]),
            Cell([ab, b, bc]),
            Cell([ca, bc, c]),
            Cell([bc, ca, ab]),
        ]
    }
}

struct Direct<'a, K> {
    geo: &'a Geometry,
    values: &'a Values<K>,
    rule: &'static Rule,
    tol: Real,
    abs_floor: Real,
    max_depth: u32,
    max_nodes: usize,
    cells: usize,
    nodes: usize,
    err: Real,
    converged: bool,
}

impl<K: Kernel> Direct<'_, K> {
    /// `1 − |p|` for `p = u₀ + d`, with `u₀` in double-double: accurate near the support
    /// edge, where the kernel is `~(1 − |p|)^m` (a tiny triangle straddling the support).
    fn one_minus_r(&self, d: Vector, r: Real) -> Real {
        if r < 0.5 {
            return 1.0 - r;
        }
        let [x, y] = self.geo.u0;
        // (x + d)² + (y + d)² − 1 with x, y = hi + lo: the large terms exactly by fma.
        let sq = |a: dd::Dd, b: Real| {
            let (hi, lo) = (a.0, a.1 + b);
            let p = hi * hi;
            (p, hi.mul_add(hi, -p) + lo * (2.0 * hi + lo))
        };
        let (px, ex) = sq(x, d.x);
        let (py, ey) = sq(y, d.y);
        let one_minus = ((1.0 - px) - py) + (-ex - ey);
        one_minus / (1.0 + r)
    }

    /// The collapsed rule over one cell.
    fn cell(&mut self, cell: &Cell) -> Acc {
        let [a, b, c] = cell.0;
        let jac = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
            * self.geo.area2.abs();
        let bary0 = |p: [Real; 2]| 1.0 - p[0] - p[1];
        let (a0, b0, c0) = (bary0(a), bary0(b), bary0(c));
        let (u0, e1, e2) = (self.geo.u[0], self.geo.e1, self.geo.e2);
        let mut acc = [0.0; N];
        let r = self.rule;
        for (ta, wa) in r.nodes.iter().zip(&r.weights) {
            let s = 0.5 * (1.0 + ta);
            for (tb, wb) in r.nodes.iter().zip(&r.weights) {
                let t = 0.5 * (1.0 + tb);
                // Duffy: (s, t) ∈ [0,1]² → μ = (1 − s, s(1 − t), s t), Jacobian s.
                let (m0, m1, m2) = (1.0 - s, s * (1.0 - t), s * t);
                let l1 = m0 * a[0] + m1 * b[0] + m2 * c[0];
                let l2 = m0 * a[1] + m1 * b[1] + m2 * c[1];
                let l0 = m0 * a0 + m1 * b0 + m2 * c0;
                let d = e1 * l1 + e2 * l2;
                let p = u0 + d;
                let rr = p.norm();
                let weight = 0.25 * wa * wb * s * jac;
                let t = self.one_minus_r(d, rr);
                self.values.add_node(
                    &mut acc,
                    weight,
                    [rr, t],
                    [p.x / rr, p.y / rr],
                    [l0, l1, l2],
                );
            }
        }
        self.nodes += r.order() * r.order();
        acc
    }

    /// `whole` is the cell's own rule; `parent_err` the estimate of its parent (for the stall
    /// test), `stalls` how many splits in a row did not improve it.
    fn adapt(&mut self, cell: &Cell, whole: &Acc, depth: u32, parent_err: Real, stalls: u8) -> Acc {
        let kids = cell.children();
        let parts = kids.map(|k| self.cell(&k));
        let mut sum = [0.0; N];
        for p in &parts {
            add(&mut sum, p);
        }
        let (err_v, err_g) = deviation(&sum, whole);
        let err = Real::max(err_v, err_g);
        let tol = self.tol.max(NOISE);
        let ok = (err_v <= tol * sum[IABSV] && err_g <= tol * sum[IABSG]) || err <= self.abs_floor;
        // Four children whose estimates do not beat their parent's are rounding noise.
        let stalls = if err > STALL_RATIO * parent_err {
            stalls + 1
        } else {
            0
        };
        let noise = stalls >= MAX_STALLS;
        if ok || noise || depth >= self.max_depth || self.nodes >= self.max_nodes {
            self.converged &= ok || noise;
            self.cells += 4;
            self.err += err;
            return sum;
        }
        let mut out = [0.0; N];
        for (k, p) in kids.iter().zip(&parts) {
            add(&mut out, &self.adapt(k, p, depth + 1, err, stalls));
        }
        out
    }
}

/// Adaptive direct quadrature of a triangle for which [`applicable`] holds.
pub(super) fn adaptive<K: Kernel>(geo: &Geometry, values: &Values<K>, opts: &Options) -> Outcome {
    let mut d = Direct {
        geo,
        values,
        rule: gauss_legendre::rule(ORDER),
        tol: opts.tol,
        abs_floor: opts.abs_floor,
        max_depth: (opts.max_depth / 4).max(1),
        max_nodes: opts.max_rays,
        cells: 0,
        nodes: 0,
        err: 0.0,
        converged: true,
    };
    let top = Cell([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let whole = d.cell(&top);
    let acc = d.adapt(&top, &whole, 0, Real::INFINITY, 0);
    Outcome {
        acc,
        error_estimate: d.err,
        panels: d.cells,
        rays: d.nodes,
        converged: d.converged,
    }
}
