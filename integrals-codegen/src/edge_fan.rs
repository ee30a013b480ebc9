//! The sub-integral catalog of the edge reduction: closed-form antiderivatives along an edge.
//!
//! In an edge's own frame (signed distance `d` of its line from the particle, coordinate `s`
//! along it, `ρ = √(d² + s²)`), every edge integrand of docs/design.md §2 is a sum of monomials
//! `dᵃ sᵇ ρᵐ` with exact rational coefficients. This module represents such sums exactly, in a
//! canonical form, integrates them in `s` in closed form and differentiates them back.
//!
//! # Canonical form
//! Elements of `Q[d, d⁻¹, s, ρ, ρ⁻¹] / (ρ² − d² − s²)` are kept as `Σ c · dᵃ sᵇ ρᵐ` with
//! `b ∈ {0, 1}` (every `s²` is rewritten as `ρ² − d²`). Since `d` and `ρ` are algebraically
//! independent and the quotient is free over `Q[d^±, ρ^±]` with basis `{1, s}`, this form is
//! unique: two expressions are equal exactly when their canonical maps are equal. That makes
//! "the derivative of the antiderivative equals the integrand" an exact test.
//!
//! # Antiderivatives
//! ```text
//! ∫ s ρᵐ ds = ρᵐ⁺²/(m+2)                 (m ≠ −2),      ∫ s ρ⁻² ds = ln ρ
//! ∫ ρ⁰ ds = s,   ∫ ρ⁻¹ ds = ln(s + ρ),   ∫ ρ⁻² ds = atan(s/d)/d
//! (m+1) Jₘ = s ρᵐ + m d² Jₘ₋₂            (Jₘ = ∫ ρᵐ ds; upward for m ≥ 1, downward for m ≤ −3)
//! ```
//! The transcendental parts carry coefficients that depend on `d` only.

use crate::rational::{qi, Q};
use num_traits::{One, Zero};
use std::collections::BTreeMap;

/// A monomial `dᵃ sᵇ ρᵐ` with `b ∈ {0, 1}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Mono {
    /// Exponent of `d`.
    pub a: i32,
    /// Exponent of `s` (0 or 1 in canonical form).
    pub b: u8,
    /// Exponent of `ρ`.
    pub m: i32,
}

/// An algebraic expression in canonical form.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Alg {
    terms: BTreeMap<Mono, Q>,
}

/// A Laurent polynomial in `d`: `Σ cₖ dᵏ`.
pub type Laurent = BTreeMap<i32, Q>;

fn add_laurent(l: &mut Laurent, k: i32, c: Q) {
    if c.is_zero() {
        return;
    }
    let e = l.entry(k).or_insert_with(Q::zero);
    *e += c;
    if e.is_zero() {
        l.remove(&k);
    }
}

impl Alg {
    /// The zero expression.
    pub fn zero() -> Self {
        Alg::default()
    }

    /// `c · dᵃ sᵇ ρᵐ` for any `b ≥ 0`, reduced to canonical form.
    pub fn term(c: Q, a: i32, b: u32, m: i32) -> Self {
        let mut out = Alg::zero();
        out.add_term(c, a, b, m);
        out
    }

    /// Adds `c · dᵃ sᵇ ρᵐ` (any `b ≥ 0`), rewriting `s² = ρ² − d²`.
    pub fn add_term(&mut self, c: Q, a: i32, b: u32, m: i32) {
        if c.is_zero() {
            return;
        }
        if b >= 2 {
            self.add_term(c.clone(), a, b - 2, m + 2);
            self.add_term(-c, a + 2, b - 2, m);
            return;
        }
        let key = Mono { a, b: b as u8, m };
        let e = self.terms.entry(key).or_insert_with(Q::zero);
        *e += c;
        if e.is_zero() {
            self.terms.remove(&key);
        }
    }

    /// `self + other`.
    pub fn add(&mut self, other: &Alg) {
        for (k, c) in &other.terms {
            self.add_term(c.clone(), k.a, k.b as u32, k.m);
        }
    }

