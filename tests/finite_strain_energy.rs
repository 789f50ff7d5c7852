//! The energy check of the finite-strain time-stepped solver on a rough window at large local
//! strain: `mu_energy` (the branches' stress power at the Gauss points over a sliding period,
//! `solver::transient::observe::BulkState`) meets `mu_hys` (the road's work) as the time step
//! falls, and its gap is of the order of the time step's own error of `mu_hys`.
mod common;

use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

/// Four modes of 4, 2, 4/3 and 1 mm with fixed phases over a 4 mm window.
fn rough(rms_slope: f64) -> Profile {
    let l = 4.0e-3;
    let n = 256;
    let phase = [0.3, 2.1, 4.0, 5.2];
    let raw: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 * l / n as f64;
            (1..=4)
                .map(|k| (k as f64).powf(-1.8) * (2.0 * PI * k as f64 * x / l + phase[k - 1]).cos())
                .sum()
        })
        .collect();
    let dx = l / n as f64;
    let s = (0..n)
        .map(|i| ((raw[(i + 1) % n] - raw[i]) / dx).powi(2))
        .sum::<f64>()
        / n as f64;
    let c = rms_slope / s.sqrt();
    Profile {
        dx,
        z: raw.iter().map(|z| c * z).collect(),
        x0: 0.0,
        dropouts: 0,
        source: "four modes".into(),
    }
}

fn run(spw: usize, p0: f64) -> rfx::solver::MicroResult {
    solve(
        &problem(spw, p0, false),
        &mut |_| {},
        &AtomicBool::new(false),
    )
    .expect("the run")
}

fn problem(spw: usize, p0: f64, refine_steps: bool) -> MicroProblem {
    MicroProblem {
        profile: rough(0.6),
        material: common::sls(),
        temperature: 20.0,
        pressure: p0,
        velocity: 0.16,
        shortest_wavelength: 1.0e-3,
        local_law: None,
        numerics: Numerics {
            model: Model::FiniteStrain,
            elements_per_wavelength: Some(16),
            steps_per_wavelength: Some(spw),
            refine_steps,
            ..Numerics::default()
        },
    }
}

/// At 1 MPa (local pressures to 7 MPa on the SLS, whose `|G*|` is about 5 MPa at the sliding
/// frequency) and 12, 24, 48 steps per shortest wavelength. Measured: gaps -2.14e-2, -5.07e-3,
/// -9.5e-4 (negative: the road's work holds the backward-Euler step's own dissipation), against
/// `mu_hys` changes to the finest of -1.27e-2, -2.8e-3. The push-forward rate that the check
/// took before (`constitutive::dissipation`) gave +6.3e-2, +5.5e-2, +5.3e-2: a bias of the
/// formula at large strain, flat in the time step.
#[test]
fn energy_gap_closes_with_the_time_step_at_large_strain() {
    let rows: Vec<_> = [12, 24, 48]
        .into_iter()
        .map(|spw| {
            let r = run(spw, 1.0e6);
            println!(
                "{spw} steps per wavelength: mu_hys {:.5e} mu_energy {:.5e} gap {:+.3e} A/A0 {:.4} periodic error {:.2e}, {:.2} s",
                r.mu_hys,
                r.mu_energy,
                r.mu_energy / r.mu_hys - 1.0,
                r.contact_area_ratio,
                r.periodic_error,
                r.stats.wall_seconds
            );
            assert!(r.periodic_error < 1e-3, "periodic error {}", r.periodic_error);
            r
        })
        .collect();
    let gaps: Vec<f64> = rows.iter().map(|r| r.mu_energy / r.mu_hys - 1.0).collect();
    for k in 1..gaps.len() {
        assert!(
            gaps[k].abs() < 0.5 * gaps[k - 1].abs(),
            "the energy gap must close with the time step: {gaps:?}"
        );
    }
    assert!(gaps[2].abs() < 5e-3, "gap at 48 steps: {gaps:?}");
    // the gap is an error indicator of the time step: not below half of the change of mu_hys
    // to the finest run
    let finest = rows[2].mu_hys;
    for (r, g) in rows.iter().zip(&gaps).take(2) {
        let change = r.mu_hys / finest - 1.0;
        assert!(
            g.abs() >= 0.5 * change.abs(),
            "gap {g:+.3e} understates the change {change:+.3e}"
        );
    }
}

