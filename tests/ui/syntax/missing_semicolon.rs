integrals::kernel! {
    pub Bad = "(1 - q)^4 (1 + 4q)"
    pub AlsoBad = "(1 - q)^3";
}

fn main() {}
