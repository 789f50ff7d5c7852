//! The README's headline tables, locked: the default scene ("The default scene"), the
//! two-scale fine asphalt ("Speed of the two-scale fine asphalt scene"), the three compounds
//! on CAPTIF station 0 (the CAPTIF presets table) and the three measured scales there ("Down to
//! the laser's resolution"). Each point's `mu_hys` must stay within [`MU_TOLERANCE`] and its
//! `A/A0` within [`AREA_TOLERANCE`] of the printed value, and carry no `not_converged`: a change
//! of the numbers is a change of the README. (The printed values have 4 to 5 digits; the
//! tolerances leave room for floating-point differences between machines, not for a change of
//! method.) The CAPTIF table needs `../shared/surfaces/captif_station_0.dat` (without it: fails
//! when `CI` is set, skips with a message otherwise).

use std::path::Path;
use std::sync::atomic::AtomicBool;

mod common;

use rfx::results::Status;
use rfx::scene::Scene;
use rfx::sweep::{RunOutcome, run_scene};

/// Relative tolerance on `mu_hys` against the README's printed value.
const MU_TOLERANCE: f64 = 2e-3;

/// Relative tolerance on `A/A0` against the README's printed value (printed to 3 or 4 digits).
const AREA_TOLERANCE: f64 = 3e-3;

fn run(scene: &Scene) -> RunOutcome {
    run_scene(scene, None, &|_| {}, &AtomicBool::new(false)).expect("the scene runs")
}

/// `(v, mu_hys, A/A0)` as printed.
type Row = (f64, f64, f64);

/// Checks the rows of a table.
fn check(what: &str, outcome: &RunOutcome, rows: &[Row]) {
    assert_eq!(outcome.results.len(), rows.len(), "{what}: points");
    for (r, &(v, mu, area)) in outcome.results.iter().zip(rows) {
        assert!(
            (r.velocity / v - 1.0).abs() < 1e-12,
            "{what}: velocity order"
        );
        println!(
            "{what}, v = {v:.0e}: mu_hys {:.4e} (README {mu:.4e}), A/A0 {:.4} (README {area}), {}",
            r.mu_hys,
            r.contact_area_ratio,
            r.diagnostics.status.as_str()
        );
        assert!(
            (r.mu_hys / mu - 1.0).abs() < MU_TOLERANCE,
            "{what}, v = {v:e}: mu_hys {} against the README's {mu}",
            r.mu_hys
        );
        assert!(
            (r.contact_area_ratio / area - 1.0).abs() < AREA_TOLERANCE,
            "{what}, v = {v:e}: A/A0 {} against the README's {area}",
            r.contact_area_ratio
        );
        assert_ne!(
            r.diagnostics.status,
            Status::NotConverged,
            "{what}, v = {v:e}: {:?}",
            r.diagnostics.warnings
        );
    }
}

/// README, "Speed of the two-scale fine asphalt scene" (`bench_multiscale --
/// assets/scenes/fine_asphalt_two_scale.toml`).
#[test]
fn fine_asphalt_two_scale_table() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/fine_asphalt_two_scale.toml");
    let scene = Scene::load(&path).expect("the two-scale scene loads");
    let out = run(&scene);
    check(
        "fine asphalt, two scales",
        &out,
        &[
            (1e-4, 1.0214e-2, 0.1050),
            (1e-3, 2.7709e-2, 0.1007),
            (1e-2, 7.0231e-2, 0.0902),
            (1e-1, 1.5080e-1, 0.0687),
            (1e0, 2.4096e-1, 0.0398),
        ],
    );
    // its tables meet numerics.table_tolerance (2 %), and the whole band is solved beside the
    // chain: every point carries its coupling error
    for r in &out.results {
        let e = r
            .diagnostics
            .table_error
            .expect("two scales: a table error");
        assert!(e <= 0.02, "v = {}: table error {e}", r.velocity);
        assert!(r.diagnostics.coupling_error.is_some());
    }
}

