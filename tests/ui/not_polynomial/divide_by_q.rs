integrals::kernel! {
    pub Bad = "(1 - q)^2 + (1 - q)/q";
}

fn main() {}
