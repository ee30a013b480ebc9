//! Dense univariate polynomials with exact rational coefficients, and piecewise polynomials with
//! rational breakpoints: the kernel shapes `k(q)` and the radial antiderivatives `Φ(R)`.

use crate::rational::{display, qi, Q};
use num_traits::{One, Signed, Zero};
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// A polynomial `Σ cₙ xⁿ`; `coeffs[n] = cₙ`, with no trailing zeros (the zero polynomial is empty).
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct UPoly {
    coeffs: Vec<Q>,
}

impl UPoly {
    /// The polynomial with these coefficients (lowest degree first).
    pub fn new(coeffs: Vec<Q>) -> Self {
        let mut p = UPoly { coeffs };
        p.trim();
        p
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        UPoly { coeffs: Vec::new() }
    }

    /// The constant polynomial `c`.
    pub fn constant(c: Q) -> Self {
        UPoly::new(vec![c])
    }

    /// The monomial `c xⁿ`.
    pub fn monomial(c: Q, n: usize) -> Self {
        let mut coeffs = vec![Q::zero(); n + 1];
        coeffs[n] = c;
        UPoly::new(coeffs)
    }

    /// The variable `x`.
    pub fn x() -> Self {
        UPoly::monomial(Q::one(), 1)
    }

    fn trim(&mut self) {
        while self.coeffs.last().is_some_and(Zero::is_zero) {
            self.coeffs.pop();
        }
    }

    /// Coefficients, lowest degree first.
    pub fn coeffs(&self) -> &[Q] {
        &self.coeffs
    }

    /// Coefficient of `xⁿ` (zero beyond the degree).
    pub fn coeff(&self, n: usize) -> Q {
        self.coeffs.get(n).cloned().unwrap_or_else(Q::zero)
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// Degree; `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    /// Exact value at `x` (Horner).
    pub fn eval(&self, x: &Q) -> Q {
        let mut acc = Q::zero();
        for c in self.coeffs.iter().rev() {
            acc = acc * x + c;
        }
        acc
    }

    /// Value at `x` in `f64`, from coefficients rounded to `f64` (for tests and quadrature).
    pub fn eval_f64(&self, x: f64) -> f64 {
        let mut acc = 0.0;
        for c in self.coeffs.iter().rev() {
            acc = acc * x + crate::rational::to_f64(c).unwrap_or(f64::NAN);
        }
        acc
    }

    /// The derivative `p'`.
    pub fn derivative(&self) -> Self {
        UPoly::new(
            self.coeffs
                .iter()
                .enumerate()
                .skip(1)
                .map(|(n, c)| c * qi(n as i64))
                .collect(),
        )
    }

    /// The antiderivative vanishing at 0.
    pub fn antiderivative(&self) -> Self {
        let mut coeffs = vec![Q::zero()];
        coeffs.extend(
            self.coeffs
                .iter()
                .enumerate()
                .map(|(n, c)| c / qi(n as i64 + 1)),
        );
        UPoly::new(coeffs)
    }

    /// `p(x)ᵏ`.
    pub fn pow(&self, k: u32) -> Self {
        let mut acc = UPoly::constant(Q::one());
        for _ in 0..k {
            acc = &acc * self;
        }
        acc
    }

    /// `p · c` for a rational `c`.
    pub fn scale(&self, c: &Q) -> Self {
        UPoly::new(self.coeffs.iter().map(|a| a * c).collect())
    }

    /// `p(x) · xᵏ`.
    pub fn shift(&self, k: usize) -> Self {
        if self.is_zero() {
            return UPoly::zero();
        }
        let mut coeffs = vec![Q::zero(); k];
        coeffs.extend(self.coeffs.iter().cloned());
        UPoly::new(coeffs)
    }

    /// `∫ₐᵇ p(x) dx`, exactly.
    pub fn integrate(&self, a: &Q, b: &Q) -> Q {
        let anti = self.antiderivative();
        anti.eval(b) - anti.eval(a)
    }
}

impl Add for &UPoly {
    type Output = UPoly;
    fn add(self, rhs: &UPoly) -> UPoly {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        UPoly::new((0..n).map(|i| self.coeff(i) + rhs.coeff(i)).collect())
    }
}

impl Sub for &UPoly {
    type Output = UPoly;
    fn sub(self, rhs: &UPoly) -> UPoly {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        UPoly::new((0..n).map(|i| self.coeff(i) - rhs.coeff(i)).collect())
    }
}

impl Mul for &UPoly {
    type Output = UPoly;
    fn mul(self, rhs: &UPoly) -> UPoly {
        if self.is_zero() || rhs.is_zero() {
            return UPoly::zero();
        }
        let mut coeffs = vec![Q::zero(); self.coeffs.len() + rhs.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in rhs.coeffs.iter().enumerate() {
                coeffs[i + j] += a * b;
            }
        }
        UPoly::new(coeffs)
    }
}

impl Neg for &UPoly {
    type Output = UPoly;
    fn neg(self) -> UPoly {
        UPoly::new(self.coeffs.iter().map(|c| -c).collect())
    }
}

macro_rules! by_value {
    ($tr:ident, $f:ident) => {
        impl $tr for UPoly {
            type Output = UPoly;
            fn $f(self, rhs: UPoly) -> UPoly {
                (&self).$f(&rhs)
            }
        }
    };
}
by_value!(Add, add);
by_value!(Sub, sub);
by_value!(Mul, mul);

impl Neg for UPoly {
    type Output = UPoly;
    fn neg(self) -> UPoly {
        -&self
    }
}

impl fmt::Debug for UPoly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UPoly({self})")
    }
}

