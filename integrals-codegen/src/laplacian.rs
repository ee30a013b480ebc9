//! The Laplacian twin of a kernel: the viscous weight `ψ(q) = −k'(q)/q` as a kernel of its own,
//! where it is a polynomial, so that the boundary part of the SPH Laplacian is a polynomial-kernel
//! integral with the same closed forms (and runtime) as the kernel itself.
//!
//! # Formula
//! The SPH Laplacian (Brookshaw 1985; Cleary & Monaghan 1999) of a field `f`, in its continuous
//! form with the kernel `W(x, h) = w(|x|/h)/h²`:
//! ```text
//! ∇²f(x) ≈ 2 ∫ (f(x') − f(x)) F(|x − x'|) dx',   F(r) = −(x − x')·∇ₓW / r² = −w'(q)/(q h⁴)
//! ```
//! (`q = r/h`; exact for quadratic `f`, since `2π ∫₀¹ q² (−w'(q)) dq = 2π · 2∫₀¹ q w dq = 2`).
//! With `w = C k` and `ψ = −k'/q`, normalised as every kernel (`w_ψ = C_ψ ψ`,
//! `C_ψ = 1/(2π ∫₀¹ ψ q dq)`):
//! ```text
//! −w'(q)/q = C ψ(q) = (C/C_ψ) w_ψ(q),   so   F(r) = (C/C_ψ) W_ψ(r, h) / h²
//! ```
//! and the wall integrals `∫_T F` and `∫_T λᵢ F` are the twin's `M0` and `Vᵢ` times
//! `(C/C_ψ)/h²`. The ratio `C/C_ψ` is rational (both carry the same `1/π`).
//!
//! `ψ` is a polynomial on a piece exactly when `k'` has no constant term there: on every piece
//! of the Wendland functions and `poly6`, but not on the outer pieces of the B-splines
//! (`k = (1 − q)³` has `k'(q)/q = −3(1 − q)²/q`), which have no twin (an error naming the piece).
//! Continuity of `ψ` and `ψ(1) = 0` (which need `k'` continuous and `k'(1) = 0`) are checked by
//! [`crate::derive()`] on the twin, as for any kernel.
//!
//! # References
//! L. Brookshaw, "A method of calculating radiative heat diffusion in particle simulations",
//! Proc. ASA 6 (1985); P. W. Cleary, J. J. Monaghan, "Conduction modelling using smoothed
//! particle hydrodynamics", J. Comput. Phys. 148 (1999).

use crate::derive::{derive, KernelPlan};
use crate::error::{CodegenError, PiecePart};
use crate::rational::{display, Q};
use crate::spec::{KernelSpec, PieceSpec};
use num_traits::Zero;

/// A kernel's Laplacian twin: its plan, and `C/C_ψ`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LaplacianTwin {
    /// The twin `ψ = −k'/q` as a kernel, named `type_name`.
    pub plan: KernelPlan,
    /// `C/C_ψ`: `−w'(q)/q = scale · w_ψ(q)` (a rational; no `π`).
    pub scale: Q,
}

