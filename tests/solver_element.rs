//! Material point, element and Newton checks of the micro solver.

use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MaterialPoint, MicroProblem, Model, Numerics, element_force_tangent, solve};
use rfx::surface::Profile;

fn prony() -> Material {
    Material {
        name: "test".into(),
        shear_modulus: 1.0e6,
        bulk_modulus: 1.0e11,
        branches: vec![
            Branch {
                shear_modulus: 4.0e6,
                relaxation_time: 1.0e-3,
            },
            Branch {
                shear_modulus: 2.0e6,
                relaxation_time: 3.0e-2,
            },
        ],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

/// Simple-shear relaxation: strain ramped linearly to `g0` over `tr`, then held. Exact:
/// `sigma_xy(t) = g0/tr int_0^tr G(t - s) ds`, `G(t) = G_eq + sum G_i exp(-t/tau_i)`, which the
/// exponential recursion reproduces exactly (strain piecewise linear in time).
#[test]
fn simple_shear_relaxation_matches_prony() {
    let m = prony();
    let (g0, tr) = (1.0e-4, 2.0e-4);
    let exact = |t: f64| {
        let mut s = m.shear_modulus * g0 * t.min(tr) / tr;
        for b in &m.branches {
            let tau = b.relaxation_time;
            s += b.shear_modulus * g0 / tr
                * tau
                * ((-(t - t.min(tr)) / tau).exp() - (-t / tau).exp());
        }
        s
    };
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        let mut p = MaterialPoint::new(&m, model);
        let n_ramp = 4;
        let mut worst = 0.0f64;
        for k in 1..=n_ramp {
            p.step(
                [[0.0, g0 * k as f64 / n_ramp as f64], [0.0, 0.0]],
                tr / n_ramp as f64,
            );
        }
        let mut dt = 1.0e-5;
        while p.time() < 0.2 {
            let s = p.step([[0.0, g0], [0.0, 0.0]], dt);
            let e = exact(p.time());
            worst = worst.max((s[2] / e - 1.0).abs());
            dt *= 1.3;
        }
        println!("{model:?}: worst relative error of sigma_xy(t) over 0.2 s: {worst:.2e}");
        let tol = if model == Model::SmallStrain {
            1e-10
        } else {
            1e-4
        };
        assert!(worst < tol);
    }
}

/// Uniaxial-strain relaxation (confined compression, plane strain: `eps_xx = e0` ramped linearly
/// over `tr`, then held; `eps_yy = eps_zz = 0`). With `R(t) = e0/tr int_0^tr G(t - s) ds` the
/// relaxing shear response, the deviator `(2/3, -1/3, -1/3) e0` gives
/// `sigma_xx = K e0 + 4/3 R(t)`, `sigma_yy = K e0 - 2/3 R(t)`: the stress difference
/// `sigma_xx - sigma_yy = 2 R(t)` is the Prony series itself, the mean stress stays `K e0 + R/3`.
#[test]
fn uniaxial_strain_relaxation_matches_prony() {
    let m = prony();
    let (e0, tr) = (1.0e-4, 2.0e-4);
    let relax = |t: f64| {
        let mut s = m.shear_modulus * e0 * t.min(tr) / tr;
        for b in &m.branches {
            let tau = b.relaxation_time;
            s += b.shear_modulus * e0 / tr
                * tau
                * ((-(t - t.min(tr)) / tau).exp() - (-t / tau).exp());
        }
        s
    };
    let k = m.bulk_modulus;
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        let mut p = MaterialPoint::new(&m, model);
        let n_ramp = 4;
        for i in 1..=n_ramp {
            p.step(
                [[e0 * i as f64 / n_ramp as f64, 0.0], [0.0, 0.0]],
                tr / n_ramp as f64,
            );
        }
        let (mut worst_dev, mut worst_mean) = (0.0f64, 0.0f64);
        let mut dt = 1.0e-5;
        let mut first_last = Vec::new();
        while p.time() < 0.2 {
            let s = p.step([[e0, 0.0], [0.0, 0.0]], dt);
            let r = relax(p.time());
            worst_dev = worst_dev.max(((s[0] - s[1]) / (2.0 * r) - 1.0).abs());
            let mean = 0.5 * (s[0] + s[1]);
            worst_mean = worst_mean.max((mean / (k * e0 + r / 3.0) - 1.0).abs());
            first_last.push(s[0] - s[1]);
            dt *= 1.3;
        }
        let relaxed = first_last[first_last.len() - 1] / first_last[0];
        println!(
            "{model:?}: worst relative error over 0.2 s of sigma_xx - sigma_yy {worst_dev:.2e}, of the mean stress {worst_mean:.2e}; the difference relaxed to {relaxed:.3} of its first value"
        );
        // the finite-strain model differs at O(e0) (geometric terms; its volumetric part is
        // K (J - 1), J = 1 + e0)
        let tol = if model == Model::SmallStrain {
            1e-10
        } else {
            10.0 * e0
        };
        assert!(worst_dev < tol && worst_mean < tol);
        assert!(relaxed < 0.9, "the series must relax over the window");
    }
}

