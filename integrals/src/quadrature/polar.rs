//! The polar method: angular panels, rays, exact radial Gauss–Legendre, global adaptive
//! bisection in the angle (see the [module docs](super)).

use super::gauss_legendre::{self, Rule};
use super::{add, cross, deviation, Acc, Geometry, Options, Outcome, Values, IABSG, IABSV, N};
use super::{MAX_STALLS, NOISE, STALL_RATIO};
use crate::kernel::Kernel;
use crate::math::{Real, Vector};
use std::collections::BinaryHeap;

/// A segment whose estimates are below this fraction of the targets is not worth splitting.
const NEGLIGIBLE: Real = 1e-3;

/// One angular panel: directions `base·cos φ + perp·sin φ` for `φ ∈ [0, delta]`.
#[derive(Debug, Clone, Copy)]
struct Panel {
    base: Vector,
    perp: Vector,
    delta: Real,
}

/// A piece `[f0, f1]` of an angular panel with its two halves already integrated.
#[derive(Debug, Clone, Copy)]
struct Segment {
    panel: usize,
    f0: Real,
    f1: Real,
    depth: u32,
    left: Acc,
    right: Acc,
    /// `left + right`.
    value: Acc,
    /// Largest `|value − whole|` over the `V`/`M0` components, resp. the `h·G`/`h·G0` ones.
    err_v: Real,
    err_g: Real,
    priority: Real,
    /// Consecutive splits that did not reduce the error estimate.
    stalls: u8,
}

