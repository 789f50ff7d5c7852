//! Scratch diagnostics of one SLS sinusoid case: `probe_case slope p_ratio v g_ratio tau K/G
//! small|full|finite epw spw` (`small`: small strain, the steady solver, no time step; `full`:
//! small strain on the full FE system, time-stepped; `finite`: finite strain, time-stepped).
use rfx::solver::ElasticSolver;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| match s.as_str() {
            "small" => 0.0,
            "finite" => 1.0,
            "full" => 2.0,
            _ => s.parse().unwrap_or(f64::NAN),
        })
        .collect();
    if a.len() < 9 {
        eprintln!("usage: probe_case slope p_ratio v g_ratio tau K/G small|full|finite epw spw");
        return;
    }
    let g = 1.0e6;
    let m = Material {
        name: "case".into(),
        shear_modulus: g,
        bulk_modulus: g * a[5],
        branches: vec![Branch {
            shear_modulus: g * (a[3] - 1.0),
            relaxation_time: a[4],
        }],
        wlf: Wlf::default(),
        adhesion: None,
    };
    let lambda = 1.0e-3;
    let h0 = a[0] * lambda / (2.0 * PI);
    let ps = PI * m.plane_strain_modulus(0.0, 20.0).re * h0 / lambda;
    let p = MicroProblem {
        profile: Profile::sinusoid(h0, lambda, 128),
        material: m,
        temperature: 20.0,
        pressure: a[1] * ps,
        velocity: a[2],
        shortest_wavelength: lambda,
        local_law: None,
        numerics: Numerics {
            model: if (a[6] - 1.0).abs() < 0.5 {
                Model::FiniteStrain
            } else {
                Model::SmallStrain
            },
            small_strain_solver: (a[6] > 1.5).then_some(ElasticSolver::Full),
            elements_per_wavelength: Some(a[7] as usize),
            steps_per_wavelength: Some(a[8] as usize),
            ..Numerics::default()
        },
    };
    match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
        Ok(r) => println!(
            "mu_hys {:.15e} mu_energy {:.15e} A {:.15e} perr {:.6e} periods {} restarts {} steps {} newton {} cutbacks {} lu {} {:.2} s",
            r.mu_hys,
            r.mu_energy,
            r.contact_area_ratio,
            r.periodic_error,
            r.period_mu.len(),
            r.stats.wave_restarts,
            r.stats.steps,
            r.stats.newton_iterations,
            r.stats.cutbacks,
            r.stats.factorisations,
            r.stats.wall_seconds
        ),
        Err(e) => println!("failed: {e}"),
    }
}
