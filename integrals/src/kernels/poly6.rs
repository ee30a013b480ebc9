crate::kernel! {
    /// Poly6 kernel on the unit support.
    ///
    /// # References
    /// M. Müller, D. Charypar, M. Gross, "Particle-based fluid simulation for interactive
    /// applications", SCA 2003.
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Poly6};
    /// assert_eq!(Poly6::INFO.normalization, "4/π");
    /// ```
    #[kernel(laplacian = Poly6Laplacian)]
    pub Poly6 = "(1 - q^2)^3";
}
