integrals::kernel! {
    pub Bad = (1 - q)^4;
}

fn main() {}
