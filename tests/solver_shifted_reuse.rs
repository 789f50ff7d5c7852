//! Regression test of the shifted factorisation reuse while sliding (`Solver::stale_solve` in
//! `src/solver/micro.rs`): when the sliding predictor shifts the state by whole node columns,
//! the last factorisation is applied in the shifted numbering instead of being refactorised.
//!
//! Checks, on a viscoelastic sinusoid in partial contact (the contact zone moves with the road,
//! so the active set changes at every step):
//! * the result is that of a Newton that refactorises the exact tangent at every iteration
//!   (`jacobian_reuse = false`), to the Newton tolerance: the shifted solve only changes the
//!   iteration path;
//! * the reuse is effective: the sliding periods after the first cost fewer factorisations than
//!   steps (measured: 33 in 48 steps; with the shift disabled 75, as every step's moved active
//!   set forces a refactorisation).
//!
//! Both runs use the Newton tolerance of rough windows (`1e-5`, see
//! `rfx::multiscale::ROUGH_NEWTON_TOLERANCE`), where the reuse matters.

mod common;

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::solver::{MicroProblem, Numerics, solve};
use rfx::surface::Profile;

const LAMBDA: f64 = 1.0e-3;

fn problem(reuse: bool, periods: usize) -> MicroProblem {
    let m = common::sls();
    let tau = m.branches[0].relaxation_time;
    let h0 = 20.0e-6;
    // a third of the relaxed full-contact pressure: partial contact at any frequency
    let p_star = PI * m.plane_strain_modulus(0.0, 20.0).re * h0 / LAMBDA;
    MicroProblem {
        profile: Profile::sinusoid(h0, LAMBDA, 128),
        material: m,
        temperature: 20.0,
        pressure: p_star / 3.0,
        // the loss peak of the branch, k v tau = 1
        velocity: LAMBDA / (2.0 * PI * tau),
        shortest_wavelength: LAMBDA,
        local_law: None,
        numerics: Numerics {
            // 16 steps and 32 columns per wavelength: every step shifts by 2 whole columns
            elements_per_wavelength: Some(32),
            steps_per_wavelength: Some(16),
            sliding_periods: Some(periods),
            jacobian_reuse: Some(reuse),
            newton_tolerance: Some(1e-5),
            ..Numerics::default()
        },
    }
}

#[test]
fn shifted_reuse_matches_the_exact_newton_with_fewer_factorisations() {
    let cancel = AtomicBool::new(false);
    let reuse = solve(&problem(true, 4), &mut |_| {}, &cancel).expect("reuse run");
    let exact = solve(&problem(false, 4), &mut |_| {}, &cancel).expect("exact-Newton run");
    let one = solve(&problem(true, 1), &mut |_| {}, &cancel).expect("one-period run");
    // factorisations of the sliding periods after the first, per step
    let later_steps = (reuse.period_mu.len() - 1) * 16;
    let later = reuse.stats.factorisations - one.stats.factorisations;
    println!(
        "reuse: mu {:.9e} A {:.6} factorisations {} ({later} in the {later_steps} steps after \
         the first period); exact Newton: mu {:.9e} A {:.6} factorisations {}",
        reuse.mu_hys,
        reuse.contact_area_ratio,
        reuse.stats.factorisations,
        exact.mu_hys,
        exact.contact_area_ratio,
        exact.stats.factorisations
    );
    assert!(
        reuse.contact_area_ratio > 0.05 && reuse.contact_area_ratio < 0.95,
        "partial contact expected, A/A0 = {}",
        reuse.contact_area_ratio
    );
    assert_eq!(reuse.period_mu.len(), exact.period_mu.len());
    assert!(
        later_steps >= 32,
        "{later_steps} steps after the first period"
    );
    let rel = (reuse.mu_hys - exact.mu_hys).abs() / exact.mu_hys;
    assert!(rel < 1e-6, "mu_hys differs by {rel:.3e}");
    assert!((reuse.contact_area_ratio - exact.contact_area_ratio).abs() < 1e-6);
    assert!(
        later < later_steps,
        "{later} factorisations in {later_steps} sliding steps: the shifted reuse is not effective"
    );
}
