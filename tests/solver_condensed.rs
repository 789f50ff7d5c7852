//! The elastic scene on the condensed contact face (`rfx::solver::condensed`): the face
//! compliance against closed forms, and the contact solution against the full FE system of
//! the same scene.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Material, Wlf};
use rfx::solver::face_compliance::FaceCompliance;
use rfx::solver::mesh::BlockMesh;
use rfx::solver::{ElasticSolver, MicroProblem, MicroResult, Model, Numerics, solve};
use rfx::surface::Profile;

const G: f64 = 0.7e6;
const K: f64 = 0.7e6 * 60.0;

fn estar() -> f64 {
    4.0 * G * (3.0 * K + G) / (3.0 * K + 4.0 * G)
}

/// The uniform mode is a column in uniaxial strain: face displacement `H p / (K + 4G/3)` under
/// the pressure `p = F / h` (exact for Q1/P0: a homogeneous strain is in its space).
#[test]
fn uniform_mode_is_uniaxial_strain() {
    for (nx, grading) in [(16, 1.0), (40, 1.2)] {
        let mesh = BlockMesh::new(3.0e-3, 4.5e-3, nx, grading);
        let c = FaceCompliance::new(&mesh, G, K).expect("valid mesh");
        let exact = 4.5e-3 / (mesh.h() * (K + 4.0 * G / 3.0));
        let err = c.mode(0) / exact - 1.0;
        println!(
            "nx {nx}, grading {grading}: c(0) = {:.6e}, exact {exact:.6e}, rel. error {err:.1e}",
            c.mode(0)
        );
        assert!(err.abs() < 1e-9);
    }
}

