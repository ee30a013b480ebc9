//! The declaration grammar, and the mapping of engine errors back to spans.
//!
//! ```text
//! kernel! {
//!     #[kernel(crate = path, name = "…")]      // optional
//!     #[kernel(laplacian = NameLaplacian)]     // optional: also its Laplacian twin −k'(q)/q
//!     /// docs…
//!     pub Name = "polynomial in q";            // one piece on [0, 1]
//!     pub Name = {                             // or pieces with rational breakpoints
//!         0 .. 1/2 => "…",
//!         1/2 .. 1 => "…",
//!     };
//! }
//! ```

use integrals_codegen::{
    expand as codegen_expand, CodegenError, EmitOptions, KernelSpec, Loc, PiecePart, PieceSpec,
};
use proc_macro2::{Span, TokenStream};
use quote::{quote, ToTokens};
use syn::parse::{Parse, ParseStream};
use syn::{braced, Attribute, Ident, LitInt, LitStr, Token, Visibility};

/// Several declarations.
pub struct KernelInput {
    decls: Vec<Decl>,
}

struct Decl {
    docs: Vec<Attribute>,
    crate_path: Option<syn::Path>,
    name_override: Option<LitStr>,
    laplacian: Option<Ident>,
    vis: Visibility,
    ident: Ident,
    pieces: Vec<PieceTokens>,
    whole: Span,
}

struct PieceTokens {
    from: (integrals_codegen::rational::Q, TokenStream),
    to: (integrals_codegen::rational::Q, TokenStream),
    body: LitStr,
}

/// `n` or `n/m`, non-negative; with its tokens, so that errors underline all of it.
fn rational(input: ParseStream) -> syn::Result<(integrals_codegen::rational::Q, TokenStream)> {
    if input.peek(syn::LitFloat) {
        let f: syn::LitFloat = input.parse()?;
        return Err(syn::Error::new(
            f.span(),
            "breakpoints are exact rationals: write a fraction such as 1/2, not a decimal",
        ));
    }
    let num: LitInt = input.parse()?;
    let n: i64 = num.base10_parse()?;
    let mut tokens = num.to_token_stream();
    let mut value = integrals_codegen::rational::qi(n);
    if input.peek(Token![/]) {
        let slash: Token![/] = input.parse()?;
        let den: LitInt = input.parse()?;
        let d: i64 = den.base10_parse()?;
        if d == 0 {
            return Err(syn::Error::new(
                den.span(),
                "division by zero in a breakpoint",
            ));
        }
        value = integrals_codegen::rational::q(n, d);
        slash.to_tokens(&mut tokens);
        den.to_tokens(&mut tokens);
    }
    Ok((value, tokens))
}

impl Parse for PieceTokens {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let from = rational(input)?;
        input.parse::<Token![..]>()?;
        let to = rational(input)?;
        input.parse::<Token![=>]>()?;
        let body: LitStr = input.parse()?;
        Ok(PieceTokens { from, to, body })
    }
}

impl Parse for Decl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let mut docs = Vec::new();
        let mut crate_path = None;
        let mut name_override = None;
        let mut laplacian = None;
        for attr in attrs {
            if attr.path().is_ident("doc") {
                docs.push(attr);
            } else if attr.path().is_ident("kernel") {
                attr.parse_nested_meta(|meta| {
                    if meta.path.is_ident("crate") {
                        crate_path = Some(meta.value()?.parse()?);
                        Ok(())
                    } else if meta.path.is_ident("name") {
                        name_override = Some(meta.value()?.parse()?);
                        Ok(())
                    } else if meta.path.is_ident("laplacian") {
                        laplacian = Some(meta.value()?.parse()?);
                        Ok(())
                    } else {
                        Err(meta.error(
                            "expected `crate = path`, `name = \"…\"` or `laplacian = TypeName`",
                        ))
                    }
                })?;
            } else {
                return Err(syn::Error::new_spanned(
                    attr,
                    "only doc comments and #[kernel(...)] are allowed here",
                ));
            }
        }
        let vis: Visibility = input.parse()?;
        let ident: Ident = input.parse()?;
        input.parse::<Token![=]>()?;
        let pieces = if input.peek(LitStr) {
            let body: LitStr = input.parse()?;
            let tokens = body.to_token_stream();
            vec![PieceTokens {
                from: (integrals_codegen::rational::qi(0), tokens.clone()),
                to: (integrals_codegen::rational::qi(1), tokens),
                body,
            }]
        } else if input.peek(syn::token::Brace) {
            let content;
            braced!(content in input);
            let list = content.parse_terminated(PieceTokens::parse, Token![,])?;
            if list.is_empty() {
                return Err(syn::Error::new(
                    ident.span(),
                    "a kernel needs at least one piece",
                ));
            }
            list.into_iter().collect()
        } else {
            return Err(input.error(
                "expected the kernel polynomial as a string, e.g. \"(1 - q)^4 (1 + 4q)\", \
                 or pieces in braces: { 0 .. 1/2 => \"…\", 1/2 .. 1 => \"…\" }",
            ));
        };
        input.parse::<Token![;]>()?;
        let whole = ident.span();
        Ok(Decl {
            docs,
            crate_path,
            name_override,
            laplacian,
            vis,
            ident,
            pieces,
            whole,
        })
    }
}

