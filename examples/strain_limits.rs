//! Where the small-strain model stops being the finite-strain one: `cargo run --release
//! --no-default-features --example strain_limits`. A standard linear solid (`G_eq` 1 MPa, one
//! branch 9 MPa, `tau` 1 ms, `K` 2 GPa) slides at `k v tau = 0.63` over a sinusoid of 1 mm; for
//! each slope `k h0` and load `p0 / p*` the small-strain steady state and the finite-strain
//! time-stepped run (32 elements and `SPW` = 64 steps per wavelength, `-- SPW` to change) are compared against the finite-strain run at a slope of 0.02 scaled linearly. Prints
//! the window's rms slope, the spread of the local pressures `p_98 - p_2` over `|G*|` at the
//! window's shortest wavelength (the measures of `rfx::solver::limits`), and the relative differences of `mu_hys`
//! and `A/A0`: the table behind `limits::RMS_SLOPE_LIMIT` and `limits::LOCAL_STRAIN_LIMIT`.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;

fn main() {
    let g = 1.0e6;
    let m = Material {
        name: "sls".into(),
        shear_modulus: g,
        bulk_modulus: 2.0e9,
        branches: vec![Branch {
            shear_modulus: 9.0 * g,
            relaxation_time: 1.0e-3,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    };
    let lambda = 1.0e-3;
    let v = 0.1;
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let spw = args.first().copied().unwrap_or(64.0) as usize;
    // The finite-strain run at a slope of 0.02 scaled linearly (`mu ~ k h0` at `p0 / p*` fixed,
    // `A/A0` unchanged) is the small-strain answer with the finite-strain run's own mesh and
    // time-step error, so the difference below is the model's alone.
    let reference = 0.02;
    let run = |model: Model, slope: f64, ratio: f64| {
        let h0 = slope * lambda / (2.0 * PI);
        let ps = PI * m.plane_strain_modulus(0.0, 20.0).re * h0 / lambda;
        let p = MicroProblem {
            profile: Profile::sinusoid(h0, lambda, 512),
            material: m.clone(),
            temperature: 20.0,
            pressure: ratio * ps,
            velocity: v,
            shortest_wavelength: lambda,
            local_law: None,
            numerics: Numerics {
                model,
                elements_per_wavelength: Some(32),
                steps_per_wavelength: Some(spw),
                ..Numerics::default()
            },
        };
        solve(&p, &mut |_| {}, &AtomicBool::new(false)).expect("solves")
    };
    let gstar = m.complex_shear_modulus(2.0 * PI * v / lambda, 20.0).norm();
    println!(
        "| slope k h0 | rms slope | p0 / p* | (p_98 - p_2) / abs G* | mu_hys small (steady) | mu_hys finite | finite - linear | A/A0 finite | finite - linear |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for ratio in [0.3, 1.0] {
        let r = run(Model::FiniteStrain, reference, ratio);
        for slope in [0.1, 0.2, 0.3, 0.45, 0.6, 0.9] {
            let (s, f) = (
                run(Model::SmallStrain, slope, ratio),
                run(Model::FiniteStrain, slope, ratio),
            );
            let mu_lin = r.mu_hys * slope / reference;
            println!(
                "| {slope} | {:.3} | {ratio} | {:.3} | {:.4e} | {:.4e} | {:+.2} % | {:.4} | {:+.2} % |",
                slope / 2f64.sqrt(),
                rfx::solver::limits::pressure_spread(&s) / gstar,
                s.mu_hys,
                f.mu_hys,
                100.0 * (f.mu_hys / mu_lin - 1.0),
                f.contact_area_ratio,
                100.0 * (f.contact_area_ratio / r.contact_area_ratio - 1.0),
            );
        }
    }
}
