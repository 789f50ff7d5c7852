//! The steady sliding solver (`solver::steady`) of small-strain scenes: the limit of the
//! transient FE solver, its mesh convergence on a rough window, the energy balance, and the
//! local friction law of a coarser scale.

mod common;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rfx::material::Material;
use rfx::multiscale::Chain;
use rfx::scene::Scene;
use rfx::solver::{ElasticSolver, LocalLaw, MicroProblem, MicroResult, Model, Numerics, solve};
use rfx::surface::Profile;

use common::steady_space::random_space_problem;

fn elastic(g: f64) -> Material {
    Material {
        branches: Vec::new(),
        shear_modulus: g,
        ..common::sls()
    }
}

fn run(problem: &MicroProblem) -> MicroResult {
    match solve(problem, &mut |_| {}, &AtomicBool::new(false)) {
        Ok(r) => r,
        Err(e) => panic!("solver failed: {e}"),
    }
}

/// A small-slope sinusoid (`k h0 = 0.0628`) of wavelength 1 mm at `p_ratio` times Westergaard's
/// full-contact pressure `p*` of the relaxed rubber.
fn sinusoid_problem(material: Material, p_ratio: f64, v: f64, numerics: Numerics) -> MicroProblem {
    sloped_sinusoid_problem(0.0628, material, p_ratio, v, numerics)
}

/// [`sinusoid_problem`] with the slope amplitude `k h0 = slope`.
fn sloped_sinusoid_problem(
    slope: f64,
    material: Material,
    p_ratio: f64,
    v: f64,
    numerics: Numerics,
) -> MicroProblem {
    let lambda = 1.0e-3;
    let h0 = slope * lambda / (2.0 * PI);
    let ps = PI * material.plane_strain_modulus(0.0, 20.0).re * h0 / lambda;
    MicroProblem {
        profile: Profile::sinusoid(h0, lambda, 128),
        material,
        temperature: 20.0,
        pressure: p_ratio * ps,
        velocity: v,
        shortest_wavelength: lambda,
        numerics,
        local_law: None,
    }
}

fn small(solver: ElasticSolver, epw: usize, spw: Option<usize>) -> Numerics {
    Numerics {
        model: Model::SmallStrain,
        small_strain_solver: Some(solver),
        elements_per_wavelength: Some(epw),
        steps_per_wavelength: spw,
        ..Numerics::default()
    }
}

/// In partial contact the transient solver's time-step error of `mu_hys` falls towards the
/// steady state as its step falls (same mesh), and its `A/A0` and `mu_energy` agree with it.
#[test]
fn steady_state_is_the_limit_of_time_stepping() {
    let m = common::sls();
    // k v tau = 1 near the loss peak, p0 = 0.4 p*: partial contact
    let v = 1.0e-3 / (2.0 * PI * 1.0e-3);
    let epw = 32;
    let steady = run(&sinusoid_problem(
        m.clone(),
        0.4,
        v,
        small(ElasticSolver::Condensed, epw, None),
    ));
    assert!(steady.stats.steady_state);
    assert!(steady.contact_area_ratio > 0.05 && steady.contact_area_ratio < 0.5);
    println!(
        "steady: mu_hys {:.5e} mu_energy {:.5e} A/A0 {:.4} in {:.3} s",
        steady.mu_hys, steady.mu_energy, steady.contact_area_ratio, steady.stats.wall_seconds
    );
    let mut last = f64::INFINITY;
    let mut last_e_a = (0.0, 0.0);
    for spw in [16, 64] {
        let t = run(&sinusoid_problem(
            m.clone(),
            0.4,
            v,
            small(ElasticSolver::Full, epw, Some(spw)),
        ));
        assert!(!t.stats.steady_state);
        let err = t.mu_hys / steady.mu_hys - 1.0;
        let err_e = t.mu_energy / steady.mu_energy - 1.0;
        let err_a = t.contact_area_ratio / steady.contact_area_ratio - 1.0;
        println!(
            "transient {spw} steps/wavelength: mu_hys {:.5e} ({err:+.2e}), mu_energy {:.5e} ({err_e:+.2e}), A/A0 {:.4} ({err_a:+.2e}), {:.2} s",
            t.mu_hys, t.mu_energy, t.contact_area_ratio, t.stats.wall_seconds
        );
        assert!(err.abs() < last, "the time-step error must fall");
        last = err.abs();
        assert!(err_e.abs() < 0.03);
        assert!(err_a.abs() < 0.05);
        last_e_a = (err_e, err_a);
    }
    // measured: -0.71 %, +0.16 %, +0.07 % at 64 steps per wavelength
    assert!(last < 0.015);
    assert!(last_e_a.0.abs() < 0.005 && last_e_a.1.abs() < 0.005);
}

