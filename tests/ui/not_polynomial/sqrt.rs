integrals::kernel! {
    pub Bad = "(1 - q)^2 sqrt(q)";
}

fn main() {}
