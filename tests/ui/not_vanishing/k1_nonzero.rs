integrals::kernel! {
    pub Bad = "(1 - q)^4 (1 + 4q) + 1/10";
}

fn main() {}
