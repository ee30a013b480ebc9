//! A symbolic polynomial-integration engine in exact rational arithmetic: from an SPH kernel's
//! polynomial shape it derives the closed-form antiderivatives of every boundary sub-integral
//! and renders them as Rust.
//!
//! ```text
//!  KernelSpec ──derive()──▶ KernelPlan ──render()──▶ TokenStream
//!  (pieces of text,        (validated pieces, exact C,   (a unit struct implementing
//!   rational breakpoints)   Φ per zone, verified edge     integrals::Kernel, coefficients
//!                           antiderivatives)              rounded once to f64)
//! ```
//! The `integrals-macros` crate is a thin wrapper around [`derive()`] and [`render()`]; this crate
//! never touches `proc_macro` and is tested with plain `cargo test`.
//!
//! # Example
//! ```
//! use integrals_codegen::{derive, render, EmitOptions, KernelSpec};
//! let spec = KernelSpec::single("Wendland2", "(1 - q)^4 (1 + 4q)");
//! let plan = derive(&spec).unwrap();
//! assert_eq!(integrals_codegen::rational::display_over_pi(&plan.normalization), "7/π");
//! let tokens = render(&plan, &EmitOptions::default());
//! assert!(tokens.to_string().contains("Wendland2"));
//! ```

pub mod derive;
pub mod edge_fan;
pub mod emit;
pub mod error;
pub mod laplacian;
pub mod moments;
pub mod parse;
pub mod poly;
pub mod rational;
pub mod spec;

pub use derive::{derive, KernelPlan, Primitive};
pub use emit::{render, EmitOptions};
pub use error::{CodegenError, Loc, PiecePart};
pub use laplacian::{laplacian_twin, LaplacianTwin};
pub use spec::{KernelSpec, PieceSpec};

/// `derive` then `render`: what one macro expansion does.
pub fn expand(
    spec: &KernelSpec,
    opts: &EmitOptions,
) -> Result<proc_macro2::TokenStream, Vec<CodegenError>> {
    Ok(render(&derive(spec)?, opts))
}

/// [`expand`] and the kernel's Laplacian twin named `twin` ([`laplacian_twin`]), with the
/// `Laplacian` implementation that links them.
pub fn expand_with_laplacian(
    spec: &KernelSpec,
    twin: &str,
    opts: &EmitOptions,
) -> Result<proc_macro2::TokenStream, Vec<CodegenError>> {
    let plan = derive(spec)?;
    let lap = laplacian_twin(&plan, twin)?;
    let mut out = render(&plan, opts);
    out.extend(emit::render_laplacian(&plan, &lap, opts));
    Ok(out)
}
