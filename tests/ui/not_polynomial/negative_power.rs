integrals::kernel! {
    pub Bad = "(1 - q)^2 q^-1";
}

fn main() {}