/// On a rough window (the micro band of the default scene's fine asphalt, rms slope 0.39) the
/// steady `mu_hys`, `mu_energy` and `A/A0` converge with the mesh, and `mu_energy` meets
/// `mu_hys` (the energy balance of the steady state).
#[test]
fn rough_window_mesh_convergence() {
    let scene = Scene::load(Path::new("assets/scenes/default.toml")).unwrap();
    let chain = Chain::new(&scene).unwrap();
    let w = &chain.windows[1];
    let mut rows = Vec::new();
    for epw in [16, 32, 64, 128] {
        let r = run(&MicroProblem {
            profile: w.profile.clone(),
            material: scene.material.clone(),
            temperature: 20.0,
            pressure: 2.0e5,
            velocity: 1.0e-2,
            shortest_wavelength: w.shortest_wavelength,
            numerics: small(ElasticSolver::Condensed, epw, None),
            local_law: None,
        });
        println!(
            "{epw} elements/wavelength: mu_hys {:.5e} mu_energy {:.5e} (gap {:+.2e}) A/A0 {:.4} in {:.3} s",
            r.mu_hys,
            r.mu_energy,
            r.mu_energy / r.mu_hys - 1.0,
            r.contact_area_ratio,
            r.stats.wall_seconds
        );
        rows.push(r);
    }
    let mu: Vec<f64> = rows.iter().map(|r| r.mu_hys).collect();
    let d: Vec<f64> = mu.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    for k in 1..d.len() {
        assert!(d[k] < 0.75 * d[k - 1], "mu_hys changes must shrink: {d:?}");
    }
    // at the default 64 elements per wavelength within 1 % of the finest
    assert!((mu[2] / mu[3] - 1.0).abs() < 0.01);
    let a: Vec<f64> = rows.iter().map(|r| r.contact_area_ratio).collect();
    assert!((a[2] / a[3] - 1.0).abs() < 0.02);
    for r in &rows[2..] {
        assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 0.01);
    }
    // the energy gap is the mesh's (the time-domain check is independent of the road's work):
    // it falls with the mesh (measured +4.3e-3, +1.0e-3, +2.7e-4, +8.8e-5, order 2)
    let gaps: Vec<f64> = rows
        .iter()
        .map(|r| (r.mu_energy / r.mu_hys - 1.0).abs())
        .collect();
    for k in 1..gaps.len() {
        assert!(
            gaps[k] < 0.5 * gaps[k - 1],
            "the energy gap must fall with the mesh: {gaps:?}"
        );
    }
    assert!(gaps[2] < 1e-3, "energy gap at 64 elements: {gaps:?}");
}

/// An elastic block under a local law `mu(p) = 0.3`, `a(p) = 0.5` slides with exactly the law's
/// friction (no bulk dissipation), and the fine contact area is half the resolved one.
#[test]
fn local_law_on_an_elastic_block() {
    let law = LocalLaw::new(vec![1.0e4, 1.0e7], vec![0.3, 0.3], vec![0.5, 0.5]).unwrap();
    let phi = rfx::solver::slip_factor(1.0, law.slip_regularisation, law.slip_regularisation).0;
    let mut p = sinusoid_problem(
        elastic(1.0e6),
        0.4,
        0.1,
        small(ElasticSolver::Condensed, 64, None),
    );
    p.local_law = Some(Arc::new(law));
    let r = run(&p);
    assert!(r.stats.steady_state);
    println!(
        "mu_hys {:.6e} mu_energy {:.6e} (friction {:.6e}) A/A0 {:.4} fine {:?}",
        r.mu_hys,
        r.mu_energy,
        r.mu_energy_friction,
        r.contact_area_ratio,
        r.fine_contact_area_ratio
    );
    assert!((r.mu_hys / (0.3 * phi) - 1.0).abs() < 1e-4);
    // the law's work at the slip velocity v (1 + du_x/dx) is the road's work: the elastic
    // bulk stores and returns the rest over a period
    assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 1e-9);
    assert!((r.mu_energy_friction / r.mu_energy - 1.0).abs() < 1e-12);
    let fine = r.fine_contact_area_ratio.unwrap();
    assert!((fine / (0.5 * r.contact_area_ratio) - 1.0).abs() < 1e-9);
}

