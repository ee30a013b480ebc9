//! The `kernel!` macro. All logic lives in `integrals-codegen`; this crate parses the
//! declaration with `syn`, calls the engine and maps its errors to spans.

mod parse;

use proc_macro::TokenStream;

/// Declares SPH kernels by their polynomial shape `k(q)` on the unit support; see the
/// `integrals` crate for the syntax and examples.
#[proc_macro]
pub fn kernel(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as parse::KernelInput);
    parse::expand(input)
        .unwrap_or_else(syn::Error::into_compile_error)
        .into()
}