/// On the rough-window default step (`Numerics::refine_steps`) a run whose energy gap exceeds
/// 5 % is repeated with twice the steps: at 0.2 MPa the 12-step run's gap is -5.1 % (`mu_hys`
/// 3.8 % below the 48-step value), the 24-step run's -1.7 %; the refined result is the 24-step
/// run itself, its wall time the sum of both.
#[test]
fn a_default_step_is_refined_where_the_gap_asks() {
    let cancel = AtomicBool::new(false);
    let coarse = solve(&problem(12, 2.0e5, false), &mut |_| {}, &cancel).expect("12 steps");
    let direct = solve(&problem(24, 2.0e5, false), &mut |_| {}, &cancel).expect("24 steps");
    let mut repeated_at = Vec::new();
    let refined = solve(
        &problem(12, 2.0e5, true),
        &mut |p| repeated_at.push(p.repeated_at),
        &cancel,
    )
    .expect("refined");
    // the repetition's progress reports say that they are one, with its step
    assert!(repeated_at.contains(&None) && repeated_at.contains(&Some(24)));
    assert!(repeated_at.iter().all(|r| matches!(r, None | Some(24))));
    let gap = |r: &rfx::solver::MicroResult| r.mu_energy / r.mu_hys - 1.0;
    println!(
        "12 steps: mu_hys {:.5e} gap {:+.3e}; 24 steps: {:.5e} gap {:+.3e}; refined: {:.5e} gap {:+.3e}, {} steps, {:.2} s",
        coarse.mu_hys,
        gap(&coarse),
        direct.mu_hys,
        gap(&direct),
        refined.mu_hys,
        gap(&refined),
        refined.stats.steps,
        refined.stats.wall_seconds
    );
    assert!(
        gap(&coarse).abs() > 0.05,
        "the 12-step gap {}",
        gap(&coarse)
    );
    assert!(
        gap(&direct).abs() < 0.05,
        "the 24-step gap {}",
        gap(&direct)
    );
    assert_eq!(refined.mu_hys, direct.mu_hys);
    assert_eq!(refined.mu_energy, direct.mu_energy);
    assert_eq!(refined.stats.steps, direct.stats.steps);
    assert!(refined.stats.wall_seconds > direct.stats.wall_seconds);
    // a gap within 5 % is left alone
    let fine = solve(&problem(24, 2.0e5, true), &mut |_| {}, &cancel).expect("24, refinable");
    assert_eq!(fine.stats.steps, direct.stats.steps);
}

/// A repetition of the refinement that runs past its time limit (`Numerics::repetition_time`
/// times the run it repeats; here 0, so it is stopped at once) is stopped: the 12-step run is the
/// result, with a warning that names the repetition and the figures, and its wall time counts
/// the stopped repetition.
#[test]
fn a_repetition_over_its_time_is_stopped_and_the_run_it_repeats_stands() {
    let cancel = AtomicBool::new(false);
    let coarse = solve(&problem(12, 2.0e5, false), &mut |_| {}, &cancel).expect("12 steps");
    let mut p = problem(12, 2.0e5, true);
    p.numerics.repetition_time = Some(0.0);
    let r = solve(&p, &mut |_| {}, &cancel).expect("the 12-step run stands");
    assert_eq!(r.mu_hys, coarse.mu_hys);
    assert_eq!(r.mu_energy, coarse.mu_energy);
    assert_eq!(r.stats.steps, coarse.stats.steps);
    let w = r
        .diagnostics
        .warnings
        .iter()
        .find(|w| w.contains("its repetition at 24 steps was stopped"))
        .unwrap_or_else(|| panic!("no warning of the stopped repetition: {:?}", r.diagnostics));
    assert!(
        w.contains("steps_per_wavelength = 24") && w.contains("run at 12 steps"),
        "{w}"
    );
    assert_eq!(r.diagnostics.status, rfx::results::Status::Warning);
    // a cancel is not a time limit: the run is cancelled
    let cancelled = AtomicBool::new(true);
    assert!(matches!(
        solve(&p, &mut |_| {}, &cancelled),
        Err(rfx::solver::SolverError::Cancelled)
    ));
}
