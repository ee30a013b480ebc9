//! The polar method: angular panels, rays, exact radial Gauss–Legendre, global adaptive
//! bisection in the angle (see the [module docs](super)).

use super::angular::{self, Angular, Panel, Rays};
use super::gauss_legendre::{self, Rule};
use super::{Acc, Geometry, Options, Outcome, Values};
use crate::kernel::Kernel;
use crate::math::{Real, Vector};

/// The triangle ready for rays.
pub(super) struct Polar<'a, K> {
    geo: &'a Geometry,
    values: &'a Values<K>,
    theta: &'static Rule,
    r: &'static Rule,
}

impl<'a, K: Kernel> Polar<'a, K> {
    pub(super) fn new(
        geo: &'a Geometry,
        values: &'a Values<K>,
        theta_order: usize,
        r_order: Option<usize>,
    ) -> Self {
        Polar {
            geo,
            values,
            theta: gauss_legendre::rule(theta_order),
            // The integrands in r are w·λᵢ·r and w'·λᵢ·r: degree ≤ deg k + 2.
            r: gauss_legendre::rule(r_order.unwrap_or((values.degree() + 4) / 2)),
        }
    }

    fn angular(&self) -> Angular<'_, Self> {
        Angular {
            rays: self,
            theta: self.theta,
            geo: self.geo,
        }
    }

    /// One rule per panel.
    pub(super) fn fixed(&self) -> Outcome {
        self.angular().fixed(&self.panels())
    }

    /// Global adaptive bisection (QUADPACK's QAG strategy) over all panels.
    pub(super) fn adaptive(&self, opts: &Options) -> Outcome {
        self.angular().adaptive(&self.panels(), opts)
    }

    /// The angular panels covering the full circle of directions.
    fn panels(&self) -> Vec<Panel> {
        let mut dirs = angular::vertex_directions(self.geo, 3 + 6 * K::BREAKPOINTS.len());
        for &(n, c) in &self.geo.edges {
            let np = Vector::new(-n.y, n.x);
            // Where the edge's line crosses the support and the breakpoint circles.
            for &b in K::BREAKPOINTS {
                if c.abs() < b {
                    let ca = c / b;
                    let sa = ((1.0 - ca) * (1.0 + ca)).sqrt();
                    for d in [n * ca + np * sa, n * ca - np * sa] {
                        dirs.push(d / d.norm());
                    }
                }
            }
            // Near the edge's own direction (±np) the chord end r = c/(n·e) has a pole just
            // outside the panels (at angle ≈ |c| from where r = 1). Grade the panels towards
            // it geometrically (where r ≈ 1/2, 1/4, …).
            if c != 0.0 && c.abs() < 0.25 {
                angular::graded_towards_edge(&mut dirs, n, c, c.abs().max(1e-18));
            }
        }
        angular::panels(dirs)
    }

    /// Gauss–Legendre in `r` over `[a, b]`, inside one kernel piece (the innermost loop, in
    /// plain `f64`).
    fn radial(&self, e: [Real; 2], a: Real, b: Real, weight: Real, acc: &mut Acc) {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let bary = self.geo.bary.map(|(n, c, ih)| (n.x, n.y, c, ih));
        for (t, w) in self.r.nodes.iter().zip(&self.r.weights) {
            let r = mid + half * t;
            let p = [e[0] * r, e[1] * r];
            let lam = bary.map(|(nx, ny, c, ih)| (c - (nx * p[0] + ny * p[1])) * ih);
            self.values
                .add_node(acc, weight * half * w * r, [r, 1.0 - r], e, lam);
        }
    }
}

impl<K: Kernel> Rays for Polar<'_, K> {
    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e` (clipped to the support).
    fn ray(&self, e: [Real; 2], weight: Real, acc: &mut Acc) {
        let Some((lo, hi)) = angular::chord(self.geo, e, 1.0) else {
            return;
        };
        let mut a = lo;
        for &b in K::BREAKPOINTS {
            if b <= a {
                continue;
            }
            let end = b.min(hi);
            self.radial(e, a, end, weight, acc);
            a = end;
            if a >= hi {
                break;
            }
        }
    }
}
