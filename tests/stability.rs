//! Stability and robustness of the micro solver (issue 6): extreme but valid inputs either
//! finish with finite, physical numbers (`0 <= A/A0 <= 1`, `mu_hys >= 0`, `mu_energy >= 0`)
//! or fail cleanly with a [`SolverError`], never with a NaN, a panic or a hang.
//!
//! Each case prints one markdown row (case, outcome, mu_hys, mu_energy, A/A0, periods, steps,
//! Newton iterations, cut-backs, wave-start fallbacks (retries of a sliding step from the
//! time-integrated history), LU factorisations, seconds); `docs/stability.md` holds the
//! table from
//! `cargo test --release --no-default-features --test stability -- --nocapture --test-threads 1`.
//! Small meshes (16 surface elements and 16 time steps per wavelength unless the case is about
//! the mesh) keep the whole file near a minute in release.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use proptest::prelude::*;
use rfx::material::{Branch, Material, Wlf};
use rfx::results::Status;
use rfx::solver::{MicroProblem, Model, Numerics, SolverError, limits, solve};
use rfx::surface::Profile;

const LAMBDA: f64 = 1.0e-3;

fn material(g_eq: f64, k: f64, branches: Vec<(f64, f64)>) -> Material {
    Material {
        name: "stability".into(),
        shear_modulus: g_eq,
        bulk_modulus: k,
        branches: branches
            .into_iter()
            .map(|(g, tau)| Branch {
                shear_modulus: g,
                relaxation_time: tau,
            })
            .collect(),
        wlf: Wlf::default(),
        adhesion: None,
    }
}

/// Standard linear solid, glassy/rubbery shear ratio 10.
fn sls() -> Material {
    material(1.0e6, 2.0e9, vec![(9.0e6, 1.0e-3)])
}

/// One branch per decade from `tau_min` to `tau_max`, glassy/rubbery shear ratio `ratio`.
fn spectrum(tau_min: f64, tau_max: f64, ratio: f64) -> Material {
    let n = ((tau_max / tau_min).log10().round() as usize) + 1;
    let g_eq = 1.0e6;
    let gi = (ratio - 1.0) * g_eq / n as f64;
    let branches = (0..n)
        .map(|i| (gi, tau_min * 10f64.powi(i as i32)))
        .collect();
    material(g_eq, 2.0e9, branches)
}

/// Static Westergaard full-contact pressure `p* = pi E*(0) h0 / lambda`.
fn p_star(m: &Material, h0: f64) -> f64 {
    PI * m.plane_strain_modulus(0.0, 20.0).re * h0 / LAMBDA
}

fn small() -> Numerics {
    Numerics {
        elements_per_wavelength: Some(16),
        steps_per_wavelength: Some(16),
        sliding_periods: Some(4),
        ..Numerics::default()
    }
}

fn problem(m: Material, h0: f64, p0: f64, v: f64, numerics: Numerics) -> MicroProblem {
    MicroProblem {
        profile: Profile::sinusoid(h0, LAMBDA, 128),
        material: m,
        temperature: 20.0,
        pressure: p0,
        velocity: v,
        shortest_wavelength: LAMBDA,
        local_law: None,
        numerics,
    }
}

/// Runs one case, prints its row and checks the outcome: the solver returns a result (no row
/// expects a solver error), finite, `0 <= A/A0 <= 1`, `mu_energy > 0` (every case is
/// viscoelastic and slides, so it dissipates), with the status `expected`; a result that is not
/// `not_converged` has `mu_hys >= 0` and an energy gap and periodic error within the limits of
/// `rfx::solver::limits`. Returns the result for the cases that compare rows.
fn check(name: &str, p: &MicroProblem, expected: Status) -> rfx::solver::MicroResult {
    let start = std::time::Instant::now();
    let r = match solve(p, &mut |_| {}, &AtomicBool::new(false)) {
        Ok(r) => r,
        Err(e) => panic!("{name}: solver error {e}"),
    };
    let s = &r.stats;
    let d = &r.diagnostics;
    println!(
        "| {name} | {} | {:.4e} | {:.4e} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {:.2} |",
        d.status.as_str(),
        r.mu_hys,
        r.mu_energy,
        d.energy_gap.map_or("".into(), |g| format!("{g:+.2e}")),
        d.periodic_error.map_or("".into(), |g| format!("{g:.1e}")),
        r.contact_area_ratio,
        r.period_mu.len(),
        s.steps,
        s.newton_iterations,
        s.cutbacks,
        s.wave_fallbacks,
        s.factorisations,
        start.elapsed().as_secs_f64()
    );
    assert!(
        r.mu_hys.is_finite() && r.mu_energy.is_finite(),
        "{name}: NaN"
    );
    assert!(
        r.mu_energy > 0.0,
        "{name}: mu_energy = {} <= 0",
        r.mu_energy
    );
    assert!(
        (0.0..=1.0).contains(&r.contact_area_ratio),
        "{name}: A/A0 = {}",
        r.contact_area_ratio
    );
    for smp in &r.timeseries {
        assert!(
            smp.fx.is_finite() && smp.fz.is_finite() && smp.area.is_finite(),
            "{name}: non-finite sample {smp:?}"
        );
    }
    assert!(
        r.pressure
            .iter()
            .all(|(x, p)| x.is_finite() && p.is_finite())
    );
    assert_honest(name, &r);
    assert_eq!(
        d.status, expected,
        "{name}: status {:?}, warnings {:?}",
        d.status, d.warnings
    );
    r
}

