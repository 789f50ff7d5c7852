//! The frictional contact of the coarser scales (a local law `mu(p)`, `a(p)` from the finer
//! scale) against closed forms, default numerics.

use std::f64::consts::PI;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{LocalLaw, MicroProblem, MicroResult, Numerics, solve};
use rfx::surface::Profile;

fn rubber(branches: Vec<Branch>) -> Material {
    Material {
        name: "test".into(),
        shear_modulus: 1.0e6,
        bulk_modulus: 2.0e9,
        branches,
        wlf: Wlf::default(),
        adhesion: None,
    }
}

fn run(m: &Material, h0: f64, lambda: f64, p0: f64, v: f64, law: LocalLaw) -> MicroResult {
    let problem = MicroProblem {
        profile: Profile::sinusoid(h0, lambda, 256),
        material: m.clone(),
        temperature: 20.0,
        pressure: p0,
        velocity: v,
        shortest_wavelength: lambda,
        numerics: Numerics::default(),
        local_law: Some(Arc::new(law)),
    };
    match solve(&problem, &mut |_| {}, &AtomicBool::new(false)) {
        Ok(r) => r,
        Err(e) => panic!("solver failed: {e}"),
    }
}

/// Viscoelastic sinusoid in full contact under the law `mu(p) = m0 p0 / p`: the tangential
/// traction `mu(p) p = m0 p0` is uniform, so it adds exactly `m0` to the exact hysteresis
/// friction `k^2 h0^2 Im E*(k v) / (4 p0)` (no extra bulk dissipation: a uniform shear relaxes),
/// and the energy check holds with the frictional work `m0`. The area law `a = a0 p / p_ref`
/// is linear, so `(1/L) int a(p(x)) dx = a0 p0 / p_ref` (the mean local pressure is `p0`).
#[test]
fn uniform_traction_law_adds_to_sinusoid_hysteresis() {
    let m = rubber(vec![Branch {
        shear_modulus: 5.0e6,
        relaxation_time: 1.0e-3,
    }]);
    let (h0, lambda) = (2.0e-6, 2.0e-3);
    let k = 2.0 * PI / lambda;
    let v = 0.5 / (k * 1.0e-3);
    let es = m.plane_strain_modulus(k * v, 20.0);
    let p0 = 2.0 * (k * h0 / 2.0) * es.norm();
    let exact = k * k * h0 * h0 * es.im / (4.0 * p0);
    let m0 = 0.05;
    let (a0, p_ref) = (0.3, 2.0 * p0);
    let ps = vec![0.3 * p0, p0, 3.0 * p0];
    let law = LocalLaw::new(
        ps.clone(),
        ps.iter().map(|p| m0 * p0 / p).collect(),
        ps.iter().map(|p| a0 * p / p_ref).collect(),
    )
    .unwrap();
    let r = run(&m, h0, lambda, p0, v, law);
    let hys = r.mu_hys - m0;
    println!(
        "mu_hys = {:.6e} (law part {m0}), hysteresis {hys:.5e}, exact {exact:.5e} ({:+.2e}); \
         mu_energy {:.6e} (friction {:.6e}); fine area {:?} (expected {:.5}); {} steps, {} Newton its, {:.2} s",
        r.mu_hys,
        hys / exact - 1.0,
        r.mu_energy,
        r.mu_energy_friction,
        r.fine_contact_area_ratio,
        a0 * p0 / p_ref,
        r.stats.steps,
        r.stats.newton_iterations,
        r.stats.wall_seconds
    );
    assert!(
        (hys / exact - 1.0).abs() < 0.02,
        "hysteresis part {hys} vs {exact}"
    );
    assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 2e-3);
    assert!((r.mu_energy_friction / m0 - 1.0).abs() < 2e-3);
    let fa = r.fine_contact_area_ratio.unwrap();
    assert!((fa / (a0 * p0 / p_ref) - 1.0).abs() < 2e-3, "{fa}");
    assert!(r.contact_area_ratio > 1.0 - 1e-9);
    // Newton stays fast with the unsymmetric tangent: a few iterations per step
    assert!(r.stats.newton_iterations < 8 * r.stats.steps);
}

/// Elastic sinusoid in partial contact with a constant law `mu = 0.4`: no bulk dissipation,
/// and for a nearly incompressible block the normal and tangential problems decouple, so the
/// normal pressure stays symmetric and `mu = 0.4` for the whole window; all the road's work is
/// frictional (`mu_energy = mu_energy_friction = mu`).
#[test]
fn constant_law_on_elastic_partial_contact() {
    let m = rubber(vec![]);
    let (h0, lambda) = (1.0e-6, 1.0e-3);
    let estar = m.plane_strain_modulus(0.0, 20.0).re;
    let pstar = PI * estar * h0 / lambda;
    let p0 = 0.3 * pstar;
    // a = 0.05 p / p0, exactly linear in p (a power law of exponent 1 extrapolates as one)
    let law = LocalLaw::new(vec![p0, 10.0 * p0], vec![0.4, 0.4], vec![0.05, 0.5]).unwrap();
    let r = run(&m, h0, lambda, p0, 1e-2, law);
    let westergaard = 2.0 / PI * 0.3f64.sqrt().asin();
    println!(
        "mu = {:.6}, mu_energy {:.6} (friction {:.6}), A/A0 {:.5} (Westergaard {westergaard:.5}), fine {:?}; \
         {} steps, {} Newton its, {} cut-backs, {:.2} s",
        r.mu_hys,
        r.mu_energy,
        r.mu_energy_friction,
        r.contact_area_ratio,
        r.fine_contact_area_ratio,
        r.stats.steps,
        r.stats.newton_iterations,
        r.stats.cutbacks,
        r.stats.wall_seconds
    );
    assert!((r.mu_hys / 0.4 - 1.0).abs() < 0.01, "{}", r.mu_hys);
    assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 0.01);
    assert!((r.mu_energy_friction / r.mu_energy - 1.0).abs() < 1e-12);
    assert!((r.contact_area_ratio / westergaard - 1.0).abs() < 0.02);
    // a linear in p: (1/L) int a(p(x)) dx = 0.05 (1/L) int p / p0 dx = 0.05
    let fa = r.fine_contact_area_ratio.unwrap();
    assert!((fa / 0.05 - 1.0).abs() < 0.02, "{fa}");
}
