//! Gauss–Legendre rules on `[-1, 1]`, computed at run time by Newton's method on the
//! three-term recurrence (no tabulated constants).
//!
//! An `n`-point rule integrates polynomials of degree `≤ 2n − 1` exactly. Nodes come out
//! accurate to about one ulp and weights to a few ulps for the orders used here (`n ≤ 200`).
//! Rules are built once per order and cached for the life of the process.

use crate::math::Real;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// The largest order [`rule`] accepts.
pub const MAX_ORDER: usize = 512;

/// An `n`-point Gauss–Legendre rule on `[-1, 1]`: `∫₋₁¹ f ≈ Σ weights[k] f(nodes[k])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Nodes in increasing order, symmetric about 0.
    pub nodes: Vec<Real>,
    /// Positive weights, summing to 2 (up to rounding).
    pub weights: Vec<Real>,
}

impl Rule {
    /// The number of points.
    pub fn order(&self) -> usize {
        self.nodes.len()
    }

    /// `∫ₐᵇ f` by this rule mapped affinely onto `[a, b]`.
    pub fn integrate(&self, a: Real, b: Real, mut f: impl FnMut(Real) -> Real) -> Real {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let mut s = 0.0;
        for (t, w) in self.nodes.iter().zip(&self.weights) {
            s += w * f(mid + half * t);
        }
        s * half
    }
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre(n: usize, x: Real) -> (Real, Real) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as Real;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let n = n as Real;
    // P_n' = n (x P_n − P_{n−1}) / (x² − 1); nodes are strictly inside (−1, 1).
    let dp = n * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// Builds the `n`-point rule (uncached). Panics if `n == 0` or `n > MAX_ORDER`.
pub fn compute(n: usize) -> Rule {
    assert!(
        (1..=MAX_ORDER).contains(&n),
        "Gauss–Legendre order must be in 1..={MAX_ORDER}, got {n}"
    );
    if n == 1 {
        return Rule {
            nodes: vec![0.0],
            weights: vec![2.0],
        };
    }
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let pi = std::f64::consts::PI;
    // Roots of P_n come in ± pairs; compute the positive ones (and 0 for odd n).
    for i in 0..n.div_ceil(2) {
        // Tricomi's initial guess for the i-th largest root.
        let mut x = (pi * (i as Real + 0.75) / (n as Real + 0.5)).cos();
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-14 {
                // Quadratic convergence: one more step reaches rounding level.
                let (p, d) = legendre(n, x);
                x -= p / d;
                break;
            }
        }
        if n % 2 == 1 && i == n / 2 {
            x = 0.0;
        }
        let (_, d) = legendre(n, x);
        let w = 2.0 / ((1.0 - x * x) * d * d);
        nodes[n - 1 - i] = x;
        weights[n - 1 - i] = w;
        nodes[i] = -x;
        weights[i] = w;
    }
    Rule { nodes, weights }
}

/// The cached `n`-point rule. Panics if `n == 0` or `n > MAX_ORDER`.
pub fn rule(n: usize) -> &'static Rule {
    static CACHE: OnceLock<Mutex<HashMap<usize, &'static Rule>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    // A poisoned lock only means another thread panicked while inserting; the map is still valid.
    let mut map = cache.lock().unwrap_or_else(|e| e.into_inner());
    map.entry(n)
        .or_insert_with(|| Box::leak(Box::new(compute(n))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_two_and_nodes_are_symmetric() {
        for n in [1, 2, 3, 7, 16, 24, 51, 100, 200] {
            let r = compute(n);
            let s: Real = r.weights.iter().sum();
            assert!((s - 2.0).abs() < 4e-15, "n={n}: Σw = {s}");
            for k in 0..n {
                assert_eq!(r.nodes[k], -r.nodes[n - 1 - k]);
                assert!(r.weights[k] > 0.0);
                if k > 0 {
                    assert!(r.nodes[k] > r.nodes[k - 1]);
                }
            }
        }
    }

    #[test]
    fn exact_for_degree_2n_minus_1() {
        // ∫₋₁¹ x^m dx = 2/(m+1) for even m, 0 for odd m.
        for n in [2, 5, 8, 16, 24] {
            let r = rule(n);
            for m in 0..2 * n {
                let exact = if m % 2 == 0 {
                    2.0 / (m as Real + 1.0)
                } else {
                    0.0
                };
                let got = r.integrate(-1.0, 1.0, |x| x.powi(m as i32));
                assert!((got - exact).abs() < 1e-15, "n={n} m={m}: {got} vs {exact}");
            }
        }
    }

    #[test]
    fn known_three_point_rule() {
        let r = rule(3);
        let x = (0.6_f64).sqrt();
        assert!((r.nodes[2] - x).abs() <= 2.0 * f64::EPSILON);
        assert!((r.weights[0] - 5.0 / 9.0).abs() <= 4.0 * f64::EPSILON);
        assert!((r.weights[1] - 8.0 / 9.0).abs() <= 4.0 * f64::EPSILON);
    }
}
