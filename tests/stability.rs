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
use rfx::solver::{MicroProblem, Model, Numerics, SolverError, solve};
use rfx::surface::Profile;

const LAMBDA: f64 = 1.0e-3;

/// `mu_hys` is a ratio of sums of nodal forces: where the true value is zero to within double
/// precision (a nearly elastic, nearly flat case) it comes out as `+-1e-13`.
const ROUND_OFF: f64 = 1.0e-12;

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

/// Runs one case, prints its row and checks the outcome: finite, `0 <= A/A0 <= 1`,
/// `mu_hys >= 0`, `mu_energy > 0` (every case is viscoelastic and slides, so it dissipates).
/// Returns the result for the cases that compare rows.
fn check(name: &str, p: &MicroProblem) -> Option<rfx::solver::MicroResult> {
    let start = std::time::Instant::now();
    match solve(p, &mut |_| {}, &AtomicBool::new(false)) {
        Ok(r) => {
            let s = &r.stats;
            println!(
                "| {name} | {} | {:.4e} | {:.4e} | {:.4} | {} | {} | {} | {} | {} | {} | {:.2} | {:?} {:?} |",
                r.diagnostics.status.as_str(),
                r.mu_hys,
                r.mu_energy,
                r.contact_area_ratio,
                r.period_mu.len(),
                s.steps,
                s.newton_iterations,
                s.cutbacks,
                s.wave_fallbacks,
                s.factorisations,
                start.elapsed().as_secs_f64(),
                r.diagnostics.energy_gap,
                r.diagnostics.periodic_error
            );
            assert!(
                r.mu_hys.is_finite() && r.mu_energy.is_finite(),
                "{name}: NaN"
            );
            assert!(r.mu_hys >= -ROUND_OFF, "{name}: mu_hys = {} < 0", r.mu_hys);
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
            Some(r)
        }
        Err(e) => {
            println!(
                "| {name} | failed cleanly: {e} | | | | | | | | | | {:.2} |",
                start.elapsed().as_secs_f64()
            );
            assert!(
                matches!(
                    e,
                    SolverError::NotConverged { .. }
                        | SolverError::Invalid(_)
                        | SolverError::Linear(_)
                ),
                "{name}: unexpected error {e}"
            );
            None
        }
    }
}

#[test]
fn bulk_to_shear_ratio_1e5() {
    // G_eq = 2 kPa, glassy 20 kPa, K = 2 GPa: K/G_eq = 1e6 relaxed, 1e5 glassy
    let m = material(2.0e3, 2.0e9, vec![(1.8e4, 1.0e-3)]);
    let h0 = 1.0e-5;
    let p0 = 1.5 * p_star(&m, h0);
    let mut mu = Vec::new();
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        let n = Numerics { model, ..small() };
        let r = check(
            &format!("K/G = 1e5 (glassy), 1e6 (relaxed), {model:?}"),
            &problem(m.clone(), h0, p0, 0.2, n),
        );
        mu.push(r.expect("solved: the case is a gentle slope (k h0 = 0.063)"));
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
    for v in [1.0e-6, 1.0e-2, 1.0e1] {
        check(
            &format!("spectrum 1e-12..1e6 s, ratio 1000, v = {v:.0e} m/s"),
            &problem(m.clone(), h0, p0, v, small()),
        );
    }
}

#[test]
fn velocity_extremes() {
    let m = sls();
    let h0 = 1.0e-5;
    let p0 = 2.0 * p_star(&m, h0);
    for v in [1.0e-8, 1.0e2] {
        check(
            &format!("SLS, v = {v:.0e} m/s"),
            &problem(m.clone(), h0, p0, v, small()),
        );
    }
}

#[test]
fn pressure_extremes() {
    let m = sls();
    let h0 = 1.0e-5;
    let ps = p_star(&m, h0);
    for (ratio, model) in [
        (1.0e-4, Model::SmallStrain),
        (1.0e-4, Model::FiniteStrain),
        (50.0, Model::SmallStrain),
        (50.0, Model::FiniteStrain),
    ] {
        let n = Numerics { model, ..small() };
        check(
            &format!("SLS, p0 = {ratio:.0e} p*, {model:?}"),
            &problem(m.clone(), h0, ratio * ps, 0.16, n),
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
        let r = check(
            &format!(
                "SLS, slope k h0 = {slope}, p0 = 0.3 p*, finite strain, {epw} elements / 16 steps per wavelength"
            ),
            &problem(m.clone(), h0, p0, 0.16, n),
        );
        if slope > 1.0 {
            steep.push(r.expect("slope 1.3 solved"));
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
        check(
            &format!("SLS, p0 = 0.4 p*, {epw} elements / {spw} steps per wavelength"),
            &problem(m.clone(), h0, p0, 0.16, n),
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
    check(
        "spectrum 1e-6..1e4 s, hold 1e8 s, p0 = 0.5 p*",
        &problem(m, h0, p0, 1.0e-3, n),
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Random valid scenes (`K/G_eq` from 100 to 1e5, slopes up to 0.4; see `docs/stability.md`
/// for the steep quasi-static full-contact cases outside it): no panic, no NaN, `0 <= A/A0 <= 1`,
/// `mu_hys >= 0` (to within 1 % of its natural scale), or a clean
    /// `SolverError`.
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
        match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
            Ok(r) => {
                // the natural scale of mu: (k h0)^2 |E*(k v)| / (4 p0), the exact full-contact
                // value at a loss tangent of 1; at 8 elements per wavelength the homogenised
                // F_x may come out below zero by its discretisation error where the true mu is
                // far smaller (nearly elastic cases), never by 1 % of this scale
                let k = 2.0 * PI / LAMBDA;
                let h0 = slope / k;
                let es = p.material.plane_strain_modulus(k * p.velocity, 20.0).norm();
                let scale = (k * h0).powi(2) * es / (4.0 * p.pressure);
                prop_assert!(r.mu_hys.is_finite() && r.mu_hys >= -0.01 * scale, "scale {scale:e}: mu_hys {} mu_energy {} periods {:?} A {}", r.mu_hys, r.mu_energy, r.period_mu, r.contact_area_ratio);
                prop_assert!(r.mu_energy.is_finite() && r.mu_energy >= 0.0);
                prop_assert!((0.0..=1.0).contains(&r.contact_area_ratio));
            }
            Err(e) => prop_assert!(
                matches!(e, SolverError::NotConverged { .. } | SolverError::Linear(_)),
                "unexpected error {e}"
            ),
        }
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