    /// `self · c · dᵏ`.
    pub fn scaled(&self, c: &Q, k: i32) -> Alg {
        let mut out = Alg::zero();
        for (t, v) in &self.terms {
            out.add_term(v * c, t.a + k, t.b as u32, t.m);
        }
        out
    }

    /// The terms, in canonical order.
    pub fn terms(&self) -> impl Iterator<Item = (&Mono, &Q)> {
        self.terms.iter()
    }

    /// Whether this is zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// `∂/∂s` (with `∂ρ/∂s = s/ρ`).
    pub fn derivative(&self) -> Alg {
        let mut out = Alg::zero();
        for (t, c) in &self.terms {
            if t.b == 1 {
                out.add_term(c.clone(), t.a, 0, t.m);
            }
            if t.m != 0 {
                out.add_term(c * qi(t.m as i64), t.a, t.b as u32 + 1, t.m - 2);
            }
        }
        out
    }

    /// Value at a point, in `f64` (tests only; `ρ` is computed from `d` and `s`).
    pub fn eval_f64(&self, s: f64, d: f64) -> f64 {
        let rho = d.hypot(s);
        self.terms
            .iter()
            .map(|(t, c)| {
                crate::rational::to_f64(c).unwrap_or(f64::NAN)
                    * d.powi(t.a)
                    * s.powi(t.b as i32)
                    * rho.powi(t.m)
            })
            .sum()
    }
}

/// A closed-form antiderivative: `alg + atan·atan(s/d) + log·ln(s + ρ) + log_rho·ln ρ`,
/// the last three with coefficients that are Laurent polynomials in `d`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Antiderivative {
    /// The algebraic part.
    pub alg: Alg,
    /// Coefficient of `atan(s/d)`.
    pub atan: Laurent,
    /// Coefficient of `ln(s + ρ)` (that is, `asinh(s/|d|)` up to a constant).
    pub log: Laurent,
    /// Coefficient of `ln ρ`.
    pub log_rho: Laurent,
}

impl Antiderivative {
    /// `self += c · dᵏ · other`.
    pub fn add_scaled(&mut self, other: &Antiderivative, c: &Q, k: i32) {
        self.alg.add(&other.alg.scaled(c, k));
        for (dst, src) in [
            (&mut self.atan, &other.atan),
            (&mut self.log, &other.log),
            (&mut self.log_rho, &other.log_rho),
        ] {
            for (e, v) in src {
                add_laurent(dst, e + k, v * c);
            }
        }
    }

    /// `∂/∂s`, an algebraic expression:
    /// `∂ atan(s/d) = d/ρ²`, `∂ ln(s + ρ) = 1/ρ`, `∂ ln ρ = s/ρ²`.
    pub fn derivative(&self) -> Alg {
        let mut out = self.alg.derivative();
        for (k, c) in &self.atan {
            out.add_term(c.clone(), k + 1, 0, -2);
        }
        for (k, c) in &self.log {
            out.add_term(c.clone(), *k, 0, -1);
        }
        for (k, c) in &self.log_rho {
            out.add_term(c.clone(), *k, 1, -2);
        }
        out
    }

    /// The smallest power of `d` anywhere (generated code needs it to be `≥ 0`).
    pub fn min_d_power(&self) -> Option<i32> {
        let alg = self.alg.terms.keys().map(|t| t.a);
        let tr = self
            .atan
            .keys()
            .chain(self.log.keys())
            .chain(self.log_rho.keys())
            .copied();
        alg.chain(tr).min()
    }
}

/// `Jₘ = ∫ ρᵐ ds`, memoised by the caller through [`Integrator`].
#[derive(Debug, Default)]
pub struct Integrator {
    memo: BTreeMap<i32, Antiderivative>,
}

impl Integrator {
    /// A fresh integrator.
    pub fn new() -> Self {
        Integrator::default()
    }