/// A pressure-dependent local law: friction 0.4 at 1 kPa to 0.05 at 10 MPa, area 0.05 to 0.9.
fn pressure_law() -> Arc<LocalLaw> {
    Arc::new(
        LocalLaw::new(
            vec![1.0e3, 1.0e5, 1.0e7],
            vec![0.4, 0.2, 0.05],
            vec![0.05, 0.2, 0.9],
        )
        .unwrap(),
    )
}

/// A viscoelastic block with a pressure-dependent local law: steady and transient (fine time
/// step) agree, the law's share of the friction included.
#[test]
fn local_law_on_a_viscoelastic_block_matches_time_stepping() {
    let law = pressure_law();
    let v = 1.0e-3 / (2.0 * PI * 1.0e-3);
    let mut results = Vec::new();
    for (solver, spw) in [
        (ElasticSolver::Condensed, None),
        (ElasticSolver::Full, Some(64)),
    ] {
        let mut p = sinusoid_problem(common::sls(), 0.4, v, small(solver, 32, spw));
        p.local_law = Some(law.clone());
        let r = run(&p);
        println!(
            "{solver:?}: mu_hys {:.5e} mu_energy {:.5e} (friction {:.5e}) A/A0 {:.4} fine {:.4} in {:.2} s",
            r.mu_hys,
            r.mu_energy,
            r.mu_energy_friction,
            r.contact_area_ratio,
            r.fine_contact_area_ratio.unwrap(),
            r.stats.wall_seconds
        );
        results.push(r);
    }
    let (s, t) = (&results[0], &results[1]);
    assert!(s.mu_energy_friction > 0.3 * s.mu_hys, "the law must matter");
    assert!((t.mu_hys / s.mu_hys - 1.0).abs() < 0.01);
    assert!((t.mu_energy / s.mu_energy - 1.0).abs() < 0.01);
    assert!((t.contact_area_ratio / s.contact_area_ratio - 1.0).abs() < 0.02);
    let (fs, ft) = (
        s.fine_contact_area_ratio.unwrap(),
        t.fine_contact_area_ratio.unwrap(),
    );
    assert!((ft / fs - 1.0).abs() < 0.02);
}

/// The steady state's time series covers one node passage (the state repeats after it), and
/// the contact pressures it reports carry the load.
#[test]
fn steady_result_shape() {
    let r = run(&sinusoid_problem(
        common::sls(),
        0.4,
        0.05,
        small(ElasticSolver::Condensed, 64, None),
    ));
    let n = r.timeseries.len();
    assert_eq!(n, rfx::solver::steady::OFFSETS + 1);
    let h = 1.0e-3 / 64.0;
    assert!((r.timeseries[n - 1].sliding_distance - h).abs() < 1e-15);
    assert_eq!(r.timeseries[0].mu, r.timeseries[n - 1].mu);
    let mean_mu = r.timeseries[..n - 1].iter().map(|s| s.mu).sum::<f64>() / (n - 1) as f64;
    assert!((mean_mu / r.mu_hys - 1.0).abs() < 1e-12);
    let load: f64 = r.pressure.iter().map(|(_, p)| p * h).sum();
    let p0 = r.timeseries[0].fz / 1.0e-3;
    assert!((load / (p0 * 1.0e-3) - 1.0).abs() < 1e-9);
    assert!(r.pressure.iter().all(|(_, p)| *p >= 0.0));
    // the instantaneous dissipation field of the state drawn carries the period mean's total
    // (a steady state dissipates at a constant rate; centre-point against Gauss quadrature)
    let m = &r.mesh;
    let area = |e: usize| {
        let q = m.quads[e];
        let p = |k: usize| m.reference[q[k]];
        (p(1)[0] - p(0)[0]) * (p(3)[1] - p(0)[1])
    };
    let total = |d: &[f64]| d.iter().enumerate().map(|(e, d)| d * area(e)).sum::<f64>();
    let (now, mean) = (total(&m.dissipation_now), total(&m.dissipation));
    println!("dissipation: now {now:.5e} W/m, period mean {mean:.5e} W/m");
    assert!(mean > 0.0 && (now / mean - 1.0).abs() < 0.02);
    // and it is not uniform along the surface row: it follows the contact patches
    let row: Vec<f64> = m.dissipation_now[..m.nx].to_vec();
    let (lo, hi) = row
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), d| (a.min(*d), b.max(*d)));
    assert!(hi > 3.0 * lo, "surface row {lo:e} .. {hi:e}");
}