/// README, "The default scene" (`bench_multiscale`): measured in two scales, continued to
/// 10 um, 16 elements per shortest wavelength.
#[test]
fn default_scene_table() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.toml");
    let scene = Scene::load(&path).expect("the default scene loads");
    let out = run(&scene);
    check(
        "default scene",
        &out,
        &[
            (1e-4, 2.0222e-1, 2.229e-2),
            (1e-3, 4.7061e-1, 1.751e-2),
            (1e-2, 8.8514e-1, 1.056e-2),
            (1e-1, 1.3044e0, 4.831e-3),
            (1e0, 1.5444e0, 1.913e-3),
        ],
    );
    // the fixed 16 elements carry their error estimate, the whole chain's at 8 against 16
    // (README: 1.26 to 3.11 times the true error against the same scene at 64 elements)
    let printed = [5.46e-2, 5.81e-2, 7.98e-2, 1.361e-1, 1.464e-1];
    for (r, e) in out.results.iter().zip(printed) {
        let d = r
            .diagnostics
            .discretisation_error
            .expect("a fixed resolution carries its estimate");
        assert!(
            (d / e - 1.0).abs() < 0.02,
            "v = {}: discretisation_error {d} against the README's {e}",
            r.velocity
        );
    }
}

/// README, "Three compounds on CAPTIF station 0" (`captif_presets`: the FE columns).
#[test]
fn captif_presets_table() {
    if common::captif_station("captif_station_0.dat").is_none() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("assets/scenes/captif_two_scale.toml");
    let text = std::fs::read_to_string(&path).expect("the CAPTIF scene");
    let table: [(&str, [Row; 4]); 3] = [
        (
            "soft_tread",
            [
                (1e-4, 4.652e-5, 1.000),
                (1e-3, 1.474e-4, 1.000),
                (1e-2, 4.652e-4, 1.000),
                (1e-1, 1.473e-3, 0.999),
            ],
        ),
        (
            "filled_sbr",
            [
                (1e-4, 4.109e-4, 0.816),
                (1e-3, 1.150e-3, 0.805),
                (1e-2, 3.133e-3, 0.775),
                (1e-1, 8.026e-3, 0.699),
            ],
        ),
        (
            "high_tg_tread",
            [
                (1e-4, 5.458e-3, 0.560),
                (1e-3, 1.087e-2, 0.497),
                (1e-2, 1.670e-2, 0.369),
                (1e-1, 1.950e-2, 0.224),
            ],
        ),
    ];
    for (preset, rows) in table {
        // as `examples/captif_presets.rs` does
        let t = text.replace("preset = \"filled_sbr\"", &format!("preset = \"{preset}\""));
        let scene = Scene::from_toml(&t, &path).expect("the CAPTIF scene loads");
        check(preset, &run(&scene), &rows);
    }
}

/// README, "Down to the laser's resolution: three scales on CAPTIF station 0" (`rfx run
/// assets/scenes/captif_three_scale.toml`): the three measured scales down to 0.225 mm.
#[test]
fn captif_three_scale_table() {
    if common::captif_station("captif_station_0.dat").is_none() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("assets/scenes/captif_three_scale.toml");
    let scene = Scene::load(&path).expect("the three-scale scene loads");
    let out = run(&scene);
    check(
        "CAPTIF, three scales",
        &out,
        &[
            (1e-4, 1.499e-2, 0.2902),
            (1e-3, 3.823e-2, 0.2671),
            (1e-2, 8.365e-2, 0.2206),
            (1e-1, 1.418e-1, 0.1428),
        ],
    );
    // the finest scale is meshed at the laser's samples, short of numerics.tolerance: every
    // point says so
    for r in &out.results {
        assert!(
            r.diagnostics
                .warnings
                .iter()
                .any(|w| w.contains("resolution")),
            "v = {}: no resolution warning in {:?}",
            r.velocity,
            r.diagnostics.warnings
        );
    }
}
