//! Exact identities of the derived plans, all in rational arithmetic: the first of the
//! engine's three test layers (exact `assert_eq!` on rationals here; snapshots of the rendered
//! code in `snapshots.rs`; behaviour against the reference quadrature in the workspace `tests`
//! crate).
//!
//! For every zone of every built-in kernel, and for randomly generated polynomial kernels:
//! * every edge antiderivative, differentiated back by the engine, is its integrand, exactly;
//! * every integrand is the definition of docs/design.md §2, `dᵃ sᵇ ρᵐ · Φ(ρ)` with the
//!   prefactors written out here from `û = (d, s)/ρ`, rebuilt from `Φ`;
//! * `Φ' ` is the radial integrand of docs/design.md §1 (computed here from `k` without the
//!   engine's calculus), `Φ(0) = 0`, `Φ` is continuous across breakpoints and constant outside;
//! * `Φ_M0(1) = 1/(2π)`, `Φ_G0(1) = C ∫₀¹ k dq`, `Φ_G1(1) = 1/π` (so the whole disc has
//!   `G1 = I`).
//!
//! Then the constants against the table of docs/design.md §1, the one-time rounding of every
//! emitted literal, determinism, and the location and wording of every validation error.

use integrals_codegen::derive::KernelPlan;
use integrals_codegen::edge_fan::Alg;
use integrals_codegen::poly::UPoly;
use integrals_codegen::rational::{
    display_over_pi, over_pi_to_f64, q, qi, to_decimal_string, to_f64, Q,
};
use integrals_codegen::{
    derive, render, CodegenError, EmitOptions, KernelSpec, Loc, PiecePart, PieceSpec, Primitive,
};
use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};
use proc_macro2::{TokenStream, TokenTree};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

// ---------------------------------------------------------------------------------------------
// Independent helpers (no engine calculus)
// ---------------------------------------------------------------------------------------------

/// The polynomial with these coefficients, lowest degree first.
fn poly(c: &[Q]) -> UPoly {
    UPoly::new(c.to_vec())
}

/// `a + b q`.
fn lin(a: Q, b: Q) -> UPoly {
    poly(&[a, b])
}

/// `pⁿ` by repeated multiplication.
fn pow(p: &UPoly, n: u32) -> UPoly {
    (0..n).fold(UPoly::constant(qi(1)), |acc, _| &acc * p)
}

/// `p'`, coefficient by coefficient.
fn d_dq(p: &UPoly) -> UPoly {
    let c = p.coeffs();
    poly(
        &(1..c.len())
            .map(|n| &c[n] * qi(n as i64))
            .collect::<Vec<_>>(),
    )
}

/// `p(x)`, summing `cₙ xⁿ` (not Horner, so not the engine's `eval`).
fn at(p: &UPoly, x: &Q) -> Q {
    p.coeffs()
        .iter()
        .enumerate()
        .fold(Q::zero(), |acc, (n, c)| {
            acc + c * num_traits::pow(x.clone(), n)
        })
}

/// `∫ₐᵇ p(x)·xᵏ dx`, term by term.
fn moment(p: &UPoly, k: usize, a: &Q, b: &Q) -> Q {
    p.coeffs()
        .iter()
        .enumerate()
        .fold(Q::zero(), |acc, (n, c)| {
            let e = n + k + 1;
            acc + c * (num_traits::pow(b.clone(), e) - num_traits::pow(a.clone(), e)) / qi(e as i64)
        })
}

/// The radial integrand `f_P(r)·r` of docs/design.md §1–2 (times `π`), from the shape `k`:
/// `M0: w r`, `M1: w r²`, `G0: −w' r`, `G1: −w' r²` with `w = c k`.
fn radial(prim: usize, c: &Q, k: &UPoly) -> UPoly {
    let r = UPoly::x();
    let w = k.scale(c);
    let dw = d_dq(&w);
    match prim {
        0 => &w * &r,
        1 => &(&w * &r) * &r,
        2 => -(&dw * &r),
        3 => -(&(&dw * &r) * &r),
        _ => unreachable!(),
    }
}

/// The edge prefactors `(a, b, m)` of `dᵃ sᵇ ρᵐ`, from `(d/ρ²)·Y(û)` with `û = (d, s)/ρ`:
/// `Y = 1` (M0), `Y = û` (M1, G0), `Y = (û_ν², û_ν û_e, û_e²)` (G1).
fn prefactors(prim: usize) -> Vec<(i32, u32, i32)> {
    match prim {
        0 => vec![(1, 0, -2)],
        1 | 2 => vec![(2, 0, -3), (1, 1, -3)],
        3 => vec![(3, 0, -4), (2, 1, -4), (1, 2, -4)],
        _ => unreachable!(),
    }
}