/// A result that is not `not_converged` is physical and meets the documented limits: its
/// diagnostics do not pass a failed run as a result.
fn assert_honest(name: &str, r: &rfx::solver::MicroResult) {
    let d = &r.diagnostics;
    if d.status == Status::NotConverged {
        assert!(
            !d.warnings.is_empty(),
            "{name}: not_converged without a reason"
        );
        return;
    }
    assert!(
        r.mu_hys >= -limits::MU_FLOOR,
        "{name}: mu_hys = {} < 0",
        r.mu_hys
    );
    if (r.mu_energy - r.mu_hys).abs() > limits::MU_FLOOR && !r.stats.steady_state {
        let gap = d.energy_gap.expect("an energy gap");
        assert!(
            gap.abs() <= limits::ENERGY_GAP_LIMIT,
            "{name}: energy gap {gap} passed as {:?}",
            d.status
        );
        let pe = d.periodic_error.expect("a periodic error");
        assert!(
            pe <= limits::PERIODIC_ERROR_LIMIT,
            "{name}: periodic error {pe} passed as {:?}",
            d.status
        );
    }
}

#[test]
fn bulk_to_shear_ratio_1e5() {
    // G_eq = 2 kPa, glassy 20 kPa, K = 2 GPa: K/G_eq = 1e6 relaxed, 1e5 glassy
    let m = material(2.0e3, 2.0e9, vec![(1.8e4, 1.0e-3)]);
    let h0 = 1.0e-5;
    let p0 = 1.5 * p_star(&m, h0);
    let mut mu = Vec::new();
    // finite strain: energy gap -3.2 % at 16 elements and steps per wavelength, periodic error
    // 9e-4 (ok; +6 % with the push-forward dissipation rate the check took before, a warning)
    for (model, status) in [
        // the steady state at 16 elements: a 7.7 % error estimate (from 8 elements), a warning
        (Model::SmallStrain, Status::Warning),
        (Model::FiniteStrain, Status::Ok),
    ] {
        let n = Numerics { model, ..small() };
        mu.push(check(
            &format!("K/G = 1e5 (glassy), 1e6 (relaxed), {model:?}"),
            &problem(m.clone(), h0, p0, 0.2, n),
            status,
        ));
    }
    // at k h0 = 0.063 the two models are the same physics to O((k h0)^2)
    let (a, b) = (&mu[0], &mu[1]);
    assert!(
        (a.mu_hys - b.mu_hys).abs() < 0.05 * a.mu_hys,
        "mu_hys small {} vs finite {}",
        a.mu_hys,
        b.mu_hys
    );
    assert!((a.contact_area_ratio - b.contact_area_ratio).abs() < 0.02);
}

#[test]
fn wide_relaxation_spectrum() {
    let m = spectrum(1.0e-12, 1.0e6, 1000.0);
    let h0 = 1.0e-5;
    let p0 = 2.0 * p_star(&m, h0);
    // mu_hys 1e-7 against mu_energy 1e-3 (energy gaps of 1e3): the time-stepped runs do not
    // resolve this spectrum, and say so
    for v in [1.0e-6, 1.0e-2, 1.0e1] {
        check(
            &format!("spectrum 1e-12..1e6 s, ratio 1000, v = {v:.0e} m/s"),
            &problem(m.clone(), h0, p0, v, small()),
            Status::NotConverged,
        );
    }
}

