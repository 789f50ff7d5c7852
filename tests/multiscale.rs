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
        // the table ran with finite strain, within its time budget
        assert!(
            !r.diagnostics
                .warnings
                .iter()
                .any(|w| w.contains("table_time_budget")),
            "{:?}",
            r.diagnostics.warnings
        );
    }
}

/// A finite-strain table over `numerics.table_time_budget` (0 here: at once) is solved by the
/// small-strain steady solver instead, and the result says so: its table points are exactly
/// the steady runs of the small-strain scene's window at the same pressures, the chain still
/// matches the exact sum (the problem is linear), and the warning names the scale and the key.
#[test]
fn table_over_its_time_budget_is_solved_steady_and_says_so() {
    let mut scene = Scene::load(Path::new("assets/scenes/two_sinusoids.toml")).unwrap();
    assert!(!rfx::solver::steady::solves(&scene.numerics));
    scene.numerics.table_time_budget = Some(0.0);
    let mut small = scene.clone();
    small.numerics.model = rfx::solver::Model::SmallStrain;
    let chain = Chain::new(&scene).unwrap();
    let small_chain = Chain::new(&small).unwrap();
    let theory = theory_points(&scene).unwrap();
    let cancel = AtomicBool::new(false);
    let t = &theory[0];
    let exact = t.mu_exact.expect("the scene is in full contact");
    let r = chain
        .solve_velocity_sync(t.velocity, &|_, _| {}, &cancel)
        .unwrap();
    common::print_scales(&r);
    let d = &r.diagnostics;
    println!("{:?}", d.warnings);
    let note = d
        .warnings
        .iter()
        .find(|w| w.contains("table_time_budget"))
        .expect("the fallback is reported");
    assert!(
        note.starts_with("scale 1: solved with the small-strain model"),
        "{note}"
    );
    assert_ne!(d.status.as_str(), "not_converged");
    assert_eq!(r.scales[0].model, rfx::solver::Model::FiniteStrain);
    assert_eq!(r.scales[1].model, rfx::solver::Model::SmallStrain);
    let err = r.mu_hys / exact - 1.0;
    assert!(
        err.abs() < 0.02,
        "mu {} against the exact {exact}",
        r.mu_hys
    );
    // every table point is the small-strain window's steady run at its pressure
    let w = &small_chain.windows[1];
    assert!(rfx::solver::steady::solves(&w.numerics));
    assert!(!r.scales[1].table.is_empty());
    for p in &r.scales[1].table {
        let problem = rfx::solver::MicroProblem {
            profile: w.profile.clone(),
            material: scene.material.clone(),
            temperature: scene.conditions.temperature,
            pressure: p.pressure,
            velocity: t.velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics: w.numerics.clone(),
            local_law: None,
        };
        let direct = rfx::solver::solve(&problem, &mut |_| {}, &cancel).unwrap();
        assert!(
            (p.mu_hys / direct.mu_hys - 1.0).abs() < 1e-9,
            "p = {}: table {} against the steady run {}",
            p.pressure,
            p.mu_hys,
            direct.mu_hys
        );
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

/// The error estimate of a chain at a fixed resolution is the whole chain's: every scale's check
/// level (half the elements) runs with the finer scales' tables of their own check levels, so
/// the point's `discretisation_error` must agree with the two-level estimate from two separate
/// runs of the whole scene, at `n` and at `n / 2` elements per shortest wavelength (the same
/// order 1.5 as `solver::resolution`). The separate run at `n / 2` chooses its own table
/// pressures and ranges, so the two agree to the tables' interpolation, not exactly (on this
/// scene: 8.21 % against 8.16 % when measured, before the continued windows took 400 columns
/// instead of 403). The largest of the runs' own estimates, the point's figure before, was
/// 18 % here, against a true error of 3.6 % (README, "The default scene's error
/// estimate against a fine reference").
#[test]
fn chain_error_estimate_is_the_whole_chain_at_half_the_elements() {
    let mut scene = Scene::load(Path::new("assets/scenes/default.toml")).unwrap();
    scene.conditions.velocities = vec![1e-2];
    let n = scene
        .numerics
        .elements_per_wavelength
        .expect("the default scene fixes its resolution");
    let run = |scene: &Scene| {
        let chain = Chain::new(scene).unwrap();
        chain
            .solve_velocity(1e-2, &mut |_, _| {}, &AtomicBool::new(false))
            .unwrap()
    };
    let fine = run(&scene);
    let mut half = scene.clone();
    half.numerics.elements_per_wavelength = Some(n / 2);
    let coarse = run(&half);
    let r = 2f64.powf(1.5) - 1.0;
    let mu = (fine.mu_hys - coarse.mu_hys).abs() / r / fine.mu_hys;
    let area =
        (fine.contact_area_ratio - coarse.contact_area_ratio).abs() / r / fine.contact_area_ratio;
    let separate = mu.max(area);
    let reported = fine
        .diagnostics
        .discretisation_error
        .expect("a fixed resolution carries its estimate");
    println!("reported {reported:.4}, from two separate runs {separate:.4}");
    assert!(
        (reported / separate - 1.0).abs() < 0.1,
        "reported {reported} against {separate} from the chains at {n} and {}",
        n / 2
    );
}