// ---------------------------------------------------------------------------------------------
// The built-in kernels (texts as in integrals/src/kernels/*.rs)
// ---------------------------------------------------------------------------------------------

/// A kernel spec with its pieces as `(from, to, text)`.
fn spec(type_name: &str, pieces: &[(Q, Q, &str)]) -> KernelSpec {
    KernelSpec {
        type_name: type_name.to_string(),
        name: type_name.to_lowercase(),
        docs: vec![format!(" {type_name}.")],
        pieces: pieces
            .iter()
            .map(|(from, to, text)| PieceSpec {
                from: from.clone(),
                to: to.clone(),
                text: text.to_string(),
            })
            .collect(),
    }
}

/// One built-in kernel: its spec, the expected pieces `k` (built here by polynomial arithmetic
/// from the table of docs/design.md §1, not parsed), and the expected `c` of `C = c/π` with its
/// text.
struct BuiltIn {
    spec: KernelSpec,
    ks: Vec<UPoly>,
    c: Q,
    c_text: &'static str,
}

fn one_minus_q() -> UPoly {
    lin(qi(1), qi(-1))
}

fn builtins() -> Vec<BuiltIn> {
    let z = qi(0);
    let one = qi(1);
    let omq = one_minus_q();
    // (b − q)
    let bmq = |b: Q| lin(b, qi(-1));
    let w2 = &pow(&omq, 4) * &lin(qi(1), qi(4));
    let w4 = &pow(&omq, 6) * &poly(&[qi(1), qi(6), q(35, 3)]);
    let w6 = &pow(&omq, 8) * &poly(&[qi(1), qi(8), qi(25), qi(32)]);
    let c_outer = pow(&omq, 3);
    let c_inner = &c_outer - &pow(&bmq(q(1, 2)), 3).scale(&qi(4));
    let q_outer = pow(&omq, 5);
    let q_mid = &q_outer - &pow(&bmq(q(2, 3)), 5).scale(&qi(6));
    let q_inner = &q_mid + &pow(&bmq(q(1, 3)), 5).scale(&qi(15));
    let p6 = pow(&poly(&[qi(1), qi(0), qi(-1)]), 3);
    vec![
        BuiltIn {
            spec: spec(
                "Wendland2",
                &[(z.clone(), one.clone(), "(1 - q)^4 (1 + 4q)")],
            ),
            ks: vec![w2],
            c: qi(7),
            c_text: "7/π",
        },
        BuiltIn {
            spec: spec(
                "Wendland4",
                &[(z.clone(), one.clone(), "(1 - q)^6 (1 + 6q + 35/3 q^2)")],
            ),
            ks: vec![w4],
            c: qi(9),
            c_text: "9/π",
        },
        BuiltIn {
            spec: spec(
                "Wendland6",
                &[(z.clone(), one.clone(), "(1 - q)^8 (1 + 8q + 25q^2 + 32q^3)")],
            ),
            ks: vec![w6],
            c: q(78, 7),
            c_text: "78/(7π)",
        },
        BuiltIn {
            spec: spec(
                "Cubic",
                &[
                    (z.clone(), q(1, 2), "(1 - q)^3 - 4(1/2 - q)^3"),
                    (q(1, 2), one.clone(), "(1 - q)^3"),
                ],
            ),
            ks: vec![c_inner, c_outer],
            c: q(80, 7),
            c_text: "80/(7π)",
        },
        BuiltIn {
            spec: spec(
                "Quintic",
                &[
                    (
                        z.clone(),
                        q(1, 3),
                        "(1 - q)^5 - 6(2/3 - q)^5 + 15(1/3 - q)^5",
                    ),
                    (q(1, 3), q(2, 3), "(1 - q)^5 - 6(2/3 - q)^5"),
                    (q(2, 3), one.clone(), "(1 - q)^5"),
                ],
            ),
            ks: vec![q_inner, q_mid, q_outer],
            c: q(15309, 478),
            c_text: "15309/(478π)",
        },
        BuiltIn {
            spec: spec("Poly6", &[(z, one, "(1 - q^2)^3")]),
            ks: vec![p6],
            c: qi(4),
            c_text: "4/π",
        },
    ]
}

// ---------------------------------------------------------------------------------------------
// (a) Exact identities of a plan
// ---------------------------------------------------------------------------------------------

