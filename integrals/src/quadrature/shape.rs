//! Well-conditioned point values of a kernel, `w = C k` and `w' = C k'`, for the reference
//! quadrature.
//!
//! The generated [`Kernel::w`] and [`Kernel::dw`] evaluate the expanded monomial form by Horner,
//! whose large alternating coefficients lose absolute accuracy (`wendland6`: about `1e-12` near
//! `q = 1`, enough to put `6e-13` into `∫ w` over the disc). The quadrature needs better, so it
//! rebuilds each piece from the kernel's declaration ([`Kernel::INFO`]: the pieces' text, parsed
//! exactly by [`integrals_codegen::parse`]), re-expands it exactly in the Chebyshev basis of the
//! piece's own interval, derives `C = 1/(2π ∫₀¹ k q dq)` exactly, and rounds each coefficient
//! (times `C`) to `f64` once. Clenshaw's recurrence then evaluates with an absolute error of a
//! few ulps of `max |w|` on the piece; near the particle (`q → 0`, where `w' → 0`) and near
//! the support edge (`q → 1`, where `w → 0`) local monomial forms in `q` and `1 − q` keep the
//! values accurate *relative to themselves*. Nothing here uses the generated closed forms.

use crate::kernel::Kernel;
use crate::math::Real;
use integrals_codegen::parse::{parse_polynomial, parse_rational};
use integrals_codegen::poly::UPoly;
use integrals_codegen::rational::{over_pi_to_f64, q, qi, to_f64, Q};
use std::any::TypeId;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// One piece `[from, to]` of `w` and `w'` in the Chebyshev basis of `t = (q − mid)/half`.
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    to: Real,
    mid: Real,
    inv_half: Real,
    w: Vec<Real>,
    dw: Vec<Real>,
    /// For the last piece: below `1 − q = tau`, `w` and `w'` as polynomials in `t = 1 − q`
    /// (monomials, Horner), which keeps *relative* accuracy as `w → 0` at the support edge
    /// (near-tangent caps).
    high: Option<Local>,
    /// For the first piece: below `q = tau`, `w` and `w'` as polynomials in `q` (the declared
    /// monomials), which keeps relative accuracy as `w' → 0` at the particle.
    low: Option<Local>,
}

/// `w`, `w'` as monomials in a local variable, valid below `tau`.
#[derive(Debug, Clone, PartialEq)]
struct Local {
    tau: Real,
    w: Vec<Real>,
    dw: Vec<Real>,
}

fn horner(a: &[Real], t: Real) -> Real {
    a.iter().rev().fold(0.0, |s, &c| s * t + c)
}

/// `w` and `w'` of one kernel, piece by piece (zero for `q ≥ 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    pieces: Vec<Piece>,
}

/// `p(mid + half·t)` as a polynomial in `t`, exactly.
fn compose(p: &UPoly, mid: &Q, half: &Q) -> UPoly {
    let lin = UPoly::new(vec![mid.clone(), half.clone()]);
    let mut out = UPoly::zero();
    for c in p.coeffs().iter().rev() {
        out = &(&out * &lin) + &UPoly::constant(c.clone());
    }
    out
}

/// Chebyshev coefficients `a` with `p(t) = Σ aₙ Tₙ(t)`, exactly.
fn chebyshev(p: &UPoly) -> Vec<Q> {
    let c = p.coeffs();
    let mut a: Vec<Q> = Vec::new();
    for b in c.iter().rev() {
        // a ← t·a + b, with t·T₀ = T₁ and t·Tₙ = (Tₙ₊₁ + Tₙ₋₁)/2.
        let mut next = vec![qi(0); a.len() + 1];
        for (n, an) in a.iter().enumerate() {
            if n == 0 {
                next[1] += an.clone();
            } else {
                let h = an * q(1, 2);
                next[n + 1] += h.clone();
                next[n - 1] += h;
            }
        }
        next[0] += b.clone();
        a = next;
    }
    a
}

