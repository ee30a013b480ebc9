// The single-piece form of issue 2, exactly as written there, with a doc comment.
#![deny(missing_docs)]
//! A user crate declaring its own kernel.

integrals::kernel! {
    /// Wendland C2.
    pub Wendland2 = "(1 - q)^4 (1 + 4q)";
}

fn main() {
    use integrals::Kernel;
    assert_eq!(Wendland2::INFO.normalization, "7/π");
}
