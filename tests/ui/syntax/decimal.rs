integrals::kernel! {
    pub Bad = "(1 - q)^4 (1 + 0.25q)";
}

fn main() {}
