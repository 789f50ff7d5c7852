//! The random small-strain sinusoid scenes of the steady solver's property test
//! (`tests/solver_steady.rs`), shared with `examples/steady_robustness.rs` (the 10 000-scene
//! benchmark), so that both draw from the same space of scenes.

#![allow(dead_code)]

use std::f64::consts::PI;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{ElasticSolver, MicroProblem, Model, Numerics};
use rfx::surface::Profile;

/// Wavelength of the sinusoid (m).
pub const LAMBDA: f64 = 1.0e-3;

/// A scene of the space: a sinusoid of wavelength [`LAMBDA`] and the given slope `k h0`, an SLS
/// of `G_eq` 1 MPa with `G_g / G_eq = g_ratio`, relaxation time `10^log_tau` s and
/// `K / G_eq = 10^log_k`, at `10^log_v` m/s and `p0 = 10^log_p` times the full-contact pressure
/// of the relaxed modulus, small strain, the steady solver at `epw` surface elements per
/// wavelength. The property test and the benchmark draw only `p0 < 0.05 K`.
pub fn random_space_problem(
    slope: f64,
    log_p: f64,
    log_v: f64,
    g_ratio: f64,
    log_tau: f64,
    log_k: f64,
    epw: usize,
) -> MicroProblem {
    let g_eq = 1.0e6;
    let material = Material {
        name: "random".into(),
        shear_modulus: g_eq,
        bulk_modulus: g_eq * 10f64.powf(log_k),
        branches: vec![Branch {
            shear_modulus: g_eq * (g_ratio - 1.0),
            relaxation_time: 10f64.powf(log_tau),
        }],
        wlf: Wlf::default(),
        adhesion: None,
    };
    let h0 = slope * LAMBDA / (2.0 * PI);
    let ps = PI * material.plane_strain_modulus(0.0, 20.0).re * h0 / LAMBDA;
    MicroProblem {
        profile: Profile::sinusoid(h0, LAMBDA, 128),
        material,
        temperature: 20.0,
        pressure: 10f64.powf(log_p) * ps,
        velocity: 10f64.powf(log_v),
        shortest_wavelength: LAMBDA,
        numerics: Numerics {
            model: Model::SmallStrain,
            small_strain_solver: Some(ElasticSolver::Condensed),
            elements_per_wavelength: Some(epw),
            ..Numerics::default()
        },
        local_law: None,
    }
}