/// Checks every exact identity of `plan` against the expected pieces `ks` of the spec.
/// Returns the first failure as text (so proptest can shrink on it).
fn check_plan(plan: &KernelPlan, spec: &KernelSpec, ks: &[UPoly]) -> Result<(), String> {
    macro_rules! ensure {
        ($cond:expr, $($fmt:tt)*) => {
            if !$cond {
                return Err(format!("{}: {}", plan.name, format!($($fmt)*)));
            }
        };
    }
    let n = ks.len();
    ensure!(plan.pieces.len() == n, "{} pieces", plan.pieces.len());
    ensure!(plan.zones.len() == n + 1, "{} zones", plan.zones.len());
    for (j, (p, k)) in plan.pieces.iter().zip(ks).enumerate() {
        ensure!(&p.k == k, "piece {j}: parsed {} , expected {}", p.k, k);
        ensure!(
            p.from == spec.pieces[j].from && p.to == spec.pieces[j].to,
            "piece {j} ends"
        );
    }
    // C = 1 / (2π ∫₀¹ k q dq), computed here.
    let m1: Q = plan
        .pieces
        .iter()
        .zip(ks)
        .map(|(p, k)| moment(k, 1, &p.from, &p.to))
        .fold(Q::zero(), |a, b| a + b);
    let c = Q::one() / (qi(2) * m1);
    ensure!(
        plan.normalization == c,
        "C = {} ≠ {}",
        plan.normalization,
        c
    );

    for (pi, prim) in Primitive::ALL.iter().enumerate() {
        ensure!(
            prim.components() == prefactors(pi).as_slice(),
            "{:?} prefactors {:?}",
            prim,
            prim.components()
        );
        // Φ per zone: Φ' = radial integrand, Φ(0) = 0, continuous, constant outside.
        let phi0 = &plan.zones[0].phi[pi];
        ensure!(
            at(phi0, &qi(0)).is_zero(),
            "{prim:?}: Φ(0) = {}",
            at(phi0, &qi(0))
        );
        for (j, k) in ks.iter().enumerate() {
            let zone = &plan.zones[j];
            ensure!(
                zone.outer.as_ref() == Some(&plan.pieces[j].to),
                "zone {j} outer"
            );
            let expected = radial(pi, &c, k);
            ensure!(
                d_dq(&zone.phi[pi]) == expected,
                "{prim:?} zone {j}: Φ' = {} but the radial integrand is {}",
                d_dq(&zone.phi[pi]),
                expected
            );
            let b = &plan.pieces[j].to;
            let next = &plan.zones[j + 1].phi[pi];
            ensure!(
                at(&zone.phi[pi], b) == at(next, b),
                "{prim:?}: Φ jumps at R = {b}: {} vs {}",
                at(&zone.phi[pi], b),
                at(next, b)
            );
        }
        let outside = &plan.zones[n];
        ensure!(outside.outer.is_none(), "outside zone has an outer radius");
        let phi_1 = at(&plan.zones[n - 1].phi[pi], &qi(1));
        ensure!(
            outside.phi[pi] == UPoly::constant(phi_1.clone()),
            "{prim:?}: outside Φ = {}",
            outside.phi[pi]
        );
        ensure!(plan.phi_one[pi] == phi_1, "{prim:?}: phi_one");

        // Edge components: integrand = definition, anti' = integrand.
        for (z, zone) in plan.zones.iter().enumerate() {
            let comps = &zone.prims[pi];
            let pre = prefactors(pi);
            ensure!(
                comps.len() == pre.len(),
                "{prim:?} zone {z}: {} comps",
                comps.len()
            );
            for (ci, (comp, &(a, b, m))) in comps.iter().zip(&pre).enumerate() {
                let mut def = Alg::zero();
                for (k, coeff) in zone.phi[pi].coeffs().iter().enumerate() {
                    def.add(&Alg::term(coeff.clone(), a, b, m + k as i32));
                }
                ensure!(
                    def.is_zero() == zone.phi[pi].is_zero(),
                    "{prim:?} zone {z} comp {ci}: the integrand of a non-zero Φ is zero"
                );
                ensure!(
                    comp.integrand == def,
                    "{prim:?} zone {z} comp {ci}: integrand is not d^{a} s^{b} ρ^{m} Φ"
                );
                ensure!(
                    comp.anti.derivative() == comp.integrand,
                    "{prim:?} zone {z} comp {ci}: the antiderivative does not differentiate back"
                );
                // What the runtime evaluates: no negative powers of d, no ln ρ.
                ensure!(
                    !matches!(comp.anti.min_d_power(), Some(k) if k < 0)
                        && comp.anti.log_rho.is_empty(),
                    "{prim:?} zone {z} comp {ci}: unexpected form"
                );
            }
        }
    }
    // Φ_M0(1) = 1/(2π); Φ_G0(1) = C ∫₀¹ k dq (w(1) = 0); Φ_G1(1) = 2 Φ_M0(1) = 1/π.
    ensure!(
        plan.phi_one[0] == q(1, 2),
        "Φ_M0(1) = {}/π",
        plan.phi_one[0]
    );
    let m0: Q = plan
        .pieces
        .iter()
        .zip(ks)
        .map(|(p, k)| moment(k, 0, &p.from, &p.to))
        .fold(Q::zero(), |a, b| a + b);
    ensure!(
        plan.phi_one[2] == &c * &m0,
        "Φ_G0(1) = {}/π",
        plan.phi_one[2]
    );
    ensure!(plan.phi_one[3] == qi(1), "Φ_G1(1) = {}/π", plan.phi_one[3]);
    ensure!(plan.g1_disc == qi(1), "g1_disc = {}", plan.g1_disc);
    Ok(())
}

