//! The micro solver against exact solutions (PHYSICS.md section 7), default numerics.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{ElasticSolver, MicroProblem, MicroResult, Model, Numerics, solve};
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

/// One sinusoid run with the default numerics, the model `model` and the small-strain solver
/// `elastic` (the condensed face, quasi-static or steady sliding, or the full FE system,
/// time-stepped).
fn run_with(
    material: Material,
    h0: f64,
    lambda: f64,
    p0: f64,
    v: f64,
    model: Model,
    elastic: ElasticSolver,
) -> MicroResult {
    let problem = MicroProblem {
        profile: Profile::sinusoid(h0, lambda, 256),
        material,
        temperature: 20.0,
        pressure: p0,
        velocity: v,
        shortest_wavelength: lambda,
        numerics: Numerics {
            model,
            small_strain_solver: Some(elastic),
            ..Numerics::default()
        },
        local_law: None,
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
    for (ratio, elastic) in [0.2, 0.6]
        .into_iter()
        .flat_map(|r| [(r, ElasticSolver::Condensed), (r, ElasticSolver::Full)])
    {
        let r = run_with(
            m.clone(),
            h0,
            lambda,
            ratio * pstar,
            1e-3,
            Model::SmallStrain,
            elastic,
        );
        assert_eq!(r.stats.condensed, elastic == ElasticSolver::Condensed);
        let exact = 2.0 / PI * ratio.sqrt().asin();
        let err = r.contact_area_ratio / exact - 1.0;
        println!(
            "{elastic:?}, p0/p* = {ratio}: A/A0 = {:.5}, exact {exact:.5}, rel. error {err:+.2e}, {} steps, {} Newton its, {:.2} s",
            r.contact_area_ratio, r.stats.steps, r.stats.newton_iterations, r.stats.wall_seconds
        );
        assert!(err.abs() < 0.01);
        assert_eq!(r.mu_hys, 0.0);
        assert_eq!(r.mu_energy, 0.0);
    }
}

/// Fourier cosine amplitude of the nodal pressure at wavenumber `k`.
fn pressure_amplitude(r: &MicroResult, k: f64) -> f64 {
    let n = r.pressure.len() as f64;
    r.pressure
        .iter()
        .map(|(x, p)| p * (k * x).cos())
        .sum::<f64>()
        * 2.0
        / n
}

/// Locking check: full-contact elastic sinusoid, pressure `p0 + (E* k h0 / 2) cos(k x)`, for
/// `K/G` from 10 to 1e5 (a locking element would be far too stiff at large `K/G`).
#[test]
fn full_contact_pressure_no_locking() {
    let g = 1.0e6;
    let (h0, lambda) = (1.0e-6, 1.0e-3);
    let k = 2.0 * PI / lambda;
    for (kg, elastic) in [10.0, 1.0e3, 1.0e5]
        .into_iter()
        .flat_map(|r| [(r, ElasticSolver::Condensed), (r, ElasticSolver::Full)])
    {
        let m = rubber(g, kg * g, vec![]);
        let estar = m.plane_strain_modulus(0.0, 20.0).re;
        let p0 = 2.0 * (k * h0 / 2.0) * estar;
        let r = run_with(m, h0, lambda, p0, 1e-3, Model::SmallStrain, elastic);
        let amp = pressure_amplitude(&r, k);
        let exact = estar * k * h0 / 2.0;
        let err = amp / exact - 1.0;
        println!(
            "{elastic:?}, K/G = {kg:e}: pressure amplitude {amp:.5e} Pa, exact {exact:.5e}, rel. error {err:+.2e}, A/A0 = {}",
            r.contact_area_ratio
        );
        assert_eq!(r.contact_area_ratio, 1.0);
        assert!(err.abs() < 0.01);
    }
}

fn sls() -> Material {
    rubber(
        0.8e6,
        2.0e9,
        vec![Branch {
            shear_modulus: 7.2e6,
            relaxation_time: 2.0e-3,
        }],
    )
}

/// Full-contact viscoelastic sliding over a sinusoid (standard linear solid, loss peak near
/// `k v tau = 1`): `mu = k^2 h0^2 Im E*(k v) / (4 p0)` over three decades of velocity, and
/// `mu_energy = mu_hys`, by the steady solver (the default of a small-strain scene) and by time
/// stepping the full FE system.
///
/// The closed form is the linear half-space theory, which drops the horizontal component of the
/// mean pressure on the sloped flanks (a shear traction `p0 z'` on the surface); its share of
/// the FE friction is of order `p0 / |E*|`. So each velocity is run at `p0 = 1.5 (k h0 / 2)
/// |E*(k v)|`, safely in full contact and with `p0 / |E*| = 0.005`.
#[test]
fn full_contact_viscoelastic_friction() {
    let m = sls();
    let (h0, lambda) = (1.0e-6, 1.0e-3);
    let k = 2.0 * PI / lambda;
    let tau = m.branches[0].relaxation_time;
    for (kvt, solver) in [0.01, 1.0, 10.0]
        .into_iter()
        .flat_map(|x| [(x, ElasticSolver::Condensed), (x, ElasticSolver::Full)])
    {
        let v = kvt / (k * tau);
        let es = m.plane_strain_modulus(k * v, 20.0);
        let p0 = 1.5 * (k * h0 / 2.0) * es.norm();
        let exact = k * k * h0 * h0 * es.im / (4.0 * p0);
        let r = run_with(m.clone(), h0, lambda, p0, v, Model::SmallStrain, solver);
        assert_eq!(r.stats.steady_state, solver == ElasticSolver::Condensed);
        let err = r.mu_hys / exact - 1.0;
        let err_e = r.mu_energy / r.mu_hys - 1.0;
        println!(
            "{solver:?}, k v tau = {kvt}: mu_hys = {:.5e}, exact {exact:.5e}, rel. error {err:+.2e}; mu_energy/mu_hys - 1 = {err_e:+.2e}; {} periods, {} steps, {} Newton its, {} LU, assembly {:.2} s, LU {:.2} s, total {:.2} s",
            r.mu_hys,
            r.period_mu.len(),
            r.stats.steps,
            r.stats.newton_iterations,
            r.stats.factorisations,
            r.stats.assembly_seconds,
            r.stats.linear_seconds,
            r.stats.wall_seconds
        );
        assert!((r.contact_area_ratio - 1.0).abs() < 1e-12);
        assert!(err.abs() < 0.01);
        assert!(err_e.abs() < 0.01);
    }
}
