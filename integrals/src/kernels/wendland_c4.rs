crate::kernel! {
    /// Wendland C4 kernel on the unit support (the paper's kernel, eq. 10; note the paper prints
    /// `C₂ = 27/(16π)`, while on unit support this shape normalises with `9/π`).
    ///
    /// # References
    /// H. Wendland (1995); W. Dehnen, H. Aly, "Improving convergence in smoothed particle
    /// hydrodynamics simulations without pairing instability", MNRAS 425 (2012).
    ///
    /// # Example
    /// ```
    /// use integrals::{Kernel, kernels::Wendland4};
    /// assert_eq!(Wendland4::INFO.normalization, "9/π");
    /// ```
    #[kernel(laplacian = Wendland4Laplacian)]
    pub Wendland4 = "(1 - q)^6 (1 + 6q + 35/3 q^2)";
}