#[test]
fn builtin_antiderivatives_differentiate_back_exactly() {
    for b in builtins() {
        let plan = derive(&b.spec).unwrap_or_else(|e| panic!("{}: {e:?}", b.spec.name));
        check_plan(&plan, &b.spec, &b.ks).unwrap_or_else(|e| panic!("{e}"));
        // No component of a built-in kernel is trivially zero.
        for zone in &plan.zones {
            for comp in zone.prims.iter().flatten() {
                assert!(!comp.integrand.is_zero(), "{}", plan.name);
            }
        }
    }
}

/// The identities are not vacuous: a perturbed antiderivative no longer differentiates back.
#[test]
fn a_wrong_antiderivative_is_caught() {
    let b = &builtins()[0];
    let plan = derive(&b.spec).unwrap();
    let comp = &plan.zones[0].prims[0][0];
    let mut bad = comp.anti.clone();
    bad.alg.add_term(q(1, 1_000_000), 0, 0, 1);
    assert_ne!(bad.derivative(), comp.integrand);
    let mut bad = comp.anti.clone();
    let (k, v) = bad.log.iter().next().map(|(k, v)| (*k, v.clone())).unwrap();
    bad.log.insert(k, v + q(1, 1_000_000));
    assert_ne!(bad.derivative(), comp.integrand);
    // The outside zone: Φ is the constant Φ(1), the antiderivative is an `atan`.
    let comp = &plan.zones[1].prims[0][0];
    assert!(comp.anti.alg.is_zero() && comp.anti.log.is_empty());
    let mut bad = comp.anti.clone();
    let (k, v) = bad
        .atan
        .iter()
        .next()
        .map(|(k, v)| (*k, v.clone()))
        .unwrap();
    bad.atan.insert(k, v + q(1, 1_000_000));
    assert_ne!(bad.derivative(), comp.integrand);
}

// ---------------------------------------------------------------------------------------------
// (a) Random kernels
// ---------------------------------------------------------------------------------------------

/// A small rational `n/d` with `d ≥ 1`.
fn small_q() -> impl Strategy<Value = (i64, i64)> {
    (-6i64..=6, 1i64..=4)
}

fn text_of(x: &Q) -> String {
    format!("({}/{})", x.numer(), x.denom())
}

/// `(1 − q)^m · P(q)`, `P` random; returns the spec and the expected `k`, or `None` when
/// `∫ k q dq = 0` (the sign of `P` is flipped to make the moment positive).
fn single_piece(m: u32, p: &[(i64, i64)], star: bool) -> Option<(KernelSpec, UPoly)> {
    let coeffs: Vec<Q> = p.iter().map(|&(n, d)| q(n, d)).collect();
    let mut pp = poly(&coeffs);
    let mut k = &pow(&one_minus_q(), m) * &pp;
    let mom = moment(&k, 1, &qi(0), &qi(1));
    if mom.is_zero() {
        return None;
    }
    if mom.is_negative() {
        pp = -pp;
        k = -k;
    }
    let terms: Vec<String> = pp
        .coeffs()
        .iter()
        .enumerate()
        .map(|(i, c)| match (i, star) {
            (0, _) => text_of(c),
            (_, true) => format!("{}*q^{i}", text_of(c)),
            (_, false) => format!("{} q^{i}", text_of(c)),
        })
        .collect();
    let body = if terms.is_empty() {
        "0".to_string()
    } else {
        terms.join(" + ")
    };
    let text = format!("(1 - q)^{m} ({body})");
    Some((spec("Random", &[(qi(0), qi(1), &text)]), k))
}

