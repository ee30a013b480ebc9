//! A small 2D divergence-free SPH simulator whose walls are exact triangle integrals.
//!
//! Scenes are TOML files ([`scene`]); the solver is DFSPH (Bender & Koschier 2015) with the
//! boundary density `ρ₀ Σ_T M0(T)` and boundary pressure `−ρ₀ Σ_T (p_b/ρ₀² + pᵢ/ρᵢ²) G0(T)` of the
//! paper's §VI, evaluated exactly by [`integrals`] ([`solver`]). [`run`] drives a scene and writes
//! VTK files, PNG frames, a GIF preview, `diagnostics.csv` and `summary.json`.
//!
//! # Example
//! ```no_run
//! use sim::scene::{self, Overrides};
//! let scene = scene::load("dam-break", &Overrides { quick: true, ..Default::default() })?;
//! let summary = sim::run::run(&scene, &sim::run::RunOptions::new("out/dam-break"))?;
//! println!("{} particle-steps/s", summary.particle_steps_per_s);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod analytic_flows;
pub mod boundary;
pub mod csv;
pub mod geometry;
pub mod grid;
pub mod martin_moyce;
pub mod output;
pub mod periodic;
pub mod probes;
pub mod render;
pub mod run;
pub mod scene;
pub mod solver;
pub mod validate;
