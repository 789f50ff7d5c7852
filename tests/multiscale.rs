//! The scale chain against exact results, default numerics.

use std::path::Path;
use std::sync::atomic::AtomicBool;

mod common;

use rfx::multiscale::Chain;
use rfx::scene::Scene;
use rfx::sweep::theory_points;

/// Two sinusoids (2 mm and 0.1 mm, ratio 20) in full contact run as two scales: the macro
/// scale slides with the micro scale's table `mu(p)` as its local friction law, and the chain's
/// friction matches the exact sum of the two single-sinusoid results (linear small-strain
/// problem in full contact) within 2 %. The energy check includes the frictional work, and
/// both scales stay in full contact (`A/A0 = 1` through the chain).
#[test]
fn two_sinusoids_as_two_scales_match_the_exact_sum() {
    let scene = Scene::load(Path::new("assets/scenes/two_sinusoids.toml")).unwrap();
    let chain = Chain::new(&scene).unwrap();
    assert_eq!(chain.windows.len(), 2);
    let theory = theory_points(&scene).unwrap();
    let cancel = AtomicBool::new(false);
    // the first velocity (the scene's second runs in the bench and the docs)
    for t in theory.iter().take(1) {
        let exact = t.mu_exact.expect("the scene is in full contact");
        let r = chain
            .solve_velocity_sync(t.velocity, &|_, _| {}, &cancel)
            .unwrap();
        let err = r.mu_hys / exact - 1.0;
        println!(
            "v = {} m/s: mu = {:.5e}, exact sum {exact:.5e} ({err:+.2e}); mu_energy {:.5e}; A/A0 {:.6}",
            t.velocity, r.mu_hys, r.mu_energy, r.contact_area_ratio
        );
        common::print_scales(&r);
        assert!(
            err.abs() < 0.02,
            "two-scale mu {} vs exact {exact}",
            r.mu_hys
        );
        assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 0.01);
        assert!(r.contact_area_ratio > 0.999);
        assert_eq!(r.scales.len(), 2);
        // the micro table is a power law 1/p in full contact: three points suffice
        assert!(r.scales[1].runs <= 5);
    }
}

/// The same check with the small-strain model, whose scales are solved for their steady state
/// (`solver::steady`: the micro table frictionless, the macro scale with the table as its
/// local law): the chain matches the exact sum at both velocities.
#[test]
fn two_sinusoids_as_two_steady_scales_match_the_exact_sum() {
    let mut scene = Scene::load(Path::new("assets/scenes/two_sinusoids.toml")).unwrap();
    scene.numerics.model = rfx::solver::Model::SmallStrain;
    assert!(rfx::solver::steady::solves(&scene.numerics));
    let chain = Chain::new(&scene).unwrap();
    let theory = theory_points(&scene).unwrap();
    let cancel = AtomicBool::new(false);
    for t in &theory {
        let exact = t.mu_exact.expect("the scene is in full contact");
        let r = chain
            .solve_velocity_sync(t.velocity, &|_, _| {}, &cancel)
            .unwrap();
        let err = r.mu_hys / exact - 1.0;
        println!(
            "steady, v = {} m/s: mu = {:.5e}, exact sum {exact:.5e} ({err:+.2e}); mu_energy {:.5e}; A/A0 {:.6}; micro runs {}",
            t.velocity, r.mu_hys, r.mu_energy, r.contact_area_ratio, r.scales[1].runs
        );
        assert!(err.abs() < 0.02);
        assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 0.01);
        assert!(r.contact_area_ratio > 0.999);
    }
}