/// `Σᵢ aᵢ (bᵢ − q)ⁿ₊` with `b₀ = 1` and the interior breakpoints `bᵢ`, like the B-splines;
/// returns the spec and the expected piece polynomials, or `None` for a zero moment.
fn truncated_powers(
    n: u32,
    interior: &[(i64, i64)],
    coeffs: &[(i64, i64)],
) -> Option<(KernelSpec, Vec<UPoly>)> {
    let mut bs: Vec<Q> = interior.iter().map(|&(a, b)| q(a, b)).collect();
    bs.sort();
    bs.dedup();
    // Terms: (coefficient, knot); knot 1 first.
    let mut knots = vec![qi(1)];
    knots.extend(bs.iter().cloned());
    let mut a: Vec<Q> = knots
        .iter()
        .zip(coeffs.iter().cycle())
        .map(|(_, &(x, y))| q(x, y))
        .collect();
    let mut ends = vec![qi(0)];
    ends.extend(bs.iter().cloned());
    ends.push(qi(1));
    let pieces = |a: &[Q]| -> Vec<UPoly> {
        (0..ends.len() - 1)
            .map(|j| {
                knots
                    .iter()
                    .zip(a)
                    .filter(|(b, _)| **b >= ends[j + 1])
                    .fold(UPoly::zero(), |acc, (b, c)| {
                        &acc + &pow(&lin(b.clone(), qi(-1)), n).scale(c)
                    })
            })
            .collect()
    };
    let mut ks = pieces(&a);
    let mom: Q = ks
        .iter()
        .enumerate()
        .map(|(j, k)| moment(k, 1, &ends[j], &ends[j + 1]))
        .fold(Q::zero(), |x, y| x + y);
    if mom.is_zero() {
        return None;
    }
    if mom.is_negative() {
        a = a.iter().map(|x| -x).collect();
        ks = pieces(&a);
    }
    let mut specs = Vec::new();
    for j in 0..ends.len() - 1 {
        let terms: Vec<String> = knots
            .iter()
            .zip(&a)
            .filter(|(b, _)| **b >= ends[j + 1])
            .map(|(b, c)| format!("{}({} - q)^{n}", text_of(c), text_of(b)))
            .collect();
        specs.push((ends[j].clone(), ends[j + 1].clone(), terms.join(" + ")));
    }
    let pieces: Vec<(Q, Q, &str)> = specs
        .iter()
        .map(|(f, t, s)| (f.clone(), t.clone(), s.as_str()))
        .collect();
    Some((spec("Spline", &pieces), ks))
}

