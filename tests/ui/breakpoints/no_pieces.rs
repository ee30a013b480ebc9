integrals::kernel! {
    pub Bad = {};
}

fn main() {}
