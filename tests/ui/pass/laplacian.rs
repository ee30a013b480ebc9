use integrals::{Kernel, Laplacian};

integrals::kernel! {
    /// A user's kernel and its Laplacian twin.
    #[kernel(laplacian = MineLaplacian)]
    pub Mine = "(1 - q)^4 (1 + 4q)";
}

fn main() {
    assert_eq!(<Mine as Laplacian>::TWIN_SCALE_TEXT, "14");
    assert_eq!(MineLaplacian::INFO.name, "mine-laplacian");
}