fn config() -> Config {
    Config {
        cases: 128,
        rng_seed: RngSeed::Fixed(0x5eed_2d5f),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_single_piece_kernels(
        m in 1u32..=4,
        p in prop::collection::vec(small_q(), 1..=4),
        star in any::<bool>(),
    ) {
        let Some((spec, k)) = single_piece(m, &p, star) else {
            return Err(TestCaseError::reject("zero moment"));
        };
        let plan = derive(&spec).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
        check_plan(&plan, &spec, &[k]).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn random_piecewise_kernels(
        n in 1u32..=5,
        interior in prop::collection::vec((2i64..=8).prop_flat_map(|d| (1..d, Just(d))), 1..=2),
        coeffs in prop::collection::vec((-8i64..=8, 1i64..=3).prop_filter("non-zero", |c| c.0 != 0), 3),
    ) {
        let Some((spec, ks)) = truncated_powers(n, &interior, &coeffs) else {
            return Err(TestCaseError::reject("zero moment"));
        };
        let plan = derive(&spec).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
        check_plan(&plan, &spec, &ks).map_err(TestCaseError::fail)?;
    }
}

// ---------------------------------------------------------------------------------------------
// (b) The constants of the table of docs/design.md §1
// ---------------------------------------------------------------------------------------------

#[test]
fn normalisations_match_the_design_table() {
    for b in builtins() {
        let plan = derive(&b.spec).unwrap();
        assert_eq!(plan.normalization, b.c, "{}", b.spec.name);
        assert_eq!(
            display_over_pi(&plan.normalization),
            b.c_text,
            "{}",
            b.spec.name
        );
    }
}

// ---------------------------------------------------------------------------------------------
// (c) Rounding
// ---------------------------------------------------------------------------------------------

/// π to 100 significant digits, typed independently of the engine's constant.
const PI_100: &str = "3.141592653589793238462643383279502884197169399375105820974944592307816406286208998628034825342117067";

fn pi_100() -> Q {
    let (int, frac) = PI_100.split_once('.').unwrap();
    let num: BigInt = format!("{int}{frac}").parse().unwrap();
    Q::new(num, num_traits::pow(BigInt::from(10), frac.len()))
}

/// The correctly rounded `f64` of `x`, by Rust's parser on 60 significant digits.
fn parsed(x: &Q) -> f64 {
    to_decimal_string(x, 60).parse().unwrap()
}

/// `x` as the emitter's pair `hi + lo`: `hi` the nearest `f64` to `x`, `lo` the nearest to `x − hi`.
fn split(x: &Q) -> (f64, f64) {
    let hi = parsed(x);
    let lo = parsed(&(x - Q::from_float(hi).unwrap()));
    (hi, lo)
}

/// The rationals of a plan that the emitter writes: the edge-antiderivative coefficients
/// (emitted as `T::c(hi, lo)`, with an implicit `1/π`), the other coefficients with an implicit
/// `1/π` (`C`, `Φ(1)`, `w`, `w'`), and those without (breakpoints, `G1_DISC`).
struct Emitted {
    pairs: Vec<Q>,
    over_pi: Vec<Q>,
    plain: Vec<Q>,
}

fn emitted_rationals(plan: &KernelPlan) -> Emitted {
    let mut pairs = Vec::new();
    for zone in &plan.zones {
        for prim in &zone.prims {
            for comp in prim {
                pairs.extend(comp.anti.alg.terms().map(|(_, c)| c.clone()));
                pairs.extend(comp.anti.atan.values().cloned());
                pairs.extend(comp.anti.log.values().cloned());
            }
        }
        // `phi`: the radial antiderivatives Φ of each zone (Gauss path of short pieces).
        for phi in &zone.phi {
            pairs.extend(phi.coeffs().iter().cloned());
        }
    }
    // `shape`: w = C k and w' = C k' per piece, as double-double pairs.
    for p in &plan.pieces {
        let w = p.k.scale(&plan.normalization);
        pairs.extend(w.coeffs().iter().cloned());
        pairs.extend(d_dq(&w).coeffs().iter().cloned());
    }
    let mut over_pi = vec![plan.normalization.clone()];
    over_pi.extend(plan.phi_one.iter().cloned());
    // `PHI_POLY`: the same Φ coefficients rounded once (the plain-f64 fast path).
    for zone in &plan.zones {
        for phi in &zone.phi {
            over_pi.extend(phi.coeffs().iter().cloned());
        }
    }
    for p in &plan.pieces {
        let w = p.k.scale(&plan.normalization);
        over_pi.extend(w.coeffs().iter().cloned());
        over_pi.extend(d_dq(&w).coeffs().iter().cloned());
    }
    pairs.retain(|x| !x.is_zero());
    over_pi.retain(|x| !x.is_zero());
    let mut plain: Vec<Q> = plan.pieces.iter().map(|p| p.to.clone()).collect();
    plain.push(plan.g1_disc.clone());
    Emitted {
        pairs,
        over_pi,
        plain,
    }
}

/// A number the emitter wrote: a literal (with its sign), or a `T::c(hi, lo)` pair.
#[derive(Debug)]
enum Written {
    Single(String),
    Pair(String, String),
}

/// The literals of a flat token list, with a preceding `-` folded in, ignoring punctuation.
fn signed_literals(tokens: &[TokenTree]) -> Vec<String> {
    let mut out = Vec::new();
    let mut minus = false;
    for tt in tokens {
        match tt {
            TokenTree::Punct(p) if p.as_char() == '-' => minus = true,
            TokenTree::Literal(l) => {
                out.push(format!("{}{l}", if minus { "-" } else { "" }));
                minus = false;
            }
            _ => minus = false,
        }
    }
    out
}

/// Every suffixed float literal of a token stream, grouping `T::c(hi, lo)`.
fn written_numbers(tokens: TokenStream, out: &mut Vec<Written>) {
    let tts: Vec<TokenTree> = tokens.into_iter().collect();
    let mut i = 0;
    while i < tts.len() {
        match &tts[i] {
            TokenTree::Ident(id) if id == "c" => {
                if let Some(TokenTree::Group(g)) = tts.get(i + 1) {
                    let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                    let lits = signed_literals(&inner);
                    assert_eq!(lits.len(), 2, "T::c takes two literals: {g}");
                    out.push(Written::Pair(lits[0].clone(), lits[1].clone()));
                    i += 2;
                    continue;
                }
            }
            TokenTree::Group(g) => written_numbers(g.stream(), out),
            TokenTree::Literal(l) if l.to_string().ends_with("f64") => {
                let minus =
                    i > 0 && matches!(&tts[i - 1], TokenTree::Punct(p) if p.as_char() == '-');
                out.push(Written::Single(format!(
                    "{}{l}",
                    if minus { "-" } else { "" }
                )));
            }
            _ => {}
        }
        i += 1;
    }
}

/// The value of a suffixed literal, checking it is printed as the shortest round-trip text.
fn literal_value(text: &str) -> f64 {
    let digits = text
        .strip_suffix("f64")
        .unwrap_or_else(|| panic!("{text} is not an f64 literal"));
    let v: f64 = digits.parse().unwrap();
    // `Display` of an `f64` is the shortest text that parses back to it.
    assert_eq!(
        format!("{v}"),
        digits,
        "literal {text} is not the shortest form"
    );
    v
}

#[test]
fn every_coefficient_is_rounded_to_the_nearest_f64() {
    use std::collections::BTreeSet;
    let pi = pi_100();
    for b in builtins() {
        let plan = derive(&b.spec).unwrap();
        let emitted = emitted_rationals(&plan);
        let mut pairs = BTreeSet::new();
        let mut singles = BTreeSet::new();
        for x in emitted.pairs.iter().chain(&emitted.over_pi) {
            // The rational itself, and the rational over π (independent π, Rust's parser).
            assert_eq!(to_f64(x), Some(parsed(x)), "{}: {x}", plan.name);
            let v = over_pi_to_f64(x).unwrap();
            assert_eq!(v, parsed(&(x / &pi)), "{}: {x}/π", plan.name);
        }
        for x in &emitted.pairs {
            let (hi, lo) = split(&(x / &pi));
            pairs.insert((hi.to_bits(), lo.to_bits()));
        }
        for x in &emitted.over_pi {
            singles.insert(parsed(&(x / &pi)).to_bits());
            singles.insert(split(&(x / &pi)).1.to_bits()); // PHI_POLY_LO
        }
        for x in &emitted.plain {
            let v = to_f64(x).unwrap();
            assert_eq!(v, parsed(x), "{}: {x}", plan.name);
            let (hi, lo) = split(x);
            singles.insert(hi.to_bits());
            singles.insert(lo.to_bits()); // BREAKPOINTS_LO
        }
        // Every number the emitter writes is one of these, exactly.
        let mut written = Vec::new();
        written_numbers(render(&plan, &EmitOptions::default()), &mut written);
        let n_pairs = written
            .iter()
            .filter(|w| matches!(w, Written::Pair(..)))
            .count();
        assert!(n_pairs > 50, "{}: only {n_pairs} coefficients", plan.name);
        for w in &written {
            match w {
                Written::Single(l) => assert!(
                    singles.contains(&literal_value(l).to_bits()),
                    "{}: emitted literal {l} is not a rounded constant",
                    plan.name
                ),
                Written::Pair(h, l) => assert!(
                    pairs.contains(&(literal_value(h).to_bits(), literal_value(l).to_bits())),
                    "{}: emitted T::c({h}, {l}) is not a rounded coefficient split hi + lo",
                    plan.name
                ),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// (d) Determinism
// ---------------------------------------------------------------------------------------------

#[test]
fn derive_and_render_are_deterministic() {
    for b in builtins() {
        let run = || render(&derive(&b.spec).unwrap(), &EmitOptions::default()).to_string();
        let first = run();
        assert_eq!(first, run(), "{}", b.spec.name);
        assert_eq!(first, run(), "{}", b.spec.name);
    }
}

// ---------------------------------------------------------------------------------------------
// Validation errors: location and wording
// ---------------------------------------------------------------------------------------------

fn errors(pieces: &[(Q, Q, &str)]) -> Vec<CodegenError> {
    derive(&spec("Bad", pieces)).expect_err("the declaration is invalid")
}

/// The only error, asserting its location and that its message contains every `needle`.
fn only_error(pieces: &[(Q, Q, &str)], loc: Loc, needles: &[&str]) {
    let errs = errors(pieces);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(errs[0].location, loc, "{}", errs[0].message);
    for n in needles {
        assert!(
            errs[0].message.contains(n),
            "{:?} lacks {n:?}",
            errs[0].message
        );
    }
}

fn at_piece(index: usize, part: PiecePart) -> Loc {
    Loc::Piece {
        index,
        part,
        span: None,
    }
}

fn in_body(index: usize, span: std::ops::Range<usize>) -> Loc {
    Loc::Piece {
        index,
        part: PiecePart::Body,
        span: Some(span),
    }
}

#[test]
fn gap_between_pieces() {
    only_error(
        &[(qi(0), q(1, 3), "(1 - q)^3"), (q(1, 2), qi(1), "(1 - q)^3")],
        at_piece(1, PiecePart::From),
        &["gap", "1/3", "1/2"],
    );
}

#[test]
fn overlapping_pieces() {
    only_error(
        &[(qi(0), q(1, 2), "(1 - q)^3"), (q(1, 3), qi(1), "(1 - q)^3")],
        at_piece(1, PiecePart::From),
        &["overlap", "1/2", "1/3"],
    );
}

#[test]
fn breakpoints_out_of_order() {
    only_error(
        &[
            (qi(0), q(1, 2), "(1 - q)^3"),
            (q(1, 2), q(1, 3), "(1 - q)^3"),
            (q(1, 3), qi(1), "(1 - q)^3"),
        ],
        at_piece(1, PiecePart::To),
        &["out of order", "piece 2", "1/2", "1/3"],
    );
}

#[test]
fn not_starting_at_zero_or_ending_at_one() {
    only_error(
        &[(q(1, 4), qi(1), "(1 - q)^3")],
        at_piece(0, PiecePart::From),
        &["start at 0", "1/4"],
    );
    only_error(
        &[(qi(0), q(3, 4), "(3/4 - q)^3")],
        at_piece(0, PiecePart::To),
        &["end at 1", "3/4"],
    );
}

#[test]
fn jump_at_a_breakpoint() {
    only_error(
        &[
            (qi(0), q(1, 2), "(1 - q)^3"),
            (q(1, 2), qi(1), "2(1 - q)^3"),
        ],
        at_piece(1, PiecePart::Body),
        &["jumps at q = 1/2", "1/8", "1/4", "continuous"],
    );
}

#[test]
fn not_vanishing_at_one() {
    only_error(
        &[(qi(0), qi(1), "(1 - q)^2 + 1/3")],
        at_piece(0, PiecePart::Body),
        &["vanish", "k(1) = 1/3"],
    );
    // In the last piece of a piecewise kernel.
    only_error(
        &[
            (qi(0), q(1, 2), "1 - q + 1/2"),
            (q(1, 2), qi(1), "1 - q + 1/2"),
        ],
        at_piece(1, PiecePart::Body),
        &["k(1) = 1/2"],
    );
}

#[test]
fn non_polynomial_terms_have_byte_spans() {
    only_error(
        &[(qi(0), qi(1), "(1 - q)^2 sqrt(q)")],
        in_body(0, 10..14),
        &["sqrt", "polynomial"],
    );
    only_error(
        &[(qi(0), qi(1), "(1 - q)^2 q^-1")],
        in_body(0, 12..14),
        &["exponent", "non-negative integer"],
    );
    only_error(
        &[(qi(0), qi(1), "(1 - q)^2/q")],
        in_body(0, 10..11),
        &["division by a polynomial"],
    );
    // In the second piece: the piece index is right.
    only_error(
        &[
            (qi(0), q(1, 2), "(1 - q)^3"),
            (q(1, 2), qi(1), "(1 - q)^3 + 1/q"),
        ],
        in_body(1, 14..15),
        &["division by a polynomial"],
    );
}

#[test]
fn parse_errors_in_several_pieces_are_all_reported() {
    let errs = errors(&[
        (qi(0), q(1, 2), "(1 - q"),
        (q(1, 2), qi(1), "(1 - q)^3 0.5"),
    ]);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert_eq!(errs[0].location, in_body(0, 0..1));
    assert!(errs[0].message.contains("unmatched"), "{}", errs[0].message);
    assert_eq!(errs[1].location, in_body(1, 10..13));
    assert!(errs[1].message.contains("write 1/2"), "{}", errs[1].message);
}

#[test]
fn empty_declarations() {
    let errs = derive(&spec("Bad", &[])).expect_err("no pieces");
    assert_eq!(errs.len(), 1);
    assert_eq!(errs[0].location, Loc::Whole);
    assert!(
        errs[0].message.contains("at least one piece"),
        "{}",
        errs[0].message
    );
    only_error(&[(qi(0), qi(1), "")], in_body(0, 0..0), &["empty"]);
    only_error(&[(qi(0), qi(1), "   ")], in_body(0, 0..3), &["empty"]);
}

#[test]
fn kernels_that_cannot_be_normalised() {
    let errs = errors(&[(qi(0), qi(1), "-(1 - q)^2")]);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(errs[0].location, Loc::Whole);
    assert!(
        errs[0].message.contains("must be positive"),
        "{}",
        errs[0].message
    );
}

#[test]
fn too_many_pieces() {
    let texts: Vec<(Q, Q, &str)> = (0..17).map(|i| (q(i, 17), q(i + 1, 17), "1 - q")).collect();
    let errs = errors(&texts);
    assert_eq!(errs[0].location, Loc::Whole);
    assert!(
        errs[0].message.contains("at most 16"),
        "{}",
        errs[0].message
    );
}
