//! Mesh convergence and the small-slope agreement of the two constitutive models.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Material, Wlf};
use rfx::solver::{ElasticSolver, MicroProblem, MicroResult, Model, Numerics, solve};
use rfx::surface::Profile;

fn elastic() -> Material {
    Material {
        name: "test".into(),
        shear_modulus: 1.5e6,
        bulk_modulus: 3.0e9,
        branches: vec![],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

fn run(h0: f64, p0: f64, model: Model, elements: Option<usize>) -> MicroResult {
    run_with(h0, p0, model, elements, ElasticSolver::default())
}

fn run_with(
    h0: f64,
    p0: f64,
    model: Model,
    elements: Option<usize>,
    solver: ElasticSolver,
) -> MicroResult {
    let problem = MicroProblem {
        profile: Profile::sinusoid(h0, 1.0e-3, 256),
        material: elastic(),
        temperature: 20.0,
        pressure: p0,
        velocity: 1.0e-3,
        shortest_wavelength: 1.0e-3,
        numerics: Numerics {
            model,
            elements_per_wavelength: elements,
            small_strain_solver: Some(solver),
            ..Numerics::default()
        },
        local_law: None,
    };
    solve(&problem, &mut |_| {}, &AtomicBool::new(false)).expect("solves")
}

fn amplitude(r: &MicroResult, k: f64) -> f64 {
    let n = r.pressure.len() as f64;
    r.pressure
        .iter()
        .map(|(x, p)| p * (k * x).cos())
        .sum::<f64>()
        * 2.0
        / n
}

/// Full-contact pressure amplitude `E* k h0 / 2` under mesh refinement (elements per
/// wavelength 8, 16, 32): observed order of the error, on the condensed face and with the full
/// FE system.
#[test]
fn mesh_convergence_rate() {
    let h0 = 1.0e-6;
    let k = 2.0 * PI / 1.0e-3;
    let estar = elastic().plane_strain_modulus(0.0, 20.0).re;
    let exact = estar * k * h0 / 2.0;
    let p0 = 2.0 * exact;
    for solver in [ElasticSolver::Condensed, ElasticSolver::Full] {
        let errs: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|n| {
                let r = run_with(h0, p0, Model::SmallStrain, Some(*n), solver);
                let e = (amplitude(&r, k) / exact - 1.0).abs();
                println!(
                    "{solver:?}, {n:3} elements/wavelength: {} dofs, pressure amplitude error {e:.3e}",
                    r.stats.dofs
                );
                e
            })
            .collect();
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        println!("{solver:?}: observed orders {orders:.2?}");
        for p in orders {
            assert!(p > 1.7, "{solver:?}: observed order {p}");
        }
    }
}

/// As the slope goes to zero the finite-strain model gives the small-strain contact area and
/// pressure; the difference falls like the slope squared (the friction and area are even in
/// the amplitude).
#[test]
fn finite_strain_tends_to_small_strain() {
    let estar = elastic().plane_strain_modulus(0.0, 20.0).re;
    let mut diffs = Vec::new();
    for h0 in [2.0e-5, 1.0e-5] {
        let pstar = PI * estar * h0 / 1.0e-3;
        // the same mesh for both (the small-strain face solver would otherwise choose its own
        // from numerics.tolerance)
        let a = run(h0, 0.4 * pstar, Model::SmallStrain, Some(64));
        let b = run(h0, 0.4 * pstar, Model::FiniteStrain, Some(64));
        let d = (b.contact_area_ratio / a.contact_area_ratio - 1.0).abs();
        let pa = a.pressure.iter().map(|q| q.1).fold(0.0, f64::max);
        let pb = b.pressure.iter().map(|q| q.1).fold(0.0, f64::max);
        let dp = (pb / pa - 1.0).abs();
        println!(
            "slope {:.3}: A/A0 small {:.5}, finite {:.5}, rel. diff {d:.2e}; peak pressure rel. diff {dp:.2e}",
            2.0 * PI * h0 / 1.0e-3,
            a.contact_area_ratio,
            b.contact_area_ratio
        );
        diffs.push(dp);
        assert!(d < 0.01);
    }
    let order = (diffs[0] / diffs[1]).log2();
    println!("peak-pressure difference falls with order {order:.2} in the slope");
    assert!(diffs[1] < 0.01 && order > 1.5);
}
