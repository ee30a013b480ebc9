//! Physics at the quick (CI-sized, `--quick`) resolutions: hydrostatic pressure and density, no
//! penetration in any scene with any boundary model, the dam-break front against Martin & Moyce,
//! no energy blow-up, and the stop on a blow-up. Every expected value comes from physics (ρ₀gH,
//! the Martin & Moyce data, energy conservation), never from the code under test.
//! Full-resolution numbers are in `docs/validation.md` (`sim validate`).
//!
//! Each scene × model runs once per test binary (the runs are shared between the tests that
//! look at them).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

use sim::output::Diagnostics;
use sim::run::{run_full, FinalState, RunOptions, Summary};
use sim::scene::{self, BoundaryModel, Overrides, Scene};

fn out_dir(name: &str) -> PathBuf {
    // Tests run in parallel: every call gets its own directory.
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("sim-test-{}-{k}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A finished quick run.
struct Run {
    summary: Summary,
    scene: Scene,
    state: FinalState,
    diagnostics: Vec<Diagnostics>,
    /// `wall_forces.csv`: `(t, solid, fx, fy, torque)` rows.
    wall_forces: Vec<(f64, String, f64, f64, f64)>,
    /// `probes.csv` (when the scene has probes).
    probes: Vec<ProbeRow>,
    /// `bodies.csv` (when the scene has moving solids): its header, then each row's columns
    /// `t, x, y, angle, vx, vy, omega, fx, fy, torque` (the body's name left out).
    bodies: Vec<(String, [f64; 10])>,
}

/// A row of `probes.csv`: `(t, probe, x, y, (u, v))`, no velocity where no fluid is near.
type ProbeRow = (f64, String, f64, f64, Option<(f64, f64)>);

/// One run of the scene `name` with the overrides `ov`.
fn run_once(name: &str, ov: &Overrides) -> Run {
    let scene = scene::load(name, ov).unwrap();
    let model = scene.model;
    let dir = out_dir(&format!("{name}-{}", model.name()));
    let mut o = RunOptions::new(&dir);
    o.progress = false;
    o.vtk = false;
    o.frames = false;
    if name == "hydrostatic" {
        o.probes = sim::validate::floor_probes(&scene);
    }
    let (summary, state) =
        run_full(&scene, &o).unwrap_or_else(|e| panic!("{name} {}: {e}", model.name()));
    let text = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let diagnostics = sim::output::read_diagnostics(&text);
    let forces = std::fs::read_to_string(dir.join("wall_forces.csv")).unwrap();
    let mut lines = forces.lines();
    assert_eq!(lines.next(), Some(sim::run::WALL_FORCES_HEADER));
    let wall_forces = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let num = |k: usize| c[k].parse::<f64>().unwrap();
            (num(0), c[1].to_string(), num(2), num(3), num(4))
        })
        .collect();
    let probes = std::fs::read_to_string(dir.join("probes.csv"))
        .map(|text| {
            text.lines()
                .skip(1)
                .map(|l| {
                    let c: Vec<&str> = l.split(',').collect();
                    let num = |k: usize| c[k].parse::<f64>().unwrap();
                    let uv = (!c[5].is_empty()).then(|| (num(5), num(6)));
                    (num(0), c[1].to_string(), num(3), num(4), uv)
                })
                .collect()
        })
        .unwrap_or_default();
    let bodies = std::fs::read_to_string(dir.join("bodies.csv"))
        .map(|text| {
            let mut lines = text.lines();
            assert_eq!(lines.next(), Some(sim::run::BODIES_HEADER));
            lines
                .map(|l| {
                    let c: Vec<&str> = l.split(',').collect();
                    assert_eq!(c.len(), 11, "{l}");
                    let num = |k: usize| c[k].parse::<f64>().unwrap();
                    let cols = [0, 2, 3, 4, 5, 6, 7, 8, 9, 10].map(num);
                    (c[1].to_string(), cols)
                })
                .collect()
        })
        .unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    Run {
        summary,
        scene,
        state,
        diagnostics,
        wall_forces,
        probes,
        bodies,
    }
}