fn clenshaw(a: &[Real], t: Real) -> Real {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &c in a.iter().skip(1).rev() {
        let b0 = c + 2.0 * t * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.first().copied().unwrap_or(0.0) + t * b1 - b2
}

impl Shape {
    /// Builds the shape of `K` from its declaration. Panics only if the declaration stored in
    /// `K::INFO` does not parse, which the `kernel!` macro rules out.
    pub fn build<K: Kernel>() -> Shape {
        let pieces: Vec<(Q, Q, UPoly)> = K::INFO
            .pieces
            .iter()
            .map(|p| {
                let from = parse_rational(p.from).expect("declared breakpoint parses");
                let to = parse_rational(p.to).expect("declared breakpoint parses");
                let k = parse_polynomial(p.k).expect("declared piece parses");
                (from, to, k)
            })
            .collect();
        // C·π = 1/(2 ∫₀¹ k q dq), exactly.
        let moment = pieces
            .iter()
            .map(|(a, b, k)| k.shift(1).integrate(a, b))
            .fold(qi(0), |s, x| s + x);
        let c_pi = qi(1) / (qi(2) * moment);
        let round = |x: &Q| over_pi_to_f64(&(x * &c_pi)).expect("finite coefficient");
        let pieces = pieces
            .iter()
            .map(|(a, b, k)| {
                let mid = (a + b) * q(1, 2);
                let half = (b - a) * q(1, 2);
                let w = chebyshev(&compose(k, &mid, &half));
                let dw = chebyshev(&compose(&k.derivative(), &mid, &half));
                // How far the local forms reach: near the support edge, half the piece (there
                // `w ~ (1 − q)^m` and only powers of `1 − q` keep its relative accuracy; the
                // condition number of that basis stays ≤ 12 for the built-ins); near the
                // particle, an eighth (where `w'` is small).
                let half_piece = (b - a) * q(1, 2);
                let eighth = if half_piece < q(1, 4) {
                    &half_piece * q(1, 2)
                } else {
                    q(1, 8)
                };
                let local = |p: &UPoly, mid: Q, half: Q, tau: &Q| -> Local {
                    let f = |p: &UPoly| -> Vec<Real> {
                        compose(p, &mid, &half).coeffs().iter().map(round).collect()
                    };
                    Local {
                        tau: to_f64(tau).expect("finite"),
                        w: f(p),
                        dw: f(&p.derivative()),
                    }
                };
                let high = (*b == qi(1)).then(|| local(k, qi(1), qi(-1), &half_piece));
                let low = (*a == qi(0)).then(|| local(k, qi(0), qi(1), &eighth));
                Piece {
                    to: to_f64(b).expect("finite breakpoint"),
                    mid: to_f64(&mid).expect("finite breakpoint"),
                    inv_half: to_f64(&(qi(1) / &half)).expect("finite breakpoint"),
                    w: w.iter().map(round).collect(),
                    dw: dw.iter().map(round).collect(),
                    high,
                    low,
                }
            })
            .collect();
        Shape { pieces }
    }

    /// The cached shape of `K` (built once per kernel type).
    pub fn of<K: Kernel>() -> &'static Shape {
        static CACHE: OnceLock<Mutex<HashMap<TypeId, &'static Shape>>> = OnceLock::new();
        let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
        let mut map = cache.lock().unwrap_or_else(|e| e.into_inner());
        map.entry(TypeId::of::<K>())
            .or_insert_with(|| Box::leak(Box::new(Shape::build::<K>())))
    }

    /// The highest polynomial degree of `k` over the pieces.
    pub fn degree(&self) -> usize {
        self.pieces
            .iter()
            .map(|p| p.w.len().saturating_sub(1))
            .max()
            .unwrap_or(0)
    }

    fn piece(&self, q: Real) -> Option<&Piece> {
        self.pieces.iter().find(|p| q < p.to)
    }

    /// `w(q) = C k(q)`, zero for `q ≥ 1`.
    pub fn w(&self, q: Real) -> Real {
        self.w_dw(q, 1.0 - q).0
    }

    /// `w'(q) = C k'(q)`, zero for `q ≥ 1`.
    pub fn dw(&self, q: Real) -> Real {
        self.w_dw(q, 1.0 - q).1
    }

    /// `(w(q), w'(q))` given also `t = 1 − q`, which a caller may know more accurately than
    /// `1 − q` rounded (it is used near the support edge, where `w ~ t^m`). Zero for `q ≥ 1`
    /// or `t ≤ 0`.
    pub fn w_dw(&self, q: Real, t: Real) -> (Real, Real) {
        if t <= 0.0 {
            return (0.0, 0.0);
        }
        let Some(p) = self.piece(q) else {
            return (0.0, 0.0);
        };
        match (&p.low, &p.high) {
            (Some(l), _) if q < l.tau => (horner(&l.w, q), horner(&l.dw, q)),
            // d/dq = −d/dt: the derivative polynomial was composed, not differentiated in t.
            (_, Some(e)) if t < e.tau => (horner(&e.w, t), horner(&e.dw, t)),
            _ => {
                let x = (q - p.mid) * p.inv_half;
                (clenshaw(&p.w, x), clenshaw(&p.dw, x))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::{BuiltIn, Cubic, Wendland6};
    use crate::with_builtin;

    #[test]
    fn agrees_with_generated_values() {
        for k in BuiltIn::ALL {
            with_builtin!(k, K => {
                let s = Shape::of::<K>();
                for i in 0..=1000 {
                    let q = i as Real / 1000.0;
                    // The generated Horner form is accurate to ~1e-12 absolute at worst.
                    assert!((s.w(q) - K::w(q)).abs() < 1e-11, "{k:?} w({q})");
                    assert!((s.dw(q) - K::dw(q)).abs() < 1e-10, "{k:?} dw({q})");
                }
                assert_eq!(s.w(1.0), 0.0);
                assert_eq!(s.w(1.5), 0.0);
            });
        }
    }

    #[test]
    fn exact_values_at_simple_points() {
        // wendland6: k(0) = 1, k(1/2) = (1/2)^8 (1 + 4 + 25/4 + 4) = 61/1024; C = 78/(7π).
        let s = Shape::of::<Wendland6>();
        let c = 78.0 / (7.0 * std::f64::consts::PI);
        assert!((s.w(0.0) - c).abs() <= 4.0 * f64::EPSILON * c);
        assert!((s.w(0.5) - c * 61.0 / 1024.0).abs() <= 4.0 * f64::EPSILON * c);
        // Near q = 1 the value (1 − q)^8·(…) is tiny and stays accurate relative to itself.
        for t in [0.45_f64, 0.2, 1e-3, 1e-6, 1e-9] {
            let q = 1.0 - t;
            let t = 1.0 - q;
            let exact = c * t.powi(8) * (1.0 + 8.0 * q + 25.0 * q * q + 32.0 * q * q * q);
            assert!(
                (s.w(q) - exact).abs() < 1e-14 * exact,
                "{} vs {exact}",
                s.w(q)
            );
            // k' = −8 t⁷ P + t⁸ P' with P = 1 + 8q + 25q² + 32q³.
            let p = 1.0 + 8.0 * q + 25.0 * q * q + 32.0 * q * q * q;
            let dp = 8.0 + 50.0 * q + 96.0 * q * q;
            let exact = c * (-8.0 * t.powi(7) * p + t.powi(8) * dp);
            assert!(
                (s.dw(q) - exact).abs() < 1e-14 * exact.abs(),
                "{} vs {exact}",
                s.dw(q)
            );
        }
        // Near the particle w' → 0 linearly for cubic (k' = −6q + 9q²) and keeps its digits.
        let s3 = Shape::of::<Cubic>();
        let c3 = 80.0 / (7.0 * std::f64::consts::PI);
        for q in [1e-3_f64, 1e-8, 1e-14] {
            let exact = c3 * (-6.0 * q + 9.0 * q * q);
            assert!(
                (s3.dw(q) - exact).abs() < 1e-14 * exact.abs(),
                "{} vs {exact}",
                s3.dw(q)
            );
        }
        // cubic: k(1/2) = 1/8 from both pieces.
        let s = Shape::of::<Cubic>();
        let c = 80.0 / (7.0 * std::f64::consts::PI);
        assert!((s.w(0.5) - c / 8.0).abs() <= 4.0 * f64::EPSILON * c);
    }
}
