//! `KernelPlan → TokenStream`: the only module that builds Rust tokens.
//!
//! Each exact coefficient is rounded once to the nearest `f64` ([`crate::rational`]) and printed
//! as the shortest literal that parses back to it. Polynomials are evaluated in Horner form over
//! their non-zero terms, in `d²` where only one parity of `d` occurs. Output is deterministic:
//! every map iterated here is a `BTreeMap`.

use crate::derive::{KernelPlan, Primitive, Zone};
use crate::edge_fan::Antiderivative;
use crate::poly::UPoly;
use crate::rational::{display, display_over_pi, over_pi_to_f64, pi_approx, to_f64, Q};
use num_traits::Zero;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::BTreeMap;

/// How to render a plan.
#[derive(Debug, Clone)]
pub struct EmitOptions {
    /// Path of the runtime crate (`::integrals` unless overridden with `crate = path`).
    pub crate_path: TokenStream,
    /// Visibility of the generated type.
    pub vis: TokenStream,
}

impl Default for EmitOptions {
    fn default() -> Self {
        EmitOptions {
            crate_path: quote!(::integrals),
            vis: quote!(pub),
        }
    }
}

/// A float literal token for `x` (with a separate `-` token when negative).
fn lit(x: f64) -> TokenStream {
    let mag = Literal::f64_suffixed(x.abs());
    if x.is_sign_negative() && x != 0.0 {
        quote!(-#mag)
    } else {
        quote!(#mag)
    }
}

/// `q/π` (`over_pi`) or `q`, rounded once. Kernel coefficients are small rationals, so the
/// `f64` range is never exceeded; if it were, the literal would be an infinity and the
/// generated code would fail to compile rather than compute garbage.
fn coeff(x: &Q, over_pi: bool) -> f64 {
    let v = if over_pi {
        over_pi_to_f64(x)
    } else {
        to_f64(x)
    };
    v.unwrap_or(f64::INFINITY)
}

/// `x` (or `x/π`) as `(hi, lo)`: the nearest `f64`, plus the nearest `f64` to the rest.
fn hi_lo(x: &Q, over_pi: bool) -> (f64, f64) {
    let exact = if over_pi { x / pi_approx() } else { x.clone() };
    let hi = to_f64(&exact).unwrap_or(f64::INFINITY);
    let lo = if hi.is_finite() {
        to_f64(&(exact - Q::from_float(hi).unwrap_or_default())).unwrap_or(0.0)
    } else {
        0.0
    };
    (hi, lo)
}

/// `x` (or `x/π`) as `T::c(hi, lo)` ([`hi_lo`]).
fn coef_t(x: &Q, over_pi: bool) -> TokenStream {
    let (hi, lo) = hi_lo(x, over_pi);
    let (h, l) = (lit(hi), lit(lo));
    quote!(T::c(#h, #l))
}

/// `x^k` as a product (k ≥ 1), using `x2 = x·x` when `x2` is given.
fn power(x: &TokenStream, x2: Option<&TokenStream>, k: u32) -> TokenStream {
    let mut factors = Vec::new();
    let mut k = k;
    if let Some(x2) = x2 {
        while k >= 2 {
            factors.push(x2.clone());
            k -= 2;
        }
    }
    for _ in 0..k {
        factors.push(x.clone());
    }
    let mut iter = factors.into_iter();
    let first = iter.next().unwrap_or_else(|| quote!(1.0));
    iter.fold(first, |acc, f| quote!(#acc * #f))
}

/// Horner form of `Σ xᵉ · termₑ` over the given (sorted, distinct, non-negative) exponents.
fn horner(x: &TokenStream, x2: Option<&TokenStream>, terms: &[(u32, TokenStream)]) -> TokenStream {
    let Some(((e_first, _), _)) = terms.split_first() else {
        return quote!(T::from_f64(0.0));
    };
    // Build from the top: acc = t_last; acc = t_i + x^(e_{i+1}-e_i) * acc.
    let mut acc = terms[terms.len() - 1].1.clone();
    for w in terms.windows(2).rev() {
        let gap = w[1].0 - w[0].0;
        let t = &w[0].1;
        let p = power(x, x2, gap);
        acc = quote!((#t + #p * #acc));
    }
    if *e_first > 0 {
        let p = power(x, x2, *e_first);
        quote!(#p * #acc)
    } else {
        acc
    }
}

/// A polynomial in `d` (non-negative exponents) in Horner form, `d²`-based when it has one parity.
fn d_poly(l: &BTreeMap<i32, Q>) -> TokenStream {
    let terms: Vec<(u32, TokenStream)> = l
        .iter()
        .filter(|(_, c)| !c.is_zero())
        .map(|(k, c)| (*k as u32, coef_t(c, true)))
        .collect();
    let one_parity = terms.windows(2).all(|w| (w[1].0 - w[0].0) % 2 == 0);
    let d = quote!(d);
    let d2 = quote!(d2);
    horner(&d, one_parity.then_some(&d2), &terms)
}

/// The algebraic part `Σ_m ρᵐ (P₀ₘ(d) + s P₁ₘ(d))` of an antiderivative.
fn alg_tokens(anti: &Antiderivative) -> TokenStream {
    // m → (b → (a → coeff))
    let mut by_m: BTreeMap<i32, [BTreeMap<i32, Q>; 2]> = BTreeMap::new();
    for (t, c) in anti.alg.terms() {
        by_m.entry(t.m).or_default()[t.b as usize].insert(t.a, c.clone());
    }
    if by_m.is_empty() {
        return quote!(T::from_f64(0.0));
    }
    let m_min = *by_m.keys().next().unwrap_or(&0);
    let terms: Vec<(u32, TokenStream)> = by_m
        .iter()
        .map(|(m, [p0, p1])| {
            let t = match (p0.is_empty(), p1.is_empty()) {
                (false, true) => d_poly(p0),
                (true, false) => {
                    let q1 = d_poly(p1);
                    quote!(s * #q1)
                }
                _ => {
                    let q0 = d_poly(p0);
                    let q1 = d_poly(p1);
                    quote!((#q0 + s * #q1))
                }
            };
            ((m - m_min) as u32, t)
        })
        .collect();
    let body = horner(&quote!(rho), None, &terms);
    match m_min {
        0 => body,
        m if m > 0 => {
            let p = power(&quote!(rho), None, m as u32);
            quote!(#p * #body)
        }
        m => {
            let p = power(&quote!(ir), None, (-m) as u32);
            quote!(#p * #body)
        }
    }
}

fn uses_ir(anti: &Antiderivative) -> bool {
    anti.alg.terms().any(|(t, _)| t.m < 0)
}

fn trans_tokens(anti: &Antiderivative) -> TokenStream {
    let t = d_poly(&anti.atan);
    let l = d_poly(&anti.log);
    quote!([#t, #l])
}

/// `match zone { 0 => …, 1 => …, _ => … }` over all zones (the last is the outside).
fn zone_match(zones: &[Zone], arm: impl Fn(&Zone) -> TokenStream) -> TokenStream {
    let last = zones.len() - 1;
    let arms = zones.iter().enumerate().map(|(i, z)| {
        let body = arm(z);
        if i == last {
            quote!(_ => #body)
        } else {
            let i = Literal::usize_unsuffixed(i);
            quote!(#i => #body)
        }
    });
    quote!(match zone { #(#arms,)* })
}

fn prim_fns(plan: &KernelPlan, prim: Primitive, scalar: &TokenStream) -> TokenStream {
    let pi = prim as usize;
    let n = prim.components().len();
    let alg_name = format_ident!("{}_alg", prim.name());
    let trans_name = format_ident!("{}_trans", prim.name());
    let alg_body = zone_match(&plan.zones, |z| {
        let comps = &z.prims[pi];
        let ir = comps.iter().any(|c| uses_ir(&c.anti));
        let pre = if ir {
            quote!(let ir = T::from_f64(1.0) / rho;)
        } else {
            quote!()
        };
        let vals: Vec<TokenStream> = comps.iter().map(|c| alg_tokens(&c.anti)).collect();
        let out = if n == 1 {
            quote!(#(#vals)*)
        } else {
            quote!([#(#vals),*])
        };
        quote!({ #pre #out })
    });
    let trans_body = zone_match(&plan.zones, |z| {
        let vals: Vec<TokenStream> = z.prims[pi].iter().map(|c| trans_tokens(&c.anti)).collect();
        if n == 1 {
            quote!(#(#vals)*)
        } else {
            quote!([#(#vals),*])
        }
    });
    let (alg_ty, trans_ty) = if n == 1 {
        (quote!(T), quote!([T; 2]))
    } else {
        let n = Literal::usize_unsuffixed(n);
        (quote!([T; #n]), quote!([[T; 2]; #n]))
    };
    quote! {
        #[inline]
        fn #alg_name<T: #scalar>(zone: usize, s: T, d: T, rho: T) -> #alg_ty {
            let d2 = d * d;
            #alg_body
        }
        #[inline]
        fn #trans_name<T: #scalar>(zone: usize, d: T) -> #trans_ty {
            let d2 = d * d;
            #trans_body
        }
    }
}

/// `fn phi`: the radial antiderivatives `[Φ_M0, Φ_M1, Φ_G0, Φ_G1](ρ)` of a zone, each in Horner
/// form with `T::c(hi, lo)` coefficients (the integrands of short edge pieces, evaluated by the
/// runtime's Gauss–Legendre path).
fn phi_fn(plan: &KernelPlan) -> TokenStream {
    let body = zone_match(&plan.zones, |z| {
        let vals = z.phi.iter().map(|p| {
            let terms: Vec<(u32, TokenStream)> = p
                .coeffs()
                .iter()
                .enumerate()
                .filter(|(_, c)| !c.is_zero())
                .map(|(n, c)| (n as u32, coef_t(c, true)))
                .collect();
            horner(&quote!(rho), None, &terms)
        });
        quote!([#(#vals),*])
    });
    quote!(#body)
}

/// `PHI_POLY`: the monomial coefficients of `[Φ_M0, Φ_M1, Φ_G0, Φ_G1](ρ)` per zone (the
/// outside zone last), each rounded once to `f64` (the plain-`f64` evaluator of
/// `Precision::Fast` builds its edge integrals from them).
fn phi_poly(plan: &KernelPlan) -> TokenStream {
    let zones = plan.zones.iter().map(|z| {
        let prims = z.phi.iter().map(|p| {
            let cs = p.coeffs().iter().map(|c| lit(coeff(c, true)));
            quote!(&[#(#cs),*])
        });
        quote!([#(#prims),*])
    });
    quote!(&[#(#zones),*])
}

/// `PHI_POLY_LO`: the rounding errors of `PHI_POLY`'s `Φ_M0` row per zone (each coefficient
/// is `hi + lo` to about 106 bits: the default precision's compensated chord sums use both).
fn phi_poly_lo(plan: &KernelPlan) -> TokenStream {
    let zones = plan.zones.iter().map(|z| {
        let cs = z.phi[0].coeffs().iter().map(|c| lit(hi_lo(c, true).1));
        quote!(&[#(#cs),*])
    });
    quote!(&[#(#zones),*])
}

/// `fn shape`: `[w, w'](q)` in `zone` with `T::c(hi, lo)` coefficients (zero outside).
fn shape_fn(plan: &KernelPlan) -> TokenStream {
    let c = &plan.normalization;
    let arms = plan.pieces.iter().enumerate().map(|(i, p)| {
        let vals = [p.k.scale(c), p.k.derivative().scale(c)].map(|poly| {
            let terms: Vec<(u32, TokenStream)> = poly
                .coeffs()
                .iter()
                .enumerate()
                .filter(|(_, c)| !c.is_zero())
                .map(|(n, c)| (n as u32, coef_t(c, true)))
                .collect();
            horner(&quote!(q), None, &terms)
        });
        let i = Literal::usize_unsuffixed(i);
        quote!(#i => [#(#vals),*])
    });
    quote!(match zone { #(#arms,)* _ => [T::from_f64(0.0), T::from_f64(0.0)], })
}

/// `if q < b₀ { P₀(q) } else if … else { 0.0 }` for `w` or `w'` (coefficients over `π`).
fn piecewise_fn(plan: &KernelPlan, derivative: bool) -> TokenStream {
    let c = &plan.normalization;
    let arms = plan.pieces.iter().map(|p| {
        let poly: UPoly = if derivative {
            p.k.derivative()
        } else {
            p.k.clone()
        }
        .scale(c);
        let terms: Vec<(u32, TokenStream)> = poly
            .coeffs()
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.is_zero())
            .map(|(n, c)| (n as u32, lit(coeff(c, true))))
            .collect();
        let body = horner(&quote!(q), None, &terms);
        let b = lit(coeff(&p.to, false));
        quote!(if q < #b { #body })
    });
    quote!(#(#arms else)* { 0.0 })
}

fn docs(plan: &KernelPlan) -> Vec<String> {
    let mut lines: Vec<String> = plan.docs.clone();
    if !lines.is_empty() {
        lines.push(String::new());
    }
    lines.push(" # Formula".to_string());
    lines.push(" ```text".to_string());
    lines.push(" W(x, h) = C/h² · k(|x|/h),  zero for |x| ≥ h".to_string());
    for p in &plan.pieces {
        lines.push(format!(
            " k(q) = {}   for {} ≤ q ≤ {}",
            p.text,
            display(&p.from),
            display(&p.to)
        ));
        lines.push(format!("      = {}", p.k));
    }
    lines.push(format!(
        " C = 1/(2π ∫₀¹ k(q) q dq) = {}",
        display_over_pi(&plan.normalization)
    ));
    lines.push(" ```".to_string());
    lines.push(String::new());
    lines.push(
        " Generated by `integrals::kernel!`: closed-form edge antiderivatives of M0, M1, G0 and G1 \
         for every zone, derived in exact rational arithmetic."
            .to_string(),
    );
    lines
}

/// Renders the type and its `Kernel` implementation.
pub fn render(plan: &KernelPlan, opts: &EmitOptions) -> TokenStream {
    let krate = &opts.crate_path;
    let vis = &opts.vis;
    let ident = Ident::new(&plan.type_name, Span::call_site());
    let real = quote!(#krate::__private::Real);
    let scalar = quote!(#krate::__private::Scalar);
    let doc_lines = docs(plan);
    let name = &plan.name;
    let norm_text = display_over_pi(&plan.normalization);
    let norm = lit(coeff(&plan.normalization, true));
    let pieces = plan.pieces.iter().map(|p| {
        let from = display(&p.from);
        let to = display(&p.to);
        let text = &p.text;
        let expanded = p.k.to_string();
        quote!(#krate::__private::PieceInfo { from: #from, to: #to, k: #text, expanded: #expanded })
    });
    let breakpoints = plan.pieces.iter().map(|p| lit(coeff(&p.to, false)));
    let breakpoints_lo = plan.pieces.iter().map(|p| {
        let hi = coeff(&p.to, false);
        lit(to_f64(&(&p.to - Q::from_float(hi).unwrap_or_default())).unwrap_or(0.0))
    });
    let phi_one = plan.phi_one.iter().map(|c| lit(coeff(c, true)));
    let phi_poly = phi_poly(plan);
    let phi_poly_lo = phi_poly_lo(plan);
    let g1_disc = lit(coeff(&plan.g1_disc, false));
    let w = piecewise_fn(plan, false);
    let dw = piecewise_fn(plan, true);
    let phi = phi_fn(plan);
    let shape = shape_fn(plan);
    let prims = Primitive::ALL.map(|p| prim_fns(plan, p, &scalar));
    quote! {
        #(#[doc = #doc_lines])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
        #vis struct #ident;

        impl #krate::__private::Sealed for #ident {}

        #[allow(
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::approx_constant,
            clippy::neg_multiply,
            clippy::double_parens,
            clippy::possible_missing_comma,
            unused_variables,
            unused_parens
        )]
        impl #krate::__private::Kernel for #ident {
            const INFO: #krate::__private::KernelInfo = #krate::__private::KernelInfo {
                name: #name,
                normalization: #norm_text,
                normalization_f64: #norm,
                pieces: &[#(#pieces),*],
            };
            const BREAKPOINTS: &'static [#real] = &[#(#breakpoints),*];
            const BREAKPOINTS_LO: &'static [#real] = &[#(#breakpoints_lo),*];
            const PHI_ONE: [#real; 4] = [#(#phi_one),*];
            const G1_DISC: #real = #g1_disc;
            const PHI_POLY: &'static [[&'static [#real]; 4]] = #phi_poly;
            const PHI_POLY_LO: &'static [&'static [#real]] = #phi_poly_lo;

            #[inline]
            fn w(q: #real) -> #real {
                #w
            }
            #[inline]
            fn dw(q: #real) -> #real {
                #dw
            }
            #[inline]
            fn phi<T: #scalar>(zone: usize, rho: T) -> [T; 4] {
                #phi
            }
            #[inline]
            fn shape<T: #scalar>(zone: usize, q: T) -> [T; 2] {
                #shape
            }
            #(#prims)*
        }
    }
}

/// The Laplacian twin's type and `impl Laplacian for` the kernel (`TWIN_SCALE = C/C_ψ`, rounded
/// once).
pub fn render_laplacian(
    base: &KernelPlan,
    twin: &crate::laplacian::LaplacianTwin,
    opts: &EmitOptions,
) -> TokenStream {
    let krate = &opts.crate_path;
    let real = quote!(#krate::__private::Real);
    let ident = Ident::new(&base.type_name, Span::call_site());
    let twin_ident = Ident::new(&twin.plan.type_name, Span::call_site());
    let scale = lit(coeff(&twin.scale, false));
    let scale_text = display(&twin.scale);
    let ty = render(&twin.plan, opts);
    quote! {
        #ty

        impl #krate::__private::Laplacian for #ident {
            type Twin = #twin_ident;
            const TWIN_SCALE: #real = #scale;
            const TWIN_SCALE_TEXT: &'static str = #scale_text;
        }
    }
}