impl fmt::Display for UPoly {
    /// Plain Unicode, highest degree first: `4q⁵ - 15q⁴ + 20q³ - 10q² + 1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_text("q"))
    }
}

impl UPoly {
    /// Plain Unicode text in the variable `var`, highest degree first.
    pub fn to_text(&self, var: &str) -> String {
        if self.is_zero() {
            return "0".to_string();
        }
        let mut out = String::new();
        for (n, c) in self.coeffs.iter().enumerate().rev() {
            if c.is_zero() {
                continue;
            }
            let negative = c.is_negative();
            let mag = c.abs();
            if out.is_empty() {
                if negative {
                    out.push('-');
                }
            } else {
                out.push_str(if negative { " - " } else { " + " });
            }
            let coeff = display(&mag);
            let coeff = if coeff.contains('/') && n > 0 {
                format!("({coeff})")
            } else {
                coeff
            };
            if n == 0 {
                out.push_str(&coeff);
            } else {
                if !mag.is_one() {
                    out.push_str(&coeff);
                }
                out.push_str(var);
                if n > 1 {
                    out.push_str(&superscript(n));
                }
            }
        }
        out
    }
}

/// `12` → `¹²`.
pub fn superscript(n: usize) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    n.to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// One piece of a piecewise polynomial: `poly` on `[from, to]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Piece {
    /// Left end of the piece.
    pub from: Q,
    /// Right end of the piece.
    pub to: Q,
    /// The polynomial on this piece.
    pub poly: UPoly,
}

/// A piecewise polynomial on `[pieces[0].from, pieces.last().to]`, pieces in increasing order and
/// contiguous (validated by [`crate::spec`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PiecewisePoly {
    /// The pieces, in increasing order.
    pub pieces: Vec<Piece>,
}

impl PiecewisePoly {
    /// Index of the piece containing `x` (the left one at a breakpoint), if any.
    pub fn piece_index(&self, x: &Q) -> Option<usize> {
        self.pieces.iter().position(|p| &p.from <= x && x <= &p.to)
    }

    /// Exact value at `x` (zero outside the pieces).
    pub fn eval(&self, x: &Q) -> Q {
        match self.piece_index(x) {
            Some(i) => self.pieces[i].poly.eval(x),
            None => Q::zero(),
        }
    }

    /// Exact `∫ p(x)·xᵐ dx` over all pieces.
    pub fn moment(&self, m: usize) -> Q {
        self.pieces
            .iter()
            .map(|p| p.poly.shift(m).integrate(&p.from, &p.to))
            .fold(Q::zero(), |a, b| a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rational::q;

    fn p(c: &[i64]) -> UPoly {
        UPoly::new(c.iter().map(|&n| qi(n)).collect())
    }

    #[test]
    fn arithmetic_is_exact() {
        let a = p(&[1, -1]); // 1 - x
        let b = p(&[1, 4]); // 1 + 4x
        let w2 = &a.pow(4) * &b;
        assert_eq!(w2, p(&[1, 0, -10, 20, -15, 4]));
        assert_eq!(w2.derivative(), p(&[0, -20, 60, -60, 20]));
        assert_eq!(w2.antiderivative().derivative(), w2);
        assert_eq!(&w2 - &w2, UPoly::zero());
        assert_eq!(w2.eval(&qi(1)), qi(0));
        assert_eq!(p(&[0, 1]).integrate(&qi(0), &qi(1)), q(1, 2));
    }

    #[test]
    fn display_is_readable() {
        assert_eq!(
            p(&[1, 0, -10, 20, -15, 4]).to_string(),
            "4q⁵ - 15q⁴ + 20q³ - 10q² + 1"
        );
        assert_eq!(
            UPoly::new(vec![q(1, 2), q(-35, 3)]).to_string(),
            "-(35/3)q + 1/2"
        );
    }
}
