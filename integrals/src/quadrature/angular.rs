//! The angular half of the polar methods, written once for the compact kernels
//! ([`super::polar`]) and the Gaussian ([`super::gaussian`]): panels between sorted directions,
//! Gauss–Legendre in the angle, and global adaptive bisection (QUADPACK's QAG strategy) over
//! all panels. What a kernel contributes along one direction is its [`Rays`] implementation.

use super::gauss_legendre::Rule;
use super::{add, cross, deviation, Acc, Geometry, Options, Outcome, IABSG, IABSV, N};
use super::{MAX_STALLS, NOISE, STALL_RATIO};
use crate::math::{Real, Vector};
use std::collections::BinaryHeap;

/// A segment whose estimates are below this fraction of the targets is not worth splitting.
const NEGLIGIBLE: Real = 1e-3;

/// A polar integrand: the radial integral along one direction from the particle.
pub(super) trait Rays {
    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e` (unit) through the
    /// triangle, clipped where the kernel vanishes.
    fn ray(&self, e: [Real; 2], weight: Real, acc: &mut Acc);
}

/// One angular panel: directions `base·cos φ + perp·sin φ` for `φ ∈ [0, delta]`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Panel {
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

/// The chord `[lo, hi]` of the ray of direction `e` (unit) through the triangle (its three
/// half-planes `n·u ≤ c`), within `r ≤ reach`; `None` if empty.
#[inline]
pub(super) fn chord(geo: &Geometry, e: [Real; 2], reach: Real) -> Option<(Real, Real)> {
    let (mut lo, mut hi) = (0.0, reach);
    for &(n, c) in &geo.edges {
        let den = n.x * e[0] + n.y * e[1];
        if den > 0.0 {
            hi = Real::min(hi, c / den);
        } else if den < 0.0 {
            lo = Real::max(lo, c / den);
        } else if c < 0.0 {
            return None;
        }
    }
    if lo.is_nan() || hi.is_nan() || lo >= hi {
        return None;
    }
    Some((lo, hi))
}

/// The unit directions of the triangle's vertices (those not at the particle).
pub(super) fn vertex_directions(geo: &Geometry, capacity: usize) -> Vec<Vector> {
    let mut dirs = Vec::with_capacity(capacity);
    for v in geo.u {
        let n = v.norm();
        if n > 0.0 {
            dirs.push(v / n);
        }
    }
    dirs
}

/// Cuts graded geometrically towards the direction `±n⊥` of the edge line `n·u = c` (`c ≠ 0`),
/// where the chord end `r = c/(n·e)` has its pole: at angles `delta, 2·delta, 4·delta, … < ½`
/// from it, on the particle's side, so that each panel stays away from the pole by about its
/// own length.
pub(super) fn graded_towards_edge(dirs: &mut Vec<Vector>, n: Vector, c: Real, delta: Real) {
    let np = Vector::new(-n.y, n.x);
    let side = n * c.signum();
    let mut delta = delta;
    while delta < 0.5 {
        let (sd, cd) = delta.sin_cos();
        for d in [np * cd + side * sd, -np * cd + side * sd] {
            dirs.push(d / d.norm());
        }
        delta *= 2.0;
    }
}

/// The angular panels between consecutive `dirs` (unit vectors, any order), covering the full
/// circle of directions.
pub(super) fn panels(dirs: Vec<Vector>) -> Vec<Panel> {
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
        // The precise angle between the two directions; the sorted angles only settle which
        // branch (and the full turn when there is a single direction).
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

/// Angular quadrature of a [`Rays`] integrand over a set of panels.
pub(super) struct Angular<'a, R> {
    /// The integrand.
    pub rays: &'a R,
    /// Gauss–Legendre rule in `φ` per segment.
    pub theta: &'static Rule,
    /// The triangle (for the rounding-noise level [`Geometry::kappa`]).
    pub geo: &'a Geometry,
}

impl<R: Rays> Angular<'_, R> {
    /// Gauss–Legendre in `φ` over `[f0, f1]` of one panel. Angles are offsets from the panel's
    /// first direction, so tiny angular ranges keep their relative precision.
    fn panel(&self, p: &Panel, f0: Real, f1: Real) -> Acc {
        let (mid, half) = (0.5 * (f0 + f1), 0.5 * (f1 - f0));
        let mut acc = [0.0; N];
        for (t, w) in self.theta.nodes.iter().zip(&self.theta.weights) {
            let phi = mid + half * t;
            let e = p.base * phi.cos() + p.perp * phi.sin();
            self.rays.ray([e.x, e.y], half * w, &mut acc);
        }
        acc
    }

    /// One rule per panel.
    pub(super) fn fixed(&self, panels: &[Panel]) -> Outcome {
        let mut acc = [0.0; N];
        for p in panels {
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

    /// Global adaptive bisection (QUADPACK's QAG strategy) over all panels: the segment whose
    /// halves disagree most with the whole is split next, until the summed disagreements are
    /// below `opts.tol` times `∫|W|` (for `V`, `M0`) and `h∫|∇W|` (for `h·G`, `h·G0`).
    pub(super) fn adaptive(&self, panels: &[Panel], opts: &Options) -> Outcome {
        let per_segment = 2 * self.theta.order();
        let mut segments: Vec<Segment> = Vec::with_capacity(panels.len());
        for (i, p) in panels.iter().enumerate() {
            let whole = self.panel(p, 0.0, p.delta);
            segments.push(self.segment(panels, i, 0.0, p.delta, &whole));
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
            let mut a = self.segment(panels, s.panel, s.f0, mid, &s.left);
            let mut b = self.segment(panels, s.panel, mid, s.f1, &s.right);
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
}