/// The wide-spectrum rows' energy gaps of 1e3 are the time step's, not a defect of the
/// energy check: the contact patch (`A/A0` about 0.08, 1.3 of the 16 elements) passes a
/// material point within about one and a half of the 16 steps per wavelength, so the pressure
/// asymmetry that carries `mu_hys` is not resolved in time. Refining only the time step closes
/// the gap at every speed of the rows, with `mu_hys` rising from 1e-7 to the dissipation's
/// value. Measured (the branches' stress power as the dissipation): gaps -1.7e-1, -4.2e-3,
/// -5e-6 at 64, 256, 1024 steps at 1e-6 m/s; +2.5e-1, +4.0e-4, +1.2e-3 at 1e-2; -2.5e-2,
/// -8.7e-2, +1.9e-3 at 1e1, where `mu_hys` at 64 steps is 22 % below its value at 1024 with a
/// gap of only 2.5 %: the patch of one element that the contact-patch warning names.
#[test]
fn wide_spectrum_gap_closes_with_the_time_step() {
    let m = spectrum(1.0e-12, 1.0e6, 1000.0);
    let h0 = 1.0e-5;
    let p0 = 2.0 * p_star(&m, h0);
    for v in [1.0e-6, 1.0e-2, 1.0e1] {
        let gaps: Vec<(f64, f64)> = [64usize, 256, 1024]
            .iter()
            .map(|&steps| {
                let n = Numerics {
                    steps_per_wavelength: Some(steps),
                    ..small()
                };
                let r = solve(
                    &problem(m.clone(), h0, p0, v, n),
                    &mut |_| {},
                    &AtomicBool::new(false),
                )
                .unwrap_or_else(|e| panic!("v = {v:.0e}, {steps} steps: {e}"));
                let gap = r.mu_energy / r.mu_hys - 1.0;
                println!(
                    "wide spectrum, v = {v:.0e} m/s, {steps} steps per wavelength: mu_hys \
                     {:.4e}, mu_energy {:.4e}, gap {gap:+.3e}, A/A0 {:.4}",
                    r.mu_hys, r.mu_energy, r.contact_area_ratio
                );
                assert!(r.mu_hys > 0.0, "v = {v:.0e}, {steps} steps");
                (gap, r.mu_energy)
            })
            .collect();
        let (g64, g256, g1024) = (gaps[0].0, gaps[1].0, gaps[2].0);
        assert!(
            g256.abs() < 0.1 && g1024.abs() < 0.005,
            "v = {v:.0e}: gaps {g256:+.3e}, {g1024:+.3e} at 256, 1024 steps"
        );
        assert!(
            g1024.abs() < g64.abs(),
            "v = {v:.0e}: {g64:+.3e} -> {g1024:+.3e}"
        );
    }
}

#[test]
fn velocity_extremes() {
    let m = sls();
    let h0 = 1.0e-5;
    let p0 = 2.0 * p_star(&m, h0);
    // at 100 m/s the energy gap is 19 %: a warning
    for (v, status) in [(1.0e-8, Status::Ok), (1.0e2, Status::Warning)] {
        check(
            &format!("SLS, v = {v:.0e} m/s"),
            &problem(m.clone(), h0, p0, v, small()),
            status,
        );
    }
}

#[test]
fn pressure_extremes() {
    let m = sls();
    let h0 = 1.0e-5;
    let ps = p_star(&m, h0);
    // at 1e-4 p* the contact is a tenth of an element wide: the time-stepped finite-strain
    // run gives mu_hys 3e-9 against mu_energy 4e-6 (not_converged); the steady state comes
    // within 1.5 % of its own time-domain dissipation, a warning at 16 elements (above 1 %)
    for (ratio, model, status) in [
        (1.0e-4, Model::SmallStrain, Status::Warning),
        (1.0e-4, Model::FiniteStrain, Status::NotConverged),
        // full contact at 16 elements: a 3 % error estimate (from 8 elements), a warning
        (50.0, Model::SmallStrain, Status::Warning),
        (50.0, Model::FiniteStrain, Status::Ok),
    ] {
        let n = Numerics { model, ..small() };
        check(
            &format!("SLS, p0 = {ratio:.0e} p*, {model:?}"),
            &problem(m.clone(), h0, ratio * ps, 0.16, n),
            status,
        );
    }
}

