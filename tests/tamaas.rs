//! The FE elastic contact area of the 1024-point rough line against the `tamaas`
//! boundary-element package (issue 3): within 3 % at one partial-contact load. When `python3`
//! with `tamaas` is not importable: failed if `CI` is set (`.ci/run` installs tamaas and sets
//! it), skipped with a message otherwise.
//! No timing assertion: `examples/bench_tamaas.rs` measures the times for the README.

mod common;

use common::tamaas::{
    TamaasError, elastic_rubber, fe_area, fe_numerics, rough_line, tamaas_areas, young_poisson,
};
use rfx::solver::ElasticSolver;
use rfx::surface::stats::rms_slope;

#[test]
fn contact_area_matches_tamaas() {
    let profile = rough_line();
    assert_eq!(profile.points(), common::tamaas::POINTS);
    let material = elastic_rubber();
    let (e, nu, estar) = young_poisson(&material);
    let slope = rms_slope(&profile.z, profile.dx);
    assert!((0.1..=0.2).contains(&slope), "rms slope {slope}");
    // A/A0 about 13 %
    let p0 = 0.05 * estar * slope;
    let tm = match tamaas_areas(&profile, e, nu, &[p0], 1) {
        Ok(t) => t,
        Err(TamaasError::NotInstalled(why)) => {
            common::input_missing(&format!("tamaas not installed ({why})"));
            return;
        }
        Err(TamaasError::Failed(why)) => panic!("tamaas failed: {why}"),
    };
    // the default (condensed) FE, and the full FE system with a coarser vertical grading and a
    // one-step ramp to keep the test short (the benchmark table shows the full FE with the
    // default numerics)
    let mut full = fe_numerics();
    full.small_strain_solver = Some(ElasticSolver::Full);
    full.grading = Some(1.3);
    full.ramp_steps = Some(1);
    for numerics in [fe_numerics(), full] {
        let fe = fe_area(&profile, &material, p0, &numerics).expect("FE solve");
        let diff = fe.area / tm[0].area - 1.0;
        println!(
            "{:?}: p0/E* = {:.3e}: A/A0 FE {:.4} (node count {:.4}), tamaas {:.4}, difference {:+.2} %, FE {:.3} s, tamaas {:.4} s",
            numerics.small_strain_solver(),
            p0 / estar,
            fe.area,
            fe.node_area,
            tm[0].area,
            100.0 * diff,
            fe.seconds,
            tm[0].seconds
        );
        assert!(
            diff.abs() <= 0.03,
            "{:?}: FE A/A0 {} against tamaas {}: {:+.2} %",
            numerics.small_strain_solver(),
            fe.area,
            tm[0].area,
            100.0 * diff
        );
    }
}
