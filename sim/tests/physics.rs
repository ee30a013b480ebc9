//! Physics at the quick (CI-sized) resolutions: hydrostatic pressure and density, no
//! penetration, the dam-break front against Martin & Moyce, no energy blow-up, and the stop on a
//! blow-up. Full-resolution numbers are in `docs/validation.md` (`sim validate`).

use std::path::PathBuf;

use sim::run::{run_full, RunOptions, Summary};
use sim::scene::{self, BoundaryModel, Overrides};

fn out_dir(name: &str) -> PathBuf {
    // Tests run in parallel: every call gets its own directory.
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("sim-test-{}-{k}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet(dir: &PathBuf) -> RunOptions {
    let mut o = RunOptions::new(dir);
    o.progress = false;
    o.vtk = false;
    o.frames = false;
    o
}

fn run_quick(
    name: &str,
    model: Option<BoundaryModel>,
    end_time: Option<f64>,
) -> (Summary, scene::Scene, sim::run::FinalState) {
    let ov = Overrides {
        quick: true,
        model,
        end_time,
        ..Default::default()
    };
    let s = scene::load(name, &ov).unwrap();
    let dir = out_dir(&format!("{name}-{}", s.model.name()));
    let (summary, state) = run_full(&s, &quiet(&dir)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    (summary, s, state)
}

#[test]
#[ignore = "minutes in a debug build; run: cargo test -p sim --release -- --include-ignored"]
fn hydrostatic_pressure_and_density() {
    let (summary, s, state) = run_quick("hydrostatic", None, None);
    assert_eq!(summary.penetrations, 0);
    // After settling (t ≥ 1 s): DFSPH keeps the compression small.
    assert!(
        summary.mean_density_error <= 1e-3,
        "{}",
        summary.mean_density_error
    );
    assert!(
        summary.max_density_error <= 1e-2,
        "{}",
        summary.max_density_error
    );
    let hs = sim::validate::hydrostatic(&s, &state);
    // The floor carries the weight of the column: p(0) = ρ₀ g H with H = Σm / (ρ₀ W). With
    // 20 rows of particles and h = H/8 the fit is rough (10 %); docs/validation.md has the full
    // resolution.
    assert!(
        hs.bottom_pressure_error.abs() < 0.10,
        "bottom pressure {} vs ρ₀gH = {}",
        hs.bottom_pressure,
        hs.expected_bottom_pressure
    );
    assert!((hs.gradient_ratio - 1.0).abs() < 0.1, "{hs:?}");
    // Next to the walls the density is the rest density: no deficiency, no gap.
    assert!((hs.wall_density_mean - 1.0).abs() < 5e-3, "{hs:?}");
    assert!(hs.wall_distance_mean < 0.75, "{hs:?}");
}

#[test]
#[ignore = "minutes in a debug build; run: cargo test -p sim --release -- --include-ignored"]
fn dam_break_front_follows_martin_and_moyce() {
    let (summary, _, _) = run_quick("dam-break", None, None);
    assert_eq!(summary.penetrations, 0);
    let dev = summary.front_deviation.expect("the front reaches T = 3.5");
    assert!(
        dev <= 0.10,
        "mean relative deviation of Z for T ≤ 3.5: {dev}"
    );
    let front = summary.front.unwrap();
    // The front only moves forward and starts at the column's width.
    assert!((front[0][1] - 1.0).abs() < 1e-9, "{:?}", front[0]);
    assert!(
        front.windows(2).all(|w| w[1][1] >= w[0][1] - 0.05),
        "{front:?}"
    );
}

#[test]
#[ignore = "minutes in a debug build; run: cargo test -p sim --release -- --include-ignored"]
fn dam_break_energy_does_not_grow() {
    let ov = Overrides {
        quick: true,
        ..Default::default()
    };
    let s = scene::load("dam-break", &ov).unwrap();
    let dir = out_dir("energy");
    let (_, _) = run_full(&s, &quiet(&dir)).unwrap();
    let text = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let rows = sim::output::read_diagnostics(&text);
    let _ = std::fs::remove_dir_all(&dir);
    let e0 = rows[0].kinetic_energy + rows[0].potential_energy;
    let released = rows
        .iter()
        .map(|r| e0 - r.potential_energy)
        .fold(0.0, f64::max);
    assert!(released > 0.0);
    for r in &rows {
        let e = r.kinetic_energy + r.potential_energy;
        // Gravity is the only source: the total never exceeds the start by more than 2 % of the
        // energy released so far.
        assert!(
            e <= e0 + 0.02 * released,
            "t = {}: E = {e}, E0 = {e0}",
            r.time
        );
    }
    let last = rows.last().unwrap();
    assert!(last.kinetic_energy + last.potential_energy < e0);
}

/// Penetration-free runs of the corner scenes (the default model) up to shortly after the
/// impact on the corner.
#[test]
#[ignore = "minutes in a debug build; run: cargo test -p sim --release -- --include-ignored"]
fn corners_have_no_penetrations() {
    for c in [
        "corner-30",
        "corner-45",
        "corner-60",
        "corner-90",
        "corner-120",
    ] {
        let (summary, _, _) = run_quick(c, None, Some(0.25));
        assert_eq!(summary.penetrations, 0, "{c}");
        assert_eq!(summary.status, "ok");
    }
}

/// Every boundary model on the dam break and the sharpest corner.
#[test]
#[ignore = "minutes in a debug build; run: cargo test -p sim --release -- --include-ignored"]
fn every_boundary_model_keeps_particles_out_of_the_walls() {
    for model in [BoundaryModel::MlsBarycentric, BoundaryModel::Mirror] {
        for c in ["dam-break", "corner-30"] {
            let (summary, _, _) = run_quick(c, Some(model), Some(0.25));
            assert_eq!(summary.penetrations, 0, "{c} {}", model.name());
        }
    }
}

/// The exhaustive check: every scene with every model at the quick resolution over the full
/// quick end time. Slow in debug builds; run with
/// `cargo test -p sim --release --test physics -- --ignored`.
#[test]
#[ignore = "slow; run: cargo test -p sim --release -- --include-ignored"]
fn every_scene_and_model_has_no_penetrations() {
    for (name, _) in scene::BUILTIN {
        for model in BoundaryModel::ALL {
            let (summary, _, _) = run_quick(name, Some(model), None);
            assert_eq!(summary.penetrations, 0, "{name} {}", model.name());
            assert_eq!(summary.status, "ok", "{name} {}", model.name());
        }
    }
}

/// A few steps of the quick dam break, fast enough for a debug build: nothing gets into a wall,
/// the mass is conserved, the density stays near rest, and the energy does not grow.
#[test]
fn dam_break_smoke() {
    let s = scene::load(
        "dam-break",
        &Overrides {
            quick: true,
            ..Default::default()
        },
    )
    .unwrap();
    let mut sim = sim::solver::Sim::<integrals::kernels::Wendland4>::new(&s);
    let mass: f64 = sim.mass.iter().sum();
    let e0 = sim.kinetic_energy() + sim.potential_energy();
    for _ in 0..15 {
        let st = sim.step(f64::INFINITY).unwrap();
        assert_eq!(st.penetrations, 0);
    }
    assert_eq!(sim.penetrations, 0);
    assert!((sim.mass.iter().sum::<f64>() - mass).abs() < 1e-12 * mass);
    let (mean, max) = sim.density_error();
    assert!(mean < 1e-3 && max < 0.05, "{mean} {max}");
    let e = sim.kinetic_energy() + sim.potential_energy();
    assert!(e <= e0 * (1.0 + 1e-3), "{e} > {e0}");
    assert!(sim.kinetic_energy() > 0.0);
}

#[test]
fn a_nan_stops_the_run_with_a_clear_error() {
    let s = scene::load(
        "dam-break",
        &Overrides {
            quick: true,
            ..Default::default()
        },
    )
    .unwrap();
    let mut sim = sim::solver::Sim::<integrals::kernels::Wendland4>::new(&s);
    sim.step(f64::INFINITY).unwrap();
    sim.v[7].x = f64::NAN;
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    sim.v[7].x = 1e6;
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert!(e.to_string().contains("CFL collapse"), "{e}");
}
