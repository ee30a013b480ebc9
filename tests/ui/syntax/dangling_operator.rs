integrals::kernel! {
    pub Bad = "(1 - q)^4 (1 + 4q) +";
}

fn main() {}