#[test]
fn steep_slopes() {
    let m = sls();
    let mut steep = Vec::new();
    for (slope, epw) in [(0.6, 16), (1.3, 16), (1.3, 32)] {
        let h0 = slope * LAMBDA / (2.0 * PI);
        let p0 = 0.3 * p_star(&m, h0);
        let n = Numerics {
            elements_per_wavelength: Some(epw),
            ..small()
        };
        // periodic errors above 1 % after the 4 periods (energy gaps -4.1 %, -0.8 %, -2.6 %;
        // +17 to +26 % with the push-forward dissipation rate the check took before)
        let r = check(
            &format!(
                "SLS, slope k h0 = {slope}, p0 = 0.3 p*, finite strain, {epw} elements / 16 steps per wavelength"
            ),
            &problem(m.clone(), h0, p0, 0.16, n),
            Status::NotConverged,
        );
        // at 16 elements the patch spans 2 of them: the warning of a coarse patch, which the
        // energy check does not see (at 32 elements it spans 4: no warning)
        assert!(
            epw > 16
                || r.diagnostics
                    .warnings
                    .iter()
                    .any(|w| w.contains("largest contact patch spans")),
            "slope {slope}, {epw} elements: {:?}",
            r.diagnostics.warnings
        );
        if slope > 1.0 {
            steep.push(r);
        }
    }
    // mesh convergence at slope 1.3: the dissipation agrees between 16 and 32 elements per
    // wavelength to within 10 % (mu_hys, a ratio of nodal forces at a steep contact edge,
    // converges more slowly: see docs/stability.md)
    let (c, f) = (&steep[0], &steep[1]);
    assert!(
        (c.mu_energy - f.mu_energy).abs() < 0.10 * f.mu_energy,
        "mu_energy 16 el. {} vs 32 el. {}",
        c.mu_energy,
        f.mu_energy
    );
}

#[test]
fn coarse_and_fine_meshes() {
    let m = sls();
    let h0 = 1.0e-5;
    let p0 = 0.4 * p_star(&m, h0);
    for (epw, spw) in [(4, 4), (128, 16)] {
        let n = Numerics {
            elements_per_wavelength: Some(epw),
            steps_per_wavelength: Some(spw),
            sliding_periods: Some(3),
            ..Numerics::default()
        };
        // 4/4: mu_hys 3e-5 against mu_energy 1e-2; 128/16: periodic error 0.19 after the 3
        // periods allowed
        check(
            &format!("SLS, p0 = 0.4 p*, {epw} elements / {spw} steps per wavelength"),
            &problem(m.clone(), h0, p0, 0.16, n),
            Status::NotConverged,
        );
    }
}

#[test]
fn long_hold() {
    let m = spectrum(1.0e-6, 1.0e4, 100.0);
    let h0 = 1.0e-5;
    let p0 = 0.5 * p_star(&m, h0);
    let n = Numerics {
        hold_time: Some(1.0e8),
        ..small()
    };
    // mu_hys 1e-6 against mu_energy 1.4e-3
    check(
        "spectrum 1e-6..1e4 s, hold 1e8 s, p0 = 0.5 p*",
        &problem(m, h0, p0, 1.0e-3, n),
        Status::NotConverged,
    );
}

/// Cancelling returns `SolverError::Cancelled` promptly, from any phase.
#[test]
fn cancel_is_clean() {
    let m = spectrum(1.0e-6, 1.0e2, 100.0);
    let h0 = 1.0e-5;
    let p = problem(m.clone(), h0, 2.0 * p_star(&m, h0), 1.0e-2, small());
    for stop_after in [1usize, 15, 40] {
        let cancel = AtomicBool::new(false);
        let mut seen = 0usize;
        let r = solve(
            &p,
            &mut |_| {
                seen += 1;
                if seen >= stop_after {
                    cancel.store(true, std::sync::atomic::Ordering::Relaxed);
                }
            },
            &cancel,
        );
        assert!(
            matches!(r, Err(SolverError::Cancelled)),
            "not cancelled after {stop_after} steps"
        );
        assert!(seen <= stop_after + 1, "ran {seen} steps after the cancel");
    }
}

