//! Hydrostatic measurements at a chosen spacing (an experiment helper):
//! `cargo run --release -p sim --example hydro_probe -- [SPACING] [MODEL]`.
//! Prints the `Hydrostatic` measurements of `sim validate` and the time-averaged pressure of
//! the first particle rows against `ρ₀ g (H − y)`.
use sim::run::{self, RunOptions};
use sim::scene::{self, BoundaryModel, Overrides};
use sim::validate::{floor_probes, hydrostatic};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spacing = args.get(1).map(|s| s.parse::<f64>().expect("spacing"));
    let model = args
        .get(2)
        .map(|m| BoundaryModel::from_name(m).expect("model"));
    let ov = Overrides {
        spacing,
        model,
        ..Default::default()
    };
    let scene = scene::load("hydrostatic", &ov).expect("scene");
    let mut ro = RunOptions::new("out/hydro_probe");
    ro.probes = floor_probes(&scene);
    ro.vtk = false;
    ro.frames = false;
    ro.progress = false;
    let (summary, state) = run::run_full(&scene, &ro).expect("run");
    let hs = hydrostatic(&scene, &state);
    println!("{summary:?}");
    println!("{hs:#?}");
    let dx = scene.spacing;
    let g = scene.gravity.norm();
    let floor = state.x.iter().map(|p| p.y).fold(f64::INFINITY, f64::min) - 0.5 * dx;
    let (x0, x1) = (
        state.x.iter().map(|p| p.x).fold(f64::INFINITY, f64::min) + scene.h(),
        state
            .x
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max)
            - scene.h(),
    );
    let mut rows = [(0.0, 0usize); 10];
    for (p, pr) in state.x.iter().zip(&state.mean_pressure) {
        let r = ((p.y - floor) / dx).floor() as usize;
        if r < rows.len() && p.x > x0 && p.x < x1 {
            rows[r].0 += pr;
            rows[r].1 += 1;
        }
    }
    for (r, (s, n)) in rows.iter().enumerate() {
        let y = (r as f64 + 0.5) * dx;
        let expect = scene.rest_density * g * (hs.height - y);
        println!(
            "row {}: {:+.2} %",
            r + 1,
            100.0 * (s / *n.max(&1) as f64 / expect - 1.0)
        );
    }
}