impl Parse for KernelInput {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut decls = Vec::new();
        while !input.is_empty() {
            decls.push(input.parse()?);
        }
        Ok(KernelInput { decls })
    }
}

fn doc_text(attr: &Attribute) -> Option<String> {
    match &attr.meta {
        syn::Meta::NameValue(nv) => match &nv.value {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(s),
                ..
            }) => Some(s.value()),
            _ => None,
        },
        _ => None,
    }
}

fn to_syn_error(decl: &Decl, e: &CodegenError) -> syn::Error {
    let tokens = match &e.location {
        Loc::Whole => decl.ident.to_token_stream(),
        Loc::Piece { index, part, .. } => match decl.pieces.get(*index) {
            Some(p) => match part {
                PiecePart::From => p.from.1.clone(),
                PiecePart::To => p.to.1.clone(),
                PiecePart::Body => p.body.to_token_stream(),
            },
            None => decl.ident.to_token_stream(),
        },
    };
    let message = match &e.location {
        Loc::Piece {
            index,
            span: Some(r),
            ..
        } => {
            let text = decl
                .pieces
                .get(*index)
                .map(|p| p.body.value())
                .unwrap_or_default();
            let part = text.get(r.clone()).unwrap_or("");
            if part.is_empty() {
                e.message.clone()
            } else {
                format!("{} (at `{}` in \"{}\")", e.message, part, text)
            }
        }
        _ => e.message.clone(),
    };
    syn::Error::new_spanned(tokens, message)
}

fn expand_one(decl: &Decl) -> syn::Result<TokenStream> {
    let spec = KernelSpec {
        type_name: decl.ident.to_string(),
        name: decl
            .name_override
            .as_ref()
            .map_or_else(|| decl.ident.to_string().to_lowercase(), LitStr::value),
        docs: decl.docs.iter().filter_map(doc_text).collect(),
        pieces: decl
            .pieces
            .iter()
            .map(|p| PieceSpec {
                from: p.from.0.clone(),
                to: p.to.0.clone(),
                text: p.body.value(),
            })
            .collect(),
    };
    let opts = EmitOptions {
        crate_path: decl
            .crate_path
            .as_ref()
            .map_or_else(|| quote!(::integrals), ToTokens::to_token_stream),
        vis: decl.vis.to_token_stream(),
    };
    let expanded = match &decl.laplacian {
        None => codegen_expand(&spec, &opts),
        Some(twin) => integrals_codegen::expand_with_laplacian(&spec, &twin.to_string(), &opts),
    };
    let tokens = expanded.map_err(|errors| {
        let mut iter = errors.iter().map(|e| to_syn_error(decl, e));
        let mut first = iter
            .next()
            .unwrap_or_else(|| syn::Error::new(decl.whole, "invalid kernel"));
        for e in iter {
            first.combine(e);
        }
        first
    })?;
    Ok(tokens)
}

/// Expands every declaration, combining all errors.
pub fn expand(input: KernelInput) -> syn::Result<TokenStream> {
    let mut out = TokenStream::new();
    let mut err: Option<syn::Error> = None;
    for decl in &input.decls {
        match expand_one(decl) {
            Ok(t) => out.extend(t),
            Err(e) => match &mut err {
                Some(all) => all.combine(e),
                None => err = Some(e),
            },
        }
    }
    match err {
        Some(e) => Err(e),
        None => Ok(out),
    }
}