impl PartialEq for Segment {
    fn eq(&self, other: &Self) -> bool {
        self.priority.total_cmp(&other.priority).is_eq()
    }
}
impl Eq for Segment {}
impl PartialOrd for Segment {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Segment {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.priority.total_cmp(&other.priority)
    }
}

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

    /// One rule per panel.
    pub(super) fn fixed(&self) -> Outcome {
        let panels = self.panels();
        let mut acc = [0.0; N];
        for p in &panels {
            add(&mut acc, &self.panel(p, 0.0, p.delta));
        }
        Outcome {
            acc,
            error_estimate: 0.0,
            panels: panels.len(),
            rays: panels.len() * self.theta.order(),
            converged: true,
        }
    }

    fn segment(&self, panels: &[Panel], i: usize, f0: Real, f1: Real, whole: &Acc) -> Segment {
        let p = &panels[i];
        let mid = 0.5 * (f0 + f1);
        let left = self.panel(p, f0, mid);
        let right = self.panel(p, mid, f1);
        let mut value = left;
        add(&mut value, &right);
        let (err_v, err_g) = deviation(&value, whole);
        Segment {
            panel: i,
            f0,
            f1,
            depth: 0,
            left,
            right,
            value,
            err_v,
            err_g,
            priority: 0.0,
            stalls: 0,
        }
    }

    /// Global adaptive bisection (QUADPACK's QAG strategy) over all panels.
    pub(super) fn adaptive(&self, opts: &Options) -> Outcome {
        let panels = self.panels();
        let per_segment = 2 * self.theta.order();
        let mut segments: Vec<Segment> = Vec::with_capacity(panels.len());
        for (i, p) in panels.iter().enumerate() {
            let whole = self.panel(p, 0.0, p.delta);
            segments.push(self.segment(&panels, i, 0.0, p.delta, &whole));
        }
        let mut rays = panels.len() * (self.theta.order() + per_segment);
        let scale_v: Real = segments.iter().map(|s| s.value[IABSV]).sum();
        let scale_g: Real = segments.iter().map(|s| s.value[IABSG]).sum();
        let (target_v, target_g) = (opts.tol * scale_v, opts.tol * scale_g);
        let priority = |s: &Segment| {
            let pv = if scale_v > 0.0 {
                s.err_v / scale_v
            } else {
                0.0
            };
            let pg = if scale_g > 0.0 {
                s.err_g / scale_g
            } else {
                0.0
            };
            pv.max(pg)
        };
        let mut heap = BinaryHeap::with_capacity(2 * segments.len());
        for mut s in segments {
            s.priority = priority(&s);
            heap.push(s);
        }
        // Segments retired without meeting the tolerance on their own (at rounding noise, or
        // negligible against the target): reported, but they no longer drive the loop.
        let mut done: Vec<Segment> = Vec::new();
        let mut converged = true;
        let active = |heap: &BinaryHeap<Segment>| {
            heap.iter()
                .fold((0.0, 0.0), |(v, g), s| (v + s.err_v, g + s.err_g))
        };
        let (mut total_v, mut total_g) = active(&heap);
        let floor = NOISE * self.geo.kappa;
        while total_v > target_v || total_g > target_g {
            let Some(s) = heap.pop() else { break };
            let at_noise = (s.err_v <= floor * s.value[IABSV] && s.err_g <= floor * s.value[IABSG])
                || s.stalls >= MAX_STALLS;
            let negligible = s.err_v <= (NEGLIGIBLE * target_v).max(opts.abs_floor)
                && s.err_g <= (NEGLIGIBLE * target_g).max(opts.abs_floor);
            let mid = 0.5 * (s.f0 + s.f1);
            let splittable = s.f0 < mid && mid < s.f1;
            let out_of_budget = rays >= opts.max_rays;
            if at_noise || negligible || !splittable || s.depth >= opts.max_depth || out_of_budget {
                converged &= at_noise || negligible;
                total_v -= s.err_v;
                total_g -= s.err_g;
                done.push(s);
                if out_of_budget {
                    break;
                }
                continue;
            }
            let mut a = self.segment(&panels, s.panel, s.f0, mid, &s.left);
            let mut b = self.segment(&panels, s.panel, mid, s.f1, &s.right);
            a.priority = priority(&a);
            b.priority = priority(&b);
            let stalled = a.priority + b.priority > STALL_RATIO * s.priority;
            let stalls = if stalled { s.stalls + 1 } else { 0 };
            for c in [&mut a, &mut b] {
                c.depth = s.depth + 1;
                c.stalls = stalls;
            }
            rays += 2 * per_segment;
            total_v += a.err_v + b.err_v - s.err_v;
            total_g += a.err_g + b.err_g - s.err_g;
            heap.push(a);
            heap.push(b);
            if total_v <= target_v && total_g <= target_g {
                // Running sums drift; confirm with exact ones before stopping.
                (total_v, total_g) = active(&heap);
            }
        }
        let mut acc = [0.0; N];
        let (mut est_v, mut est_g) = (0.0, 0.0);
        for s in heap.iter().chain(&done) {
            add(&mut acc, &s.value);
            est_v += s.err_v;
            est_g += s.err_g;
        }
        Outcome {
            acc,
            error_estimate: Real::max(est_v, est_g),
            panels: 2 * (heap.len() + done.len()),
            rays,
            converged,
        }
    }

    /// The angular panels covering the full circle of directions.
    fn panels(&self) -> Vec<Panel> {
        let mut dirs: Vec<Vector> = Vec::with_capacity(3 + 6 * K::BREAKPOINTS.len());
        for v in self.geo.u {
            let n = v.norm();
            if n > 0.0 {
                dirs.push(v / n);
            }
        }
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
            // it geometrically (where r ≈ 1/2, 1/4, …) so each panel stays away from the pole
            // by about its own length.
            if c != 0.0 && c.abs() < 0.25 {
                let side = n * c.signum();
                let mut delta = c.abs().max(1e-18);
                while delta < 0.5 {
                    let (sd, cd) = delta.sin_cos();
                    for d in [np * cd + side * sd, -np * cd + side * sd] {
                        dirs.push(d / d.norm());
                    }
                    delta *= 2.0;
                }
            }
        }
        let mut dirs: Vec<(Real, Vector)> = dirs.into_iter().map(|d| (d.y.atan2(d.x), d)).collect();
        dirs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pi = std::f64::consts::PI;
        let tau = 2.0 * pi;
        let m = dirs.len();
        let mut out = Vec::with_capacity(m);
        for k in 0..m {
            let (t0, a) = dirs[k];
            let (t1, b) = if k + 1 < m {
                dirs[k + 1]
            } else {
                (dirs[0].0 + tau, dirs[0].1)
            };
            // The precise angle between the two directions; the sorted angles only settle
            // which branch (and the full turn when there is a single direction).
            let guide = t1 - t0;
            let mut delta = cross(a, b).atan2(a.dot(&b));
            if delta < 0.0 {
                delta += tau;
            }
            if (delta - guide).abs() > pi {
                delta = if guide < pi { 0.0 } else { tau };
            }
            if delta > 0.0 {
                out.push(Panel {
                    base: a,
                    perp: Vector::new(-a.y, a.x),
                    delta,
                });
            }
        }
        out
    }

    /// Gauss–Legendre in `φ` over `[f0, f1]` of one panel.
    fn panel(&self, p: &Panel, f0: Real, f1: Real) -> Acc {
        let (mid, half) = (0.5 * (f0 + f1), 0.5 * (f1 - f0));
        let mut acc = [0.0; N];
        for (t, w) in self.theta.nodes.iter().zip(&self.theta.weights) {
            let phi = mid + half * t;
            let e = p.base * phi.cos() + p.perp * phi.sin();
            self.ray([e.x, e.y], half * w, &mut acc);
        }
        acc
    }

    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e` (clipped to the support).
    fn ray(&self, e: [Real; 2], weight: Real, acc: &mut Acc) {
        let (mut lo, mut hi) = (0.0, 1.0);
        for &(n, c) in &self.geo.edges {
            let den = n.x * e[0] + n.y * e[1];
            if den > 0.0 {
                hi = Real::min(hi, c / den);
            } else if den < 0.0 {
                lo = Real::max(lo, c / den);
            } else if c < 0.0 {
                return;
            }
        }
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return;
        }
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