/// The dual-number tangent equals central finite differences of the internal force.
#[test]
fn element_tangent_matches_finite_differences() {
    let m = prony();
    let x = [
        [0.0, 0.0],
        [1.1e-3, 0.1e-3],
        [1.0e-3, 0.9e-3],
        [-0.1e-3, 1.2e-3],
    ];
    let u = [1e-5, -2e-5, 3e-5, 1e-5, -4e-5, 2e-5, 2e-5, -1e-5];
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        let (_, k) = element_force_tangent(&x, &u, &m, model, 1e-3).expect("valid element");
        let mut worst = 0.0f64;
        let scale = k.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
        for b in 0..8 {
            let h = 1e-9;
            let (mut up, mut um) = (u, u);
            up[b] += h;
            um[b] -= h;
            let fp = element_force_tangent(&x, &up, &m, model, 1e-3)
                .expect("valid")
                .0;
            let fm = element_force_tangent(&x, &um, &m, model, 1e-3)
                .expect("valid")
                .0;
            for a in 0..8 {
                worst = worst.max(((fp[a] - fm[a]) / (2.0 * h) - k[a][b]).abs() / scale);
            }
        }
        println!("{model:?}: max |K - K_fd| / max |K| = {worst:.2e}");
        assert!(worst < 1e-6);
    }
}

/// Patch test at K/G = 1e5 on a distorted 2x2 patch: with a linear displacement field imposed
/// on the 8 boundary nodes, the interior node is free and must land on the linear field, and
/// the element forces must balance (constant stress).
#[test]
fn patch_test_distorted_mesh_nearly_incompressible() {
    let mut m = prony();
    m.branches.clear();
    m.bulk_modulus = 1.0e5 * m.shear_modulus;
    let l = 1.0e-3;
    let mut nodes = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            nodes.push([i as f64 * l / 2.0, j as f64 * l / 2.0]);
        }
    }
    nodes[4] = [0.62 * l, 0.41 * l]; // distorted interior node
    let quads = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]];
    // linear field with a volume change much smaller than the deviatoric strain
    let field = |p: [f64; 2]| [1e-4 * p[0] + 3e-4 * p[1], 2e-4 * p[0] - 0.99e-4 * p[1]];
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        let mut u: Vec<[f64; 2]> = nodes.iter().map(|p| field(*p)).collect();
        let exact = u[4];
        u[4] = [0.0, 0.0];
        for _ in 0..10 {
            let mut r = [0.0; 2];
            let mut kk = [[0.0; 2]; 2];
            for q in &quads {
                let x = [nodes[q[0]], nodes[q[1]], nodes[q[2]], nodes[q[3]]];
                let mut ue = [0.0; 8];
                for (a, n) in q.iter().enumerate() {
                    ue[2 * a] = u[*n][0];
                    ue[2 * a + 1] = u[*n][1];
                }
                let (f, k) =
                    element_force_tangent(&x, &ue, &m, model, f64::INFINITY).expect("valid");
                let a = q.iter().position(|n| *n == 4).expect("interior");
                for i in 0..2 {
                    r[i] += f[2 * a + i];
                    for j in 0..2 {
                        kk[i][j] += k[2 * a + i][2 * a + j];
                    }
                }
            }
            let det = kk[0][0] * kk[1][1] - kk[0][1] * kk[1][0];
            u[4][0] -= (kk[1][1] * r[0] - kk[0][1] * r[1]) / det;
            u[4][1] -= (-kk[1][0] * r[0] + kk[0][0] * r[1]) / det;
        }
        let err = ((u[4][0] - exact[0]).powi(2) + (u[4][1] - exact[1]).powi(2)).sqrt()
            / (exact[0].powi(2) + exact[1].powi(2)).sqrt();
        println!("{model:?}: interior node error {err:.2e} (relative)");
        let tol = if model == Model::SmallStrain {
            1e-8
        } else {
            1e-3
        };
        assert!(err < tol);
    }
}

/// Newton converges quadratically with the exact tangent: finite strain, partial contact on a
/// steep sinusoid (slope 0.3), every iteration refactorised.
#[test]
fn newton_is_quadratic_finite_strain() {
    let mut m = prony();
    m.bulk_modulus = 2.0e9;
    let problem = MicroProblem {
        profile: Profile::sinusoid(5.0e-5, 1.0e-3, 128),
        material: m,
        temperature: 20.0,
        pressure: 1.0e5,
        velocity: 1.0e-2,
        shortest_wavelength: 1.0e-3,
        numerics: Numerics {
            model: Model::FiniteStrain,
            jacobian_reuse: Some(false),
            elements_per_wavelength: Some(16),
            sliding_periods: Some(1),
            hold_time: Some(0.0),
            ..Numerics::default()
        },
        local_law: None,
    };
    let r = solve(&problem, &mut |_| {}, &AtomicBool::new(false)).expect("solves");
    let mut checked = 0;
    for (step, tr) in r.stats.compression_residuals.iter().enumerate() {
        println!(
            "ramp step {}: relative residuals {:?}",
            step + 1,
            tr.iter().map(|v| format!("{v:.1e}")).collect::<Vec<_>>()
        );
        // once in the asymptotic range (residual below 1e-2 and the active set settled),
        // e_(k+1) <= C e_k^2, or e_(k+1) at the round-off floor of the residual
        // (`8 eps (K + E_ref) (h + L s_max) / (p0 h)` = 2.1e-10 here), where no rate shows
        const FLOOR: f64 = 2.1e-10;
        for w in tr.windows(2) {
            if w[0] < 1e-2 && w[0] > 1e-7 {
                assert!(
                    w[1] < 100.0 * w[0] * w[0] || w[1] < FLOOR,
                    "not quadratic: {:?}",
                    tr
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
}