/// The quick run of a scene with a boundary model (the scene's own when `None`), shared.
fn quick(name: &str, model: Option<BoundaryModel>) -> Arc<Run> {
    type Slot = Arc<OnceLock<Arc<Run>>>;
    static RUNS: OnceLock<Mutex<HashMap<(String, &'static str), Slot>>> = OnceLock::new();
    let model = model.unwrap_or_else(|| {
        scene::load(
            name,
            &Overrides {
                quick: true,
                ..Default::default()
            },
        )
        .unwrap()
        .model
    });
    let slot = RUNS
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry((name.to_string(), model.name()))
        .or_default()
        .clone();
    slot.get_or_init(|| {
        let ov = Overrides {
            quick: true,
            model: Some(model),
            ..Default::default()
        };
        Arc::new(run_once(name, &ov))
    })
    .clone()
}

#[test]
fn hydrostatic_pressure_and_density() {
    let run = quick("hydrostatic", None);
    let (summary, s) = (&run.summary, &run.scene);
    assert_eq!(summary.status, "ok");
    assert_eq!(summary.penetrations, 0);
    // After settling (t ≥ 1 s) the tank is incompressible to the bars.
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
    let hs = sim::validate::hydrostatic(s, &run.state);
    // The floor carries the weight of the column: p = ρ₀ g H with H = Σm / (ρ₀ W), the height
    // of the column at rest density (computed from the masses and the tank width, not by the
    // solver).
    let rho0 = s.rest_density;
    let g = s.gravity.norm();
    let (lo, hi) = sim::geometry::bbox(&s.particles);
    let width = hi.x - lo.x + s.spacing;
    let total: f64 = run.state.mass.iter().sum();
    let expected = rho0 * g * total / (rho0 * width);
    assert!((hs.expected_bottom_pressure - expected).abs() < 1e-9 * expected);
    // The bulk pressure profile (a line through the time-averaged pressures deeper than 2h),
    // extrapolated to the floor, and its slope against ρ₀g. The bar is 2 % at full
    // resolution (docs/validation.md); with 20 rows and h = 4 Δx the line spans 11 rows, so
    // 3 % here.
    assert!(
        (hs.bottom_pressure / expected - 1.0).abs() <= 0.03,
        "bulk line fit at the floor {} vs ρ₀gH = {expected}",
        hs.bottom_pressure
    );
    assert!((hs.gradient_ratio - 1.0).abs() < 0.03, "{hs:?}");
    // The pressure the floor carries in the model (the MLS boundary pressure there): +1.0 % at
    // full resolution (the bar is 2 %), about +1 % here too; 3 % at this resolution,
    // as for the bulk line. (At h = 3 Δx it was +5.6 % at full resolution: docs/validation.md.)
    assert!(
        (hs.wall_pressure / expected - 1.0).abs() <= 0.03,
        "floor pressure {} vs ρ₀gH = {expected}",
        hs.wall_pressure
    );
    // Next to the walls the density is the rest density: no deficiency, no gap (a gap: the
    // first particles farther than the half spacing of the initial lattice). They settle a
    // little closer, the more so the fewer rows a support spans (h = 4 Δx: 0.43 Δx at full
    // resolution, 0.41 Δx at half, about 0.26 Δx with the 20 rows here), but never onto the wall.
    assert!((hs.wall_density_mean - 1.0).abs() < 5e-3, "{hs:?}");
    assert!(hs.wall_density_min > 0.99, "{hs:?}");
    assert!(
        hs.wall_distance_mean <= 0.65 && hs.wall_distance_mean >= 0.15,
        "mean wall distance {} Δx",
        hs.wall_distance_mean
    );
    // At rest: the velocities are far below the free-fall speed √(2gH) of the column.
    assert!(
        hs.rms_velocity < 0.01 * (2.0 * g * hs.height).sqrt(),
        "{hs:?}"
    );
}

/// The tank carries the water at rest: the force the fluid exerts on the walls, averaged over
/// the settled outputs, is its weight `Σm g` straight down, and its torque about the origin (the
/// tank's reference point) that of the weight at the fluid's centre of mass; both from the
/// masses and positions, not from the solver's wall terms.
#[test]
fn hydrostatic_walls_carry_the_weight() {
    let run = quick("hydrostatic", None);
    let s = &run.scene;
    let st = &run.state;
    let mass: f64 = st.mass.iter().sum();
    let xc = st.x.iter().zip(&st.mass).map(|(x, m)| x.x * m).sum::<f64>() / mass;
    let g = s.gravity;
    let weight = g * mass;
    let settled: Vec<_> = run
        .wall_forces
        .iter()
        .filter(|r| r.0 >= s.statistics_from && r.1 == "tank")
        .collect();
    assert!(settled.len() >= 5, "{} settled rows", settled.len());
    let n = settled.len() as f64;
    let fx = settled.iter().map(|r| r.2).sum::<f64>() / n;
    let fy = settled.iter().map(|r| r.3).sum::<f64>() / n;
    let torque = settled.iter().map(|r| r.4).sum::<f64>() / n;
    let w = weight.norm();
    assert!(
        (fy - weight.y).abs() <= 0.02 * w,
        "fy {fy} vs the weight {}",
        weight.y
    );
    assert!(fx.abs() <= 0.02 * w, "fx {fx} (weight {w})");
    let expected = xc * weight.y;
    assert!(
        (torque - expected).abs() <= 0.03 * expected.abs(),
        "torque {torque} vs {expected}"
    );
}

/// The lid-driven cavity at Re = 100 against Ghia, Ghia & Shin (1982), Tables I and II: `u`
/// along the vertical centreline and `v` along the horizontal one at the end of the quick run
/// (10 L/U), the probes interpolated linearly to the table's points in [0.1, 0.9]. Measured:
/// within 0.07 (u) and 0.03 (v) of the table at this resolution (25 × 25 particles), 0.043 and
/// 0.021 at the scene's own (50 × 50). The lid's drag on the fluid is pushed back on the lid.
#[test]
fn the_cavity_follows_ghia_ghia_and_shin() {
    let run = quick("cavity-100", None);
    assert_eq!(run.summary.status, "ok");
    let (u_table, v_table) = sim::analytic_flows::ghia_centrelines(100).unwrap();
    let end = run.probes.iter().map(|r| r.0).fold(0.0, f64::max);
    assert!(
        end >= run.scene.end_time - 1e-9,
        "the last probe row at {end}"
    );
    let profile = |probe: &str, along_y: bool| -> Vec<(f64, f64)> {
        let mut p: Vec<(f64, f64)> = run
            .probes
            .iter()
            .filter(|r| r.0 == end && r.1 == probe)
            .filter_map(|r| {
                let (u, v) = r.4?;
                Some(if along_y { (r.3, u) } else { (r.2, v) })
            })
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    };
    let interp = |p: &[(f64, f64)], s: f64| -> f64 {
        let k = p
            .windows(2)
            .position(|w| w[0].0 <= s && s <= w[1].0)
            .unwrap();
        let (a, b) = (p[k], p[k + 1]);
        a.1 + (s - a.0) / (b.0 - a.0) * (b.1 - a.1)
    };
    let worst = |p: &[(f64, f64)], table: &sim::analytic_flows::Centreline| {
        table
            .coordinate
            .iter()
            .zip(&table.velocity)
            .filter(|(s, _)| (0.1..=0.9).contains(*s))
            .map(|(s, want)| (interp(p, *s) - want).abs())
            .fold(0.0, f64::max)
    };
    let (u, v) = (profile("vertical", true), profile("horizontal", false));
    assert!(u.len() >= 15 && v.len() >= 15, "{} {}", u.len(), v.len());
    let (du, dv) = (worst(&u, &u_table), worst(&v, &v_table));
    assert!(du <= 0.1, "u on x = 1/2: {du} from Ghia et al.");
    assert!(dv <= 0.05, "v on y = 1/2: {dv} from Ghia et al.");
    // The primary vortex turns clockwise: backflow at the centre.
    assert!(interp(&u, 0.5) < -0.1);
    let late: Vec<_> = run
        .wall_forces
        .iter()
        .filter(|r| r.1 == "lid" && r.0 >= 5.0)
        .collect();
    assert!(
        !late.is_empty() && late.iter().all(|r| r.2 < 0.0),
        "{late:?}"
    );
}

#[test]
fn dam_break_front_follows_martin_and_moyce() {
    let run = quick("dam-break", None);
    let summary = &run.summary;
    assert_eq!(summary.penetrations, 0);
    let dev = summary.front_deviation.expect("the front reaches T = 3.5");
    assert!(
        dev <= 0.10,
        "mean relative deviation of Z for T ≤ 3.5: {dev}"
    );
    let front = summary.front.as_ref().unwrap();
    // The front starts at the column's width and only moves forward, up to a few particle
    // spacings: the front is the farthest particle with three neighbours, and a small spray
    // cluster that runs ahead of the surge and then falls back or thins out takes it back by a
    // spacing or two. Where that happens is chaotic (it moves with the last bit of the
    // integrals), so the check allows three spacings; a surge that really turns back (a
    // reflection, a leak) moves by far more.
    assert!((front[0][1] - 1.0).abs() < 1e-9, "{:?}", front[0]);
    let s = &run.scene;
    let step_back = 3.0 * s.spacing / s.dam_break.unwrap().a;
    assert!(
        front.windows(2).all(|w| w[1][1] >= w[0][1] - step_back),
        "{front:?}"
    );
}

#[test]
fn dam_break_energy_does_not_grow() {
    let run = quick("dam-break", None);
    let rows = &run.diagnostics;
    let e0 = rows[0].kinetic_energy + rows[0].potential_energy;
    let released = rows
        .iter()
        .map(|r| e0 - r.potential_energy)
        .fold(0.0, f64::max);
    assert!(released > 0.0);
    for r in rows {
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

/// The corner scenes with their own model, through the impact on the corner.
#[test]
fn corners_have_no_penetrations() {
    for c in sim::validate::CORNER_SCENES {
        let run = quick(c, None);
        assert_eq!(run.summary.penetrations, 0, "{c}");
        assert_eq!(run.summary.status, "ok", "{c}");
    }
}

/// The other boundary models on the dam break and the sharpest corner.
#[test]
fn every_boundary_model_keeps_particles_out_of_the_walls() {
    for model in [BoundaryModel::MlsBarycentric, BoundaryModel::Mirror] {
        for c in ["dam-break", "corner-30"] {
            let run = quick(c, Some(model));
            assert_eq!(run.summary.penetrations, 0, "{c} {}", model.name());
        }
    }
}

/// The exhaustive check: every scene with every model at the quick resolution over the full
/// quick end time.
#[test]
fn every_scene_and_model_has_no_penetrations() {
    for (name, _) in scene::BUILTIN {
        for model in BoundaryModel::ALL {
            let run = quick(name, Some(model));
            assert_eq!(run.summary.penetrations, 0, "{name} {}", model.name());
            assert_eq!(run.summary.status, "ok", "{name} {}", model.name());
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
    let mass: f64 = sim.fluid.mass.iter().sum();
    let e0 = sim.kinetic_energy() + sim.potential_energy();
    for _ in 0..15 {
        let st = sim.step(f64::INFINITY).unwrap();
        assert_eq!(st.penetrations, 0);
    }
    assert_eq!(sim.penetrations, 0);
    assert!((sim.fluid.mass.iter().sum::<f64>() - mass).abs() < 1e-12 * mass);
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
    sim.fluid.v[7].x = f64::NAN;
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    sim.fluid.v[7].x = 1e6;
    let e = sim.step(f64::INFINITY).unwrap_err();
    assert!(e.to_string().contains("CFL collapse"), "{e}");
}

/// At `h = 4 Δx` the dam break's Jacobi relaxation `ω = 0.7` is too large (its first solves
/// diverged and the run blew up within 100 steps); the solver notices the growing residual,
/// restarts the solve with half the relaxation and runs on.
#[test]
fn a_diverging_pressure_solve_restarts_with_less_relaxation() {
    let ov = Overrides {
        quick: true,
        support: Some(4.0),
        ..Default::default()
    };
    let summary = run_once("dam-break", &ov).summary;
    assert_eq!(summary.status, "ok");
    assert_eq!(summary.penetrations, 0);
    assert!(summary.relaxation_cuts >= 1, "{summary:?}");
}

/// A scene with `[[probes]]` writes `probes.csv`: one row per sample point at every output
/// time, the still fluid sampled at its rest density, empty fields above the free surface.
#[test]
fn probes_are_written_at_every_output_time() {
    let (_, src) = scene::BUILTIN
        .iter()
        .find(|(n, _)| *n == "hydrostatic")
        .expect("built-in");
    let ov = Overrides {
        quick: true,
        end_time: Some(0.02),
        ..Default::default()
    };
    let base = Scene::parse(src, "hydrostatic", &ov).unwrap();
    let (lo, hi) = (base.domain_min, base.domain_max);
    let probe = format!(
        "\n[[probes]]\nname = \"vertical\"\nstart = [{x}, {y0}]\nend = [{x}, {y1}]\npoints = 7\n",
        x = 0.5 * (lo.x + hi.x),
        y0 = lo.y,
        y1 = hi.y,
    );
    let s = Scene::parse(&format!("{src}{probe}"), "hydrostatic", &ov).unwrap();
    let top = s.particles.iter().fold(f64::MIN, |t, p| t.max(p.y));
    let dir = out_dir("probes");
    let mut o = RunOptions::new(&dir);
    o.progress = false;
    o.vtk = false;
    o.frames = false;
    run_full(&s, &o).unwrap();
    let text = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    let diagnostics = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,probe,i,x,y,u,v,rho"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let outputs = diagnostics.lines().count() - 1;
    assert_eq!(rows.len(), 7 * outputs);
    let (mut filled, mut empty, mut checked) = (0, 0, 0);
    for r in &rows {
        assert_eq!(r.len(), 8);
        assert_eq!(r[1], "vertical");
        if r[7].is_empty() {
            empty += 1;
            assert!(r[5].is_empty() && r[6].is_empty());
        } else {
            filled += 1;
            // Below the free surface's kernel-deficient layer the density is the rest density.
            let y: f64 = r[4].parse().unwrap();
            let rho: f64 = r[7].parse().unwrap();
            if y < top - 2.0 * s.h() {
                checked += 1;
                assert!((rho / s.rest_density - 1.0).abs() < 0.02, "{r:?}");
            }
        }
    }
    assert!(filled > 0 && empty > 0, "{filled} filled, {empty} empty");
    assert!(checked > 0, "no sample point below the surface layer");
}

/// The Taylor–Couette scene's start-up (the first half second at quick resolution), with
/// no-slip walls: the turning inner cylinder drags the fluid round (the probe's velocity is
/// counter-clockwise and largest next to it, the sense of `u_θ = A r + B/r`), the fluid
/// resists its rotation (a negative torque, the sign of `−4πμB`) and drags the fixed outer
/// walls along (positive torques), and no particle enters a wall. Its full-resolution
/// figures, which miss the validation's bars, are in `scenes/taylor-couette.toml`.
#[test]
fn the_inner_cylinder_of_taylor_couette_drags_the_fluid_round() {
    let ov = Overrides {
        quick: true,
        end_time: Some(0.5),
        ..Default::default()
    };
    let run = run_once("taylor-couette", &ov);
    assert_eq!(run.summary.status, "ok");
    assert_eq!(run.summary.penetrations, 0);
    assert!(run.scene.no_slip);
    let end = run.probes.iter().map(|r| r.0).fold(0.0, f64::max);
    let v: Vec<(f64, f64)> = run
        .probes
        .iter()
        .filter(|r| r.0 == end && r.1 == "radial")
        .filter_map(|r| r.4.map(|(_, v)| (r.2, v)))
        .collect();
    assert!(v.len() >= 20, "{}", v.len());
    let near_inner = v
        .iter()
        .filter(|p| p.0 < 0.6)
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let near_outer = v
        .iter()
        .filter(|p| p.0 > 0.9)
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        near_inner > 0.1 && near_inner > 3.0 * near_outer.max(0.0),
        "{v:?}"
    );
    let last = |solid: &str| {
        run.wall_forces
            .iter()
            .filter(|r| r.1 == solid && r.0 == end)
            .map(|r| r.4)
            .next()
            .unwrap()
    };
    assert!(last("inner") < 0.0, "{}", last("inner"));
    assert!(last("outer-top") > 0.0 && last("outer-bottom") > 0.0);
}

/// A periodic channel has no seam: at the start, every particle of a row across the channel
/// has the same density and mass as the row's others (and nearly the same neighbour count),
/// those next to the
/// periodic boundary included (they see the far side's particles and walls through their
/// images; without them they would miss up to half their support).
#[test]
fn a_periodic_channel_has_no_seam() {
    for name in ["couette", "poiseuille"] {
        let scene = scene::load(
            name,
            &Overrides {
                quick: true,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(scene.periodic, [true, false]);
        let sim = sim::solver::Sim::<integrals::kernels::Wendland4>::new(&scene);
        let f = &sim.fluid;
        let mut rows: HashMap<i64, Vec<usize>> = HashMap::new();
        for (i, p) in f.x.iter().enumerate() {
            rows.entry((p.y / scene.spacing).floor() as i64)
                .or_default()
                .push(i);
        }
        assert!(rows.len() >= 10);
        for (row, members) in &rows {
            let first = members[0];
            for &i in members {
                // (Neighbour counts may differ by the lattice points at exactly `h`, where
                // `W` vanishes: rounding decides on which side they fall.)
                assert!(
                    f.neighbours[i].abs_diff(f.neighbours[first]) <= 4,
                    "{name} row {row}"
                );
                assert!(
                    (f.rho[i] - f.rho[first]).abs() <= 1e-12 * f.rho[first],
                    "{name} row {row}"
                );
                assert!(
                    (f.mass[i] - f.mass[first]).abs() <= 1e-12 * f.mass[first],
                    "{name} row {row}"
                );
            }
        }
    }
}

/// Start-up Couette and Poiseuille flow at quick resolution (10 × 20 particles) against the
/// series solutions of Morris, Fox & Zhu (1997, eqs. 21–22), `sim::analytic_flows`: the RMS
/// deviation of the probe's `u(y)` over the channel's interior, relative to the steady speed
/// scale (the plate's `U`; the centre's `f L²/8ν`), at `t ν/L² = 0.05, 0.1, 0.2, 0.5` and at
/// the end (steady). Measured at this resolution: Couette 1.2, 1.0, 0.8, 0.6, 0.6 %;
/// Poiseuille 1.0, 1.6, 2.5, 3.4, 3.5 % (the plates' drag is about 4 % weak at this
/// resolution, so the steady flow runs fast). Full resolution: `scenes/couette.toml`,
/// `scenes/poiseuille.toml`.
#[test]
fn channel_flows_follow_their_series_solutions() {
    for (name, bars) in [
        ("couette", [0.02, 0.02, 0.015, 0.01, 0.01]),
        ("poiseuille", [0.02, 0.025, 0.035, 0.045, 0.045]),
    ] {
        let run = quick(name, None);
        assert_eq!(run.summary.status, "ok");
        assert_eq!(run.summary.penetrations, 0);
        let r = &run.scene.reference;
        let (l, f, u_wall, nu) = (r["l"], r["f"], r["u_wall"], r["nu"]);
        let (series, scale): (Box<dyn Fn(f64, f64) -> f64>, f64) = if r["kind"] == 0.0 {
            (
                Box::new(move |y, t| sim::analytic_flows::poiseuille_u(y, t, 0.0, l, f, nu)),
                f * l * l / (8.0 * nu),
            )
        } else {
            (
                Box::new(move |y, t| sim::analytic_flows::couette_u(y, t, 0.0, l, u_wall, nu)),
                u_wall,
            )
        };
        let end = run.probes.iter().map(|p| p.0).fold(0.0, f64::max);
        let times = [0.05, 0.1, 0.2, 0.5].map(|s| s * l * l / nu);
        for (t, bar) in times.iter().chain([end].iter()).zip(bars) {
            let dev: Vec<f64> = run
                .probes
                .iter()
                .filter(|p| (p.0 - t).abs() < 1e-9 && p.1 == "profile" && p.3 > 0.0 && p.3 < l)
                .filter_map(|p| p.4.map(|(u, _)| u - series(p.3, *t)))
                .collect();
            assert!(dev.len() >= 15, "{name} at {t}: {} samples", dev.len());
            let rms = (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt() / scale;
            assert!(
                rms <= bar,
                "{name} at t = {t}: RMS {rms} of the speed scale (bar {bar})"
            );
        }
    }
}

/// Archimedes' principle at quick resolution (`scenes/archimedes.toml`: a cylinder held fixed
/// under still water): once settled, the vertical force the water exerts on the cylinder is
/// the weight of the water it displaces, `ρ₀ g π R²` per unit depth, and the horizontal one
/// vanishes. Measured: +0.27 % at this resolution (R = 8 spacings), +0.14 % at full resolution
/// (20 spacings). The `[reference]` table agrees with the scene's physics and geometry.
#[test]
fn a_submerged_cylinder_feels_the_weight_of_the_water_it_displaces() {
    let run = quick("archimedes", None);
    assert_eq!(run.summary.status, "ok");
    assert_eq!(run.summary.penetrations, 0);
    let (scene, r) = (&run.scene, &run.scene.reference);
    assert_eq!(r["rho"], scene.rest_density);
    assert_eq!(r["g"], scene.gravity.norm());
    let cyl = scene
        .solids
        .iter()
        .position(|s| s.name == "cylinder")
        .unwrap();
    let radii: Vec<f64> = scene
        .triangles
        .iter()
        .filter(|t| t.solid == cyl)
        .flat_map(|t| t.vertices)
        .map(|p| (p - scene.solids[cyl].reference).norm())
        .collect();
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    assert!((rmax - r["R"]).abs() < 1e-9, "{rmax} vs R = {}", r["R"]);
    let settled: Vec<_> = run
        .wall_forces
        .iter()
        .filter(|f| f.1 == "cylinder" && f.0 >= scene.statistics_from)
        .collect();
    assert!(settled.len() >= 5, "{} outputs", settled.len());
    let mean = |k: fn(&&(f64, String, f64, f64, f64)) -> f64| {
        settled.iter().map(k).sum::<f64>() / settled.len() as f64
    };
    let (fx, fy) = (mean(|f| f.2), mean(|f| f.3));
    let want = r["rho"] * r["g"] * std::f64::consts::PI * r["R"] * r["R"];
    assert!(
        (fy / want - 1.0).abs() < 0.01,
        "F_y = {fy}, rho g pi R^2 = {want}"
    );
    assert!(fx.abs() < 0.005 * want, "F_x = {fx}");
}

/// A prescribed rotation (`scenes/stirrer.toml`, a paddle turning under water): the run keeps
/// every particle out of the paddle and the tank, `bodies.csv` follows the motion (the angle
/// `Ω t`, the centre in place, the rotation rate), and the water resists the paddle (its mean
/// torque on it opposes the rotation).
#[test]
fn a_turning_paddle_keeps_the_water_out_and_feels_its_drag() {
    let run = quick("stirrer", None);
    assert_eq!(run.summary.status, "ok");
    assert_eq!(run.summary.penetrations, 0);
    let m = run.scene.solids[1].motion.expect("the paddle moves");
    assert!(run.bodies.len() >= 20);
    for (name, c) in &run.bodies {
        assert_eq!(name, "paddle");
        let t = c[0];
        assert!(
            (c[3] - m.angular_velocity * t).abs() < 1e-12,
            "angle at {t}"
        );
        assert!((c[1] - 0.15).abs() < 1e-15 && (c[2] - 0.14).abs() < 1e-15);
        assert_eq!(c[6], m.angular_velocity);
    }
    let later: Vec<f64> = run
        .bodies
        .iter()
        .filter(|b| b.1[0] > 0.1)
        .map(|b| b.1[9])
        .collect();
    let torque = later.iter().sum::<f64>() / later.len() as f64;
    assert!(torque < 0.0, "mean torque {torque}");
}

/// The piston wave maker at quick resolution (`scenes/wave-maker.toml`, 20 particles per
/// depth): zero penetrations into the paddle and the tank, `bodies.csv` follows the piston
/// (`x = (S/2) sin ω(t − t₀)`), and the gauge three depths away sees waves of about the height
/// of linear wave maker theory (Biesel: `H = 1.015 S` here). Measured at this resolution: the
/// first complete wave 47 mm against 40.6 mm (+16 %); the bar here is 25 % (the 10 %
/// is for the full resolution, scene header).
#[test]
fn a_piston_makes_waves_of_the_linear_theory_s_height() {
    use sim::validate::waves;
    let run = quick("wave-maker", None);
    assert_eq!(run.summary.status, "ok");
    assert_eq!(run.summary.penetrations, 0);
    let (scene, r) = (&run.scene, &run.scene.reference);
    assert_eq!(run.scene.reference_text["kind"], "piston");
    let m = scene.solids[1].motion.expect("the paddle moves");
    let (t0, omega) = (r["start"], 2.0 * std::f64::consts::PI / r["period"]);
    assert_eq!((m.start_time, m.amplitude.x), (t0, r["stroke"] / 2.0));
    assert!((m.angular_frequency - omega).abs() < 1e-12);
    for (_, c) in &run.bodies {
        let tau = (c[0] - t0).max(0.0);
        let want = 0.5 * r["stroke"] * (omega * tau).sin();
        assert!(
            (c[1] - want).abs() < 1e-12,
            "x at {}: {} vs {want}",
            c[0],
            c[1]
        );
        if c[0] > t0 {
            let v = 0.5 * r["stroke"] * omega * (omega * tau).cos();
            assert!((c[4] - v).abs() < 1e-12, "vx at {}", c[0]);
        }
    }
    // The gauge's elevation record: the top of the wet column, from the still level before
    // the paddle starts.
    let mut times: Vec<f64> = run.probes.iter().map(|p| p.0).collect();
    times.dedup();
    let level: Vec<(f64, f64)> = times
        .iter()
        .filter_map(|&t| {
            let mut col: Vec<(f64, bool)> = run
                .probes
                .iter()
                .filter(|p| p.0 == t && p.1 == "gauge")
                .map(|p| (p.3, p.4.is_some()))
                .collect();
            col.sort_by(|a, b| a.0.total_cmp(&b.0));
            waves::column_top(&col).map(|y| (t, y))
        })
        .collect();
    let still: Vec<f64> = level
        .iter()
        .filter(|p| p.0 >= scene.settle_time && p.0 < t0)
        .map(|p| p.1)
        .collect();
    let still = still.iter().sum::<f64>() / still.len() as f64;
    let eta: Vec<(f64, f64)> = level.iter().map(|&(t, y)| (t, y - still)).collect();
    let (depth, g) = (r["depth"], scene.gravity.norm());
    let k = waves::wave_number(omega, depth, g);
    let want = waves::piston_transfer(k * depth) * r["stroke"];
    let kd = k * depth;
    let cg = 0.5 * omega / k * (1.0 + 2.0 * kd / (2.0 * kd).sinh());
    let front = t0 + r["gauge"] / cg;
    let heights = waves::wave_heights(&eta, front + 0.5 * r["period"], scene.end_time);
    assert!(
        !heights.is_empty(),
        "no complete wave at the gauge: {eta:?}"
    );
    let (t, h) = heights[0];
    assert!(
        (h / want - 1.0).abs() < 0.25,
        "first wave (from t = {t}): H = {h}, linear theory {want}"
    );
}

/// A free body (`scenes/floating-box.toml`, a square of half the water's density released
/// above its equilibrium) at quick resolution: no particle enters it, it neither sinks nor
/// leaves the water, and it turns to the equilibrium of a floating square at this density, a
/// diagonal vertical (45°; metacentric stability, scene header), with its centre on the still
/// level. Measured: mean angle 0.79 rad, centre 4.0 mm above the still level over t ≥ 2 s.
#[test]
fn a_half_density_square_floats_turned_on_its_corner() {
    let run = quick("floating-box", None);
    assert_eq!(run.summary.status, "ok");
    assert_eq!(run.summary.penetrations, 0);
    let r = &run.scene.reference;
    assert_eq!(r["density_ratio"] * run.scene.rest_density, 500.0);
    let body = run.scene.solids[1].body.expect("a free body");
    assert_eq!(body.density, Some(500.0));
    let late: Vec<_> = run
        .bodies
        .iter()
        .filter(|b| b.1[0] >= run.scene.statistics_from)
        .collect();
    assert!(late.len() >= 20);
    let mean = |k: usize| late.iter().map(|b| b.1[k]).sum::<f64>() / late.len() as f64;
    let (y, angle) = (mean(2), mean(3).abs());
    let quarter = std::f64::consts::FRAC_PI_4;
    assert!((angle - quarter).abs() < 0.15, "mean angle {angle} rad");
    assert!(
        (y - r["still_level"]).abs() < 0.1 * r["side"],
        "centre at {y}"
    );
    for b in &run.bodies {
        assert!(
            (b.1[2] - r["still_level"]).abs() < r["side"],
            "at t = {}: {}",
            b.1[0],
            b.1[2]
        );
    }
}