fn random_problem(
    slope: f64,
    p_ratio: f64,
    log_v: f64,
    g_ratio: f64,
    log_tau: f64,
    log_k: f64,
    finite: bool,
) -> MicroProblem {
    let g_eq = 1.0e6;
    let m = material(
        g_eq,
        g_eq * 10f64.powf(log_k),
        vec![(g_eq * (g_ratio - 1.0), 10f64.powf(log_tau))],
    );
    let h0 = slope * LAMBDA / (2.0 * PI);
    let p0 = p_ratio * p_star(&m, h0);
    let n = Numerics {
        model: if finite {
            Model::FiniteStrain
        } else {
            Model::SmallStrain
        },
        elements_per_wavelength: Some(8),
        steps_per_wavelength: Some(8),
        sliding_periods: Some(3),
        ..Numerics::default()
    };
    problem(m, h0, p0, 10f64.powf(log_v), n)
}

/// Seed of the random scenes: the same cases every run (CI included); a failing case found
/// with another seed is kept in `tests/stability.regressions` and replayed first.
const PROPTEST_SEED: u64 = 0x5eed_0014;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(PROPTEST_SEED),
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..ProptestConfig::default()
    })]

    /// Random valid scenes (`K/G_eq` from 100 to 1e5, slopes up to 0.4; see `docs/stability.md`
    /// for the steep quasi-static full-contact cases outside it), coarse (8 elements and steps
    /// per wavelength, 3 periods): the solver returns a result (a solver error fails), finite,
    /// `0 <= A/A0 <= 1`, `mu_energy >= 0`, and one that is not `not_converged` has
    /// `mu_hys >= 0`, an energy gap and a periodic error within `rfx::solver::limits`: the
    /// diagnostics never pass an unresolved run as a result.
    #[test]
    fn random_scenes_are_physical(
        slope in 0.01f64..0.4,
        p_ratio in 1.0e-3f64..20.0,
        log_v in -6.0f64..1.0,
        g_ratio in 1.5f64..1000.0,
        log_tau in -6.0f64..2.0,
        log_k in 2.0f64..5.0,
        finite in any::<bool>(),
    ) {
        let p = random_problem(slope, p_ratio, log_v, g_ratio, log_tau, log_k, finite);
        // rubber: the nominal pressure compresses the volume by less than 5 % (beyond it the
        // small-strain model compresses the block through itself)
        prop_assume!(p.pressure < 0.05 * p.material.bulk_modulus);
        let r = solve(&p, &mut |_| {}, &AtomicBool::new(false));
        prop_assert!(r.is_ok(), "solver error {:?}", r.err().map(|e| e.to_string()));
        let r = r.unwrap_or_else(|_| unreachable!());
        println!(
            "random scene: {} mu_hys {:.4e} mu_energy {:.4e} A {:.4} gap {:?}",
            r.diagnostics.status.as_str(), r.mu_hys, r.mu_energy, r.contact_area_ratio,
            r.diagnostics.energy_gap
        );
        prop_assert!(r.mu_hys.is_finite() && r.mu_energy.is_finite());
        prop_assert!(r.mu_energy >= 0.0);
        prop_assert!((0.0..=1.0).contains(&r.contact_area_ratio));
        assert_honest("random scene", &r);
    }
}

/// Killing `rfx run` mid-way leaves no `summary.json` (the CLI stages its files in
/// `DIR/.rfx-partial-*` and moves them into place only when all are written).
#[test]
fn killed_run_leaves_no_summary() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("slow.toml");
    std::fs::write(
        &scene,
        "[surface]\nkind = \"sinusoid\"\namplitude = 2.0e-6\nwavelength = 1.0e-4\n\n\
         [material]\npreset = \"filled_sbr\"\n\n\
         [conditions]\npressure = 5.0e6\nvelocities = [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3]\n\
         temperature = 20.0\nwet = true\n\n[numerics]\nquality = \"fine\"\n",
    )
    .expect("write scene");
    let out = dir.path().join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rfx"))
        .args(["run", scene.to_str().unwrap_or_default(), "--out"])
        .arg(&out)
        .arg("--quiet")
        .spawn()
        .expect("start rfx");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let finished = child.try_wait().expect("poll").is_some();
    let _ = child.kill();
    let _ = child.wait();
    assert!(!finished, "the run finished before it could be killed");
    assert!(
        !out.join("summary.json").exists(),
        "a killed run left a summary.json"
    );
    assert!(!out.join("mu_v.csv").exists());
}