/// A contact set of 6500 nodes (8192 across the wavelength, 80 % in contact; the dense
/// pivoting refused it before the matrix-free contact solver) is solved, certified to 1e-9,
/// and lands on Westergaard's area of the relaxed modulus (slow sliding).
#[test]
fn large_contact_set_is_solved_and_certified() {
    let mut p = sinusoid_problem(
        common::sls(),
        0.9,
        1.0e-8,
        small(ElasticSolver::Condensed, 1024, None),
    );
    p.shortest_wavelength /= 8.0;
    let r = run(&p);
    let residual = r.diagnostics.contact_residual.expect("certified");
    let west = 2.0 / PI * 0.9f64.sqrt().asin();
    println!(
        "{} nodes: A/A0 {:.5} (Westergaard {west:.5}), residual {residual:.1e}, {} inner \
         iterations, {} projection steps, {:.2} s",
        r.pressure.len(),
        r.contact_area_ratio,
        r.stats.newton_iterations,
        r.stats.projection_steps,
        r.stats.wall_seconds
    );
    assert_eq!(r.pressure.len(), 8192);
    assert!(residual <= 1e-9);
    assert!((r.contact_area_ratio / west - 1.0).abs() < 0.005);
}

/// A face past the face solvers' 2^20 surface nodes is refused at once with a message naming
/// the limit and the remedies.
#[test]
fn face_past_the_node_limit_is_a_clean_error() {
    let mut p = sinusoid_problem(
        common::sls(),
        0.9,
        1.0e-2,
        small(ElasticSolver::Condensed, 1024, None),
    );
    p.shortest_wavelength = p.profile.len() / 2048.0;
    match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
        Err(rfx::solver::SolverError::Invalid(reason)) => {
            println!("{reason}");
            assert!(reason.contains("1048576"), "{reason}");
            assert!(reason.contains("scales.cutoffs"), "{reason}");
        }
        Ok(r) => panic!("expected a refusal, got A/A0 = {}", r.contact_area_ratio),
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// Glassy compounds (`G_g / G_eq` 639 and 920) pressed almost into full contact: the edge
/// nodes of the contact end with both force and gap tiny, a force of 1e-9 of the mean moving
/// by 1e-3 of it for a gap of 1e-6 of the heights. Before, the pivoting stopped at its budget,
/// the interior point's set failed its certificate and the projection method's inner solve hit
/// its cap: a solver error (the only ones in 40 000 scenes of `examples/steady_robustness.rs`,
/// seeds 20 and 21). Now solved and certified.
#[test]
fn glassy_near_full_contacts_are_solved() {
    for (case, p) in [
        (
            "seed 20",
            random_space_problem(
                0.364645047164666,
                0.4569793781890854,
                -5.954722674141275,
                639.323097881587,
                -0.2165366931049295,
                3.077064962748585,
                56,
            ),
        ),
        (
            "seed 21",
            random_space_problem(
                0.20931995348748858,
                0.5438272366269397,
                -1.9794459393021189,
                920.3114831411046,
                -4.2493164293306895,
                3.2175751545301017,
                51,
            ),
        ),
    ] {
        let r = solve(&p, &mut |_| {}, &AtomicBool::new(false))
            .unwrap_or_else(|e| panic!("{case}: {e}"));
        let residual = r
            .diagnostics
            .contact_residual
            .expect("a steady result is certified");
        println!(
            "{case}: mu_hys {:.5e}, mu_energy {:.5e}, A/A0 {:.4}, certificate {residual:.1e}, \
             warnings {:?}",
            r.mu_hys, r.mu_energy, r.contact_area_ratio, r.diagnostics.warnings
        );
        assert!(residual <= 1e-9, "{case}: certificate {residual:.1e}");
        assert!(r.mu_hys > 0.0 && r.mu_energy > 0.0, "{case}");
        assert!(
            r.contact_area_ratio > 0.8 && r.contact_area_ratio < 1.0,
            "{case}"
        );
        assert!(
            (r.mu_energy / r.mu_hys - 1.0).abs() < 0.01,
            "{case}: energy gap"
        );
    }
}

/// Seed of the random scenes: the same cases every run (CI included); a failing case found
/// with another seed is kept in `tests/solver_steady.regressions` and replayed first.
const PROPTEST_SEED: u64 = 0x5eed_0014;

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(PROPTEST_SEED),
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Random small-strain sinusoid scenes (slopes up to 0.5, from nearly no contact to 20 times
    /// the full-contact pressure, six decades of velocity and of relaxation time, stiffness ratios
    /// to 1000, `K/G` 100 to 1e5, 16 to 64 elements per wavelength): the steady solver returns
    /// finite, physical numbers (`mu_hys >= 0`: a passive block; a solver error fails: the
    /// steady contact never gives up, the pivoting hands a stalled case to the projection
    /// method), every contact certified to 1e-9, and its friction from the road's work meets
    /// the time-domain dissipation within 10 % wherever the contact spans eight elements (a
    /// narrower contact does not resolve the rubber's response and says so in a warning).
    #[test]
    fn random_steady_scenes_balance_energy(
        slope in 0.01f64..0.5,
        log_p in -3.0f64..1.3,
        log_v in -6.0f64..1.0,
        g_ratio in 1.5f64..1000.0,
        log_tau in -6.0f64..0.0,
        log_k in 2.0f64..5.0,
        epw in 16usize..64,
    ) {
        let problem = random_space_problem(slope, log_p, log_v, g_ratio, log_tau, log_k, epw);
        proptest::prop_assume!(problem.pressure < 0.05 * problem.material.bulk_modulus);
        let (lambda, p0) = (problem.shortest_wavelength, problem.pressure);
        let h0 = slope * lambda / (2.0 * PI);
        match solve(&problem, &mut |_| {}, &AtomicBool::new(false)) {
            Ok(r) => {
                proptest::prop_assert!(r.stats.steady_state);
                proptest::prop_assert!(r.mu_hys.is_finite() && r.mu_energy.is_finite());
                proptest::prop_assert!(r.mu_energy >= 0.0);
                proptest::prop_assert!((0.0..=1.0).contains(&r.contact_area_ratio));
                // the natural scale: the full-contact value at a loss tangent of 1
                let k = 2.0 * PI / lambda;
                let es = problem.material.plane_strain_modulus(k * problem.velocity, 20.0).norm();
                let scale = (k * h0).powi(2) * es / (4.0 * p0);
                // a passive block: the road works on it
                proptest::prop_assert!(r.mu_hys >= 0.0, "mu_hys {}", r.mu_hys);
                proptest::prop_assert!(r.diagnostics.contact_residual.is_some_and(|c| c <= 1e-9));
                if r.mu_energy > 1e-4 * scale {
                    let gap = r.mu_energy / r.mu_hys - 1.0;
                    proptest::prop_assert_eq!(r.diagnostics.energy_gap, Some(gap));
                    // the time-domain energy check: within 10 % where the contact spans eight
                    // elements or more; any gap above 1 % carries a warning
                    if r.contact_area_ratio * epw as f64 >= 8.0 {
                        proptest::prop_assert!(gap.abs() < 0.1, "mu_hys {} mu_energy {} A {}", r.mu_hys, r.mu_energy, r.contact_area_ratio);
                    }
                    if gap.abs() > 0.01 {
                        proptest::prop_assert!(r.diagnostics.warnings.iter().any(|w| w.contains("energy check")));
                    }
                }
            }
            Err(e) => proptest::prop_assert!(false, "solver error {e}"),
        }
    }
}

/// A contact layer in series (`numerics.interface_compliance`, `d` m/Pa): on a sinusoid in
/// full contact the face meets the road through `c + d`, `c = 2 / (E*(omega) q)` the block's
/// compliance at the wavenumber `q`, so the pressure amplitude is `h0 / |c + d|` and `mu_hys`
/// scales by `|c|^2 / |c + d|^2` (hand-computed from `mu p0 = q h0^2 |Im c| / (2 |c + d|^2)`).
/// The nonlinear layer (`numerics.interface_layer`) given the same linear compression, solved
/// by the fixed-point split, gives the same state in partial contact.
#[test]
fn interface_layer_in_series() {
    let m = common::sls();
    let v = 1.0e-3 / (2.0 * PI * 1.0e-3);
    let q = 2.0 * PI / 1.0e-3;
    let c = 2.0 / (m.plane_strain_modulus(q * v, 20.0) * q);
    let d = c.norm();
    let numerics = |layer: Option<f64>| Numerics {
        interface_compliance: layer,
        ..small(ElasticSolver::Condensed, 64, None)
    };
    // full contact (20 times the relaxed rubber's p*)
    let plain = run(&sinusoid_problem(m.clone(), 20.0, v, numerics(None)));
    let layered = run(&sinusoid_problem(m.clone(), 20.0, v, numerics(Some(d))));
    assert_eq!(plain.contact_area_ratio, 1.0);
    assert_eq!(layered.contact_area_ratio, 1.0);
    let expected = c.norm_sqr() / (c + d).norm_sqr();
    let ratio = layered.mu_hys / plain.mu_hys;
    assert!(
        (ratio / expected - 1.0).abs() < 1e-2,
        "mu ratio {ratio:.6} against {expected:.6}"
    );
    assert!(expected < 0.6, "the layer must matter: {expected}");
    // partial contact: the linear layer in the operator and the same layer split
    let p_ratio = 0.4;
    let linear = run(&sinusoid_problem(m.clone(), p_ratio, v, numerics(Some(d))));
    let p_top = 1e3 * linear.local_pressure_quantiles[4];
    let split = run(&sinusoid_problem(
        m.clone(),
        p_ratio,
        v,
        Numerics {
            interface_layer: Some(vec![[0.0, 0.0], [p_top, d * p_top]]),
            ..small(ElasticSolver::Condensed, 64, None)
        },
    ));
    let none = run(&sinusoid_problem(m, p_ratio, v, numerics(None)));
    assert!(linear.contact_area_ratio > 1.05 * none.contact_area_ratio);
    assert!(
        (split.mu_hys / linear.mu_hys - 1.0).abs() < 1e-6,
        "mu_hys {} split, {} linear",
        split.mu_hys,
        linear.mu_hys
    );
    assert!((split.contact_area_ratio - linear.contact_area_ratio).abs() < 1e-9);
    // a negative compliance is refused
    let bad = solve(
        &sinusoid_problem(common::sls(), p_ratio, v, numerics(Some(-d))),
        &mut |_| {},
        &AtomicBool::new(false),
    );
    assert!(bad.is_err());
}

/// The same law on a steep sinusoid (slope amplitude 0.6, `k h0 = 0.6`): the small-strain
/// model's time-stepped run is the linear theory of the steady solver, friction included
/// (horizontal, at the vertical contact force, the gap vertical at the reference position;
/// `contact::node_terms_linear`). Until session 28 a frictional time-stepped small-strain run
/// took the normal gap at the current position and the friction along the road's tangent, a mix
/// of the two models: on CAPTIF station 0's coarse window at 0.5 m (rms slope 0.68) it gave
/// `mu_hys` 0.178 without friction where the steady solver gives 0.093.
#[test]
fn local_law_on_a_steep_window_matches_time_stepping() {
    let law = pressure_law();
    let v = 1.0e-3 / (2.0 * PI * 1.0e-3);
    let mut results = Vec::new();
    for (solver, spw) in [
        (ElasticSolver::Condensed, None),
        (ElasticSolver::Full, Some(64)),
    ] {
        let mut p = sloped_sinusoid_problem(0.6, common::sls(), 0.4, v, small(solver, 32, spw));
        p.local_law = Some(law.clone());
        let r = run(&p);
        println!(
            "{solver:?}: mu_hys {:.5e} mu_energy {:.5e} (friction {:.5e}) A/A0 {:.4} in {:.2} s",
            r.mu_hys, r.mu_energy, r.mu_energy_friction, r.contact_area_ratio, r.stats.wall_seconds
        );
        results.push(r);
    }
    let (s, t) = (&results[0], &results[1]);
    assert!(s.mu_energy_friction > 0.2 * s.mu_hys, "the law must matter");
    assert!(
        (t.mu_hys / s.mu_hys - 1.0).abs() < 0.01,
        "time-stepped {} against steady {}",
        t.mu_hys,
        s.mu_hys
    );
    assert!((t.contact_area_ratio / s.contact_area_ratio - 1.0).abs() < 0.02);
}
