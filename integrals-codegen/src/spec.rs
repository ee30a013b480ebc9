//! The input of the engine: a kernel declared by its shape `k(q)` on `[0, 1]`, one or more
//! pieces of polynomial text between rational breakpoints.

use crate::rational::Q;

/// One declared piece: `text` is `k(q)` on `[from, to]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PieceSpec {
    /// Left breakpoint.
    pub from: Q,
    /// Right breakpoint.
    pub to: Q,
    /// The polynomial, as written (`"(1-q)^4 (1+4q)"`).
    pub text: String,
}

/// A kernel declaration, as data.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KernelSpec {
    /// The type name (`Wendland2`).
    pub type_name: String,
    /// The lower-case name used by tools (`wendland2`).
    pub name: String,
    /// Doc comment lines, carried onto the generated item.
    pub docs: Vec<String>,
    /// The pieces, in declaration order.
    pub pieces: Vec<PieceSpec>,
}

impl KernelSpec {
    /// A single-piece kernel on `[0, 1]`.
    pub fn single(type_name: &str, text: &str) -> Self {
        KernelSpec {
            type_name: type_name.to_string(),
            name: type_name.to_lowercase(),
            docs: Vec::new(),
            pieces: vec![PieceSpec {
                from: crate::rational::qi(0),
                to: crate::rational::qi(1),
                text: text.to_string(),
            }],
        }
    }
}
