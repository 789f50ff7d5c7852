//! The micro solver against exact solutions (PHYSICS.md section 7), default numerics.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, MicroResult, Model, Numerics, solve};
use rfx::surface::Profile;

fn rubber(g_eq: f64, k: f64, branches: Vec<Branch>) -> Material {
    Material {
        name: "test".into(),
        shear_modulus: g_eq,
        bulk_modulus: k,
        branches,
        wlf: Wlf::default(),
        adhesion: None,
    }
}

fn run(material: Material, h0: f64, lambda: f64, p0: f64, v: f64, model: Model) -> MicroResult {
    let problem = MicroProblem {
        profile: Profile::sinusoid(h0, lambda, 256),
        material,
        temperature: 20.0,
        pressure: p0,
        velocity: v,
        shortest_wavelength: lambda,
        numerics: Numerics {
            model,
            ..Numerics::default()
        },
    };
    let cancel = AtomicBool::new(false);
    match solve(&problem, &mut |_| {}, &cancel) {
        Ok(r) => r,
        Err(e) => panic!("solver failed: {e}"),
    }
}

/// Westergaard: elastic sinusoid, partial contact, `A/A0 = (2/pi) asin(sqrt(p0/p*))`.
#[test]
fn westergaard_contact_area() {
    let (g, k) = (1.0e6, 2.0e9);
    let m = rubber(g, k, vec![]);
    let estar = m.plane_strain_modulus(0.0, 20.0).re;
    let (h0, lambda) = (1.0e-6, 1.0e-3);
    let pstar = PI * estar * h0 / lambda;
    for ratio in [0.2, 0.6] {
        let r = run(
            m.clone(),
            h0,
            lambda,
            ratio * pstar,
            1e-3,
            Model::SmallStrain,
        );
        let exact = 2.0 / PI * ratio.sqrt().asin();
        let err = r.contact_area_ratio / exact - 1.0;
        println!(
            "p0/p* = {ratio}: A/A0 = {:.5}, exact {exact:.5}, rel. error {err:+.2e}, {} steps, {} Newton its, {:.2} s",
            r.contact_area_ratio, r.stats.steps, r.stats.newton_iterations, r.stats.wall_seconds
        );
        assert!(err.abs() < 0.01);
        assert_eq!(r.mu_hys, 0.0);
        assert_eq!(r.mu_energy, 0.0);
    }
}