/// A mode of wavelength `lambda` much shorter than the block depth sees a half-plane: face
/// displacement `2 p / (E* q)` under the pressure amplitude `p = F / h`, `q = 2 pi / lambda`. The
/// FE error falls with the second order in the element size (bilinear elements).
#[test]
fn short_modes_see_a_half_plane() {
    let length = 8.0e-3;
    let mut errs = Vec::new();
    for per_wavelength in [8, 16, 32] {
        // mode 4: lambda = L / 4, the block 2 L = 8 wavelengths deep (exp(-2 q H) ~ 1e-44)
        let nx = 4 * per_wavelength;
        let mesh = BlockMesh::new(length, 2.0 * length, nx, 1.1);
        let c = FaceCompliance::new(&mesh, G, K).expect("valid mesh");
        let q = 2.0 * PI * 4.0 / length;
        let exact = 2.0 / (estar() * q * mesh.h());
        let err = (c.mode(4) / exact - 1.0).abs();
        println!("{per_wavelength} elements per wavelength: c(4) rel. error {err:.3e}");
        errs.push(err);
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("observed orders {orders:.2?}");
    // leading discrete dispersion of the bilinear element: (q h)^2 / 12 = 3.2e-3 at 32
    assert!(errs[2] < 5e-3);
    assert!(orders.iter().all(|p| *p > 1.8));
}

fn problem(z: Vec<f64>, dx: f64, pressure: f64, elastic: ElasticSolver) -> MicroProblem {
    let profile = Profile {
        dx,
        z,
        x0: 0.0,
        dropouts: 0,
        source: "two harmonics".into(),
    };
    MicroProblem {
        shortest_wavelength: profile.len() / 3.0,
        profile,
        material: Material {
            name: "elastic".into(),
            shear_modulus: G,
            bulk_modulus: K,
            branches: vec![],
            wlf: Wlf::default(),
            adhesion: None,
        },
        temperature: 20.0,
        pressure,
        velocity: 1.0e-2,
        numerics: Numerics {
            model: Model::SmallStrain,
            elements_per_wavelength: Some(24),
            small_strain_solver: Some(elastic),
            ..Numerics::default()
        },
        local_law: None,
    }
}

fn run(p: &MicroProblem) -> MicroResult {
    solve(p, &mut |_| {}, &AtomicBool::new(false)).expect("solves")
}

/// The condensed face and the full FE system of the small-strain model solve the same discrete
/// problem (same mesh, element and boundary conditions; both with the small-slope contact
/// kinematics of the small-strain model): on an asymmetric two-harmonic profile in partial
/// contact (two patches per period), at a gentle and at a steep slope, the nodal pressures, the
/// gaps, `A/A0` and the deformed meshes agree to the solvers' tolerances.
#[test]
fn condensed_face_equals_full_fe() {
    let (n, length) = (72, 3.0e-3);
    let dx = length / n as f64;
    let shape: Vec<f64> = (0..n)
        .map(|i| {
            let x = 2.0 * PI * i as f64 / n as f64;
            x.cos() + 0.35 * (3.0 * x + 0.7).cos()
        })
        .collect();
    for amplitude in [8.0e-6, 9.0e-5] {
        let z: Vec<f64> = shape.iter().map(|s| amplitude * s).collect();
        // a third of the full-contact pressure of the fundamental
        let pressure = PI * estar() * amplitude / length / 3.0;
        let a = run(&problem(z.clone(), dx, pressure, ElasticSolver::Condensed));
        let b = run(&problem(z, dx, pressure, ElasticSolver::Full));
        assert!(a.stats.condensed && !b.stats.condensed);
        let pmax = b.pressure.iter().map(|q| q.1).fold(0.0, f64::max);
        // both list the nodes by x (the full solver by the current x, wrapped into the window):
        // pair them by the nearest node index
        let by_node = |r: &MicroResult| {
            let mut p = vec![0.0; n];
            for (x, v) in &r.pressure {
                p[((x / dx).round() as usize) % n] = *v;
            }
            p
        };
        let dp = by_node(&a)
            .iter()
            .zip(&by_node(&b))
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
            / pmax;
        let da = (a.contact_area_ratio / b.contact_area_ratio - 1.0).abs();
        let du = a
            .mesh
            .nodes
            .iter()
            .zip(&b.mesh.nodes)
            .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
            .fold(0.0, f64::max)
            / amplitude;
        let slope = amplitude * 2.0 * PI / length * 1.6;
        println!(
            "slope {slope:.2e}: A/A0 condensed {:.5}, full {:.5} (rel. diff {da:.2e}); max pressure diff {dp:.2e} of the peak; max node position diff {du:.2e} of the amplitude; iterations {} against {} Newton / {} LU",
            a.contact_area_ratio,
            b.contact_area_ratio,
            a.stats.newton_iterations,
            b.stats.newton_iterations,
            b.stats.factorisations
        );
        assert!(a.contact_area_ratio > 0.2 && a.contact_area_ratio < 0.8);
        let dg = a
            .gap
            .iter()
            .zip(&b.gap)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
            / amplitude;
        assert!(
            dp < 1e-7 && da < 1e-7 && du < 1e-7 && dg < 1e-7,
            "gap diff {dg:e}"
        );
    }
}

/// The compliance operator on odd and even column counts: symmetric positive definite
/// (`a.C b = b.C a`, `a.C a > 0`), the face row of the recovered field is `C F`, and the top
/// row (clamped) is zero.
#[test]
fn face_operator_is_symmetric_and_consistent() {
    for nx in [45, 46] {
        let mesh = BlockMesh::new(2.0e-3, 2.0e-3, nx, 1.2);
        let c = FaceCompliance::new(&mesh, G, K).expect("valid mesh");
        let a: Vec<f64> = (0..nx).map(|i| ((i * 7919) % 13) as f64 - 5.0).collect();
        let b: Vec<f64> = (0..nx).map(|i| ((i * 104_729) % 11) as f64 + 0.5).collect();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
        let (ca, cb) = (c.apply(&a), c.apply(&b));
        let asym = (dot(&a, &cb) - dot(&b, &ca)).abs() / dot(&a, &cb).abs();
        assert!(asym < 1e-12, "nx {nx}: asymmetry {asym:e}");
        assert!(dot(&a, &ca) > 0.0 && dot(&b, &cb) > 0.0);
        let field = c.field(&a);
        let scale = ca.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..nx {
            assert!(
                (field[i][1] - ca[i]).abs() <= 1e-12 * scale,
                "nx {nx}, node {i}"
            );
            assert_eq!(field[mesh.ny * nx + i], [0.0, 0.0]);
        }
    }
}

/// A coarse partial-contact sinusoid (16 nodes, 3 in contact) whose contact iteration reaches
/// round-off gaps within a few iterations of each load step: the iteration stops there (before,
/// a conjugate-gradient step of round-off over round-off zeroed every force at the third load
/// step), and the result is the full FE system's.
#[test]
fn converged_gaps_stop_the_contact_iteration() {
    let run_with = |elastic| {
        let mut p = problem(
            Profile::sinusoid(1.0e-6, 1.0e-3, 1024).z,
            1.0e-3 / 1024.0,
            2.0e3,
            elastic,
        );
        p.material.shear_modulus = 1.0e6;
        p.material.bulk_modulus = 2.0e9;
        p.shortest_wavelength = 1.0e-3;
        p.numerics.elements_per_wavelength = Some(16);
        run(&p)
    };
    let a = run_with(ElasticSolver::Condensed);
    let b = run_with(ElasticSolver::Full);
    println!(
        "A/A0 condensed {:.6}, full {:.6}; {} contact iterations over {} load steps",
        a.contact_area_ratio, b.contact_area_ratio, a.stats.newton_iterations, a.stats.steps
    );
    assert!((a.contact_area_ratio / b.contact_area_ratio - 1.0).abs() < 1e-6);
    assert!(a.timeseries.iter().all(|s| s.area > 0.1 && s.area < 0.35));
}