    /// `∫ ρᵐ ds`.
    pub fn j(&mut self, m: i32) -> Antiderivative {
        if let Some(v) = self.memo.get(&m) {
            return v.clone();
        }
        let mut out = Antiderivative::default();
        match m {
            0 => out.alg.add_term(Q::one(), 0, 1, 0),
            -1 => add_laurent(&mut out.log, 0, Q::one()),
            -2 => add_laurent(&mut out.atan, -1, Q::one()),
            m if m >= 1 => {
                // (m+1) Jₘ = s ρᵐ + m d² Jₘ₋₂
                let inv = Q::one() / qi(m as i64 + 1);
                out.alg.add_term(inv.clone(), 0, 1, m);
                let lower = self.j(m - 2);
                out.add_scaled(&lower, &(inv * qi(m as i64)), 2);
            }
            m => {
                // With m' = m + 2 ≤ −1: Jₘ = ((m'+1) J_{m'} − s ρ^{m'}) / (m' d²)
                let mp = m + 2;
                let inv = Q::one() / qi(mp as i64);
                let upper = self.j(mp);
                out.add_scaled(&upper, &(inv.clone() * qi(mp as i64 + 1)), -2);
                out.alg.add_term(-inv, -2, 1, mp);
            }
        }
        self.memo.insert(m, out.clone());
        out
    }

    /// `∫ c · dᵃ sᵇ ρᵐ ds` for a canonical monomial (`b ∈ {0, 1}`).
    pub fn monomial(&mut self, c: &Q, t: Mono) -> Antiderivative {
        let mut out = Antiderivative::default();
        if t.b == 1 {
            if t.m == -2 {
                add_laurent(&mut out.log_rho, t.a, c.clone());
            } else {
                out.alg.add_term(c / qi(t.m as i64 + 2), t.a, 0, t.m + 2);
            }
        } else {
            let j = self.j(t.m);
            out.add_scaled(&j, c, t.a);
        }
        out
    }

    /// `∫ e ds` for a canonical expression.
    pub fn integrate(&mut self, e: &Alg) -> Antiderivative {
        let mut out = Antiderivative::default();
        for (t, c) in e.terms() {
            let part = self.monomial(c, *t);
            out.add_scaled(&part, &Q::one(), 0);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rational::q;

    #[test]
    fn canonical_form_is_unique_on_pythagoras() {
        // d²ρ⁻² + s²ρ⁻² = 1
        let mut e = Alg::term(qi(1), 2, 0, -2);
        e.add_term(qi(1), 0, 2, -2);
        assert_eq!(e, Alg::term(qi(1), 0, 0, 0));
    }

    #[test]
    fn j_recurrences_differentiate_back_exactly() {
        let mut int = Integrator::new();
        for m in -9..=15 {
            let j = int.j(m);
            assert_eq!(j.derivative(), Alg::term(qi(1), 0, 0, m), "m = {m}");
        }
    }

    #[test]
    fn monomials_with_prefactors_differentiate_back_exactly() {
        let mut int = Integrator::new();
        for a in 0..4 {
            for b in 0..3u32 {
                for m in -6..8 {
                    let e = Alg::term(q(3, 7), a, b, m);
                    let anti = int.integrate(&e);
                    assert_eq!(anti.derivative(), e, "a={a} b={b} m={m}");
                }
            }
        }
    }

    #[test]
    fn known_closed_forms() {
        let mut int = Integrator::new();
        // ∫ ρ ds = (sρ + d² ln(s+ρ))/2
        let j1 = int.j(1);
        assert_eq!(j1.alg, Alg::term(q(1, 2), 0, 1, 1));
        assert_eq!(j1.log, Laurent::from([(2, q(1, 2))]));
        // ∫ ρ⁻⁴ ds = s/(2d²ρ²) + atan(s/d)/(2d³)
        let jm4 = int.j(-4);
        assert_eq!(jm4.alg, Alg::term(q(1, 2), -2, 1, -2));
        assert_eq!(jm4.atan, Laurent::from([(-3, q(1, 2))]));
    }
}