/// The Laplacian twin of the kernel `plan`, as the kernel `type_name` (its tool name the
/// kernel's with `-laplacian` appended). Errors name the piece where `k'(q)/q` is not a
/// polynomial.
pub fn laplacian_twin(
    plan: &KernelPlan,
    type_name: &str,
) -> Result<LaplacianTwin, Vec<CodegenError>> {
    let mut errors = Vec::new();
    let mut pieces = Vec::with_capacity(plan.pieces.len());
    for (i, p) in plan.pieces.iter().enumerate() {
        let dk = p.k.derivative();
        let c0 = dk.coeff(0);
        if !c0.is_zero() {
            errors.push(CodegenError::piece(
                i,
                PiecePart::Body,
                format!(
                    "this kernel has no Laplacian twin: k'(q)/q is not a polynomial on the piece \
                     from {} to {} (k' has the constant term {})",
                    display(&p.from),
                    display(&p.to),
                    display(&c0)
                ),
            ));
            continue;
        }
        // ψ = −k'(q)/q: the coefficients of k' moved down one power, negated.
        let psi = crate::poly::UPoly::new(
            dk.coeffs()
                .iter()
                .skip(1)
                .map(|c| -c.clone())
                .collect::<Vec<Q>>(),
        );
        pieces.push(PieceSpec {
            from: p.from.clone(),
            to: p.to.clone(),
            text: ascii(&psi),
        });
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let spec = KernelSpec {
        type_name: type_name.to_string(),
        name: format!("{}-laplacian", plan.name),
        docs: vec![
            format!(
                " The Laplacian twin of [`{}`]: `ψ(q) = −k'(q)/q`, normalised, so that",
                plan.type_name
            ),
            format!(
                " `−w'(q)/q = TWIN_SCALE · w_ψ(q)` (`integrals::Laplacian`). Derived by the engine from `{}`.",
                plan.pieces
                    .iter()
                    .map(|p| p.text.as_str())
                    .collect::<Vec<_>>()
                    .join("`, `")
            ),
        ],
        pieces,
    };
    let twin = derive(&spec).map_err(|errs| {
        errs.into_iter()
            .map(|mut e| {
                e.message = format!(
                    "its Laplacian twin −k'(q)/q = {}: {}",
                    twin_text(&spec),
                    e.message
                );
                e
            })
            .collect::<Vec<_>>()
    })?;
    let scale = &plan.normalization / &twin.normalization;
    Ok(LaplacianTwin { plan: twin, scale })
}

/// `p` as declaration text the parser reads back (ASCII powers, highest degree first):
/// `-20 q^3 + 60 q^2 - 60 q + 20`, fractions in parentheses.
fn ascii(p: &crate::poly::UPoly) -> String {
    let mut out = String::new();
    for (n, c) in p.coeffs().iter().enumerate().rev() {
        if c.is_zero() {
            continue;
        }
        let sign = if c < &Q::zero() { "-" } else { "+" };
        if out.is_empty() {
            if sign == "-" {
                out.push('-');
            }
        } else {
            out.push_str(&format!(" {sign} "));
        }
        let mag = display(&if c < &Q::zero() {
            -c.clone()
        } else {
            c.clone()
        });
        if mag.contains('/') {
            out.push_str(&format!("({mag})"));
        } else {
            out.push_str(&mag);
        }
        match n {
            0 => {}
            1 => out.push_str(" q"),
            _ => out.push_str(&format!(" q^{n}")),
        }
    }
    if out.is_empty() {
        out.push('0');
    }
    out
}

/// The twin's pieces as text, for its errors.
fn twin_text(spec: &KernelSpec) -> String {
    spec.pieces
        .iter()
        .map(|p| p.text.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rational::{q, qi};
    use crate::spec::KernelSpec;

    fn twin_of(text: &str) -> LaplacianTwin {
        let plan = derive(&KernelSpec::single("K", text)).unwrap();
        laplacian_twin(&plan, "KLaplacian").unwrap()
    }

    /// `ψ = −k'/q` exactly: `ψ(q) q = −k'(q)` as polynomials, piece by piece, and the scale
    /// makes `−w'(q)/q = scale · w_ψ(q)`, i.e. `−C k'(q) = scale · C_ψ ψ(q) q`.
    #[test]
    fn the_twin_is_minus_k_prime_over_q_and_its_scale_matches_the_normalisations() {
        for text in [
            "(1 - q)^4 (1 + 4q)",
            "(1 - q)^6 (1 + 6q + 35/3 q^2)",
            "(1 - q)^8 (1 + 8q + 25q^2 + 32q^3)",
            "(1 - q^2)^3",
        ] {
            let plan = derive(&KernelSpec::single("K", text)).unwrap();
            let twin = laplacian_twin(&plan, "KLaplacian").unwrap();
            assert_eq!(twin.plan.pieces.len(), 1);
            let psi = &twin.plan.pieces[0].k;
            let k = &plan.pieces[0].k;
            assert_eq!(psi.shift(1), k.derivative().scale(&qi(-1)), "{text}");
            // −C k' = scale C_ψ ψ q
            let lhs = k.derivative().scale(&-plan.normalization.clone());
            let rhs = psi
                .shift(1)
                .scale(&(&twin.scale * &twin.plan.normalization));
            assert_eq!(lhs, rhs, "{text}");
            assert_eq!(twin.plan.name, "k-laplacian");
        }
    }

    /// An identity the scale must satisfy independently of the normalisations: the SPH
    /// Laplacian is exact for `f = |x|²` (`∇²f = 4`), i.e. `2 · 2π ∫₀¹ q² · (−w'(q)/q) q dq = 4`
    /// with `−w'(q)/q = scale · C_ψ ψ(q)`: `∫₀¹ q³ ψ dq = 1/(π scale C_ψ)`, in `π`-free form
    /// `∫₀¹ q³ ψ dq · scale · c_ψ = 1` (`C_ψ = c_ψ/π`).
    #[test]
    fn the_twin_reproduces_the_laplacian_of_a_quadratic() {
        for text in [
            "(1 - q)^4 (1 + 4q)",
            "(1 - q)^6 (1 + 6q + 35/3 q^2)",
            "(1 - q^2)^3",
        ] {
            let t = twin_of(text);
            let psi = &t.plan.pieces[0].k;
            let m3 = psi.shift(3).integrate(&qi(0), &qi(1));
            assert_eq!(m3 * &t.scale * &t.plan.normalization, qi(1), "{text}");
        }
    }

    #[test]
    fn wendland2_twin_is_twenty_times_one_minus_q_cubed() {
        let t = twin_of("(1 - q)^4 (1 + 4q)");
        let want = crate::parse::parse_polynomial("20 (1 - q)^3").unwrap();
        assert_eq!(t.plan.pieces[0].k, want);
        // C = 7/π, C_ψ = 1/(2π ∫ 20(1−q)³ q dq) = 1/(2π) (20/20)⁻¹ = 1/(2π): scale = 14.
        assert_eq!(t.plan.normalization, q(1, 2));
        assert_eq!(t.scale, qi(14));
    }

    #[test]
    fn a_b_spline_has_no_twin_and_the_error_names_the_outer_piece() {
        let spec = KernelSpec {
            type_name: "Cubic".into(),
            name: "cubic".into(),
            docs: vec![],
            pieces: vec![
                PieceSpec {
                    from: qi(0),
                    to: q(1, 2),
                    text: "(1 - q)^3 - 4(1/2 - q)^3".into(),
                },
                PieceSpec {
                    from: q(1, 2),
                    to: qi(1),
                    text: "(1 - q)^3".into(),
                },
            ],
        };
        let plan = derive(&spec).unwrap();
        let errs = laplacian_twin(&plan, "CubicLaplacian").unwrap_err();
        assert_eq!(errs.len(), 1);
        match &errs[0].location {
            crate::error::Loc::Piece { index, .. } => assert_eq!(*index, 1),
            other => panic!("{other:?}"),
        }
        assert!(
            errs[0].message.contains("no Laplacian twin"),
            "{}",
            errs[0].message
        );
    }

    /// A kernel whose `k'` does not vanish at 1 gives a twin with `ψ(1) ≠ 0`: the twin's own
    /// derivation refuses it.
    #[test]
    fn a_kernel_with_a_kink_at_its_edge_has_no_twin() {
        let plan = derive(&KernelSpec::single("K", "(1 - q^2)")).unwrap();
        let errs = laplacian_twin(&plan, "KL").unwrap_err();
        assert!(
            errs[0].message.contains("vanish at q = 1"),
            "{}",
            errs[0].message
        );
    }
}
