//! The two-scale chain on a measured road: CAPTIF station 0 (chip seal), filled SBR, dry and
//! wet, default numerics. Needs `../shared/surfaces/captif_station_0.dat` (without it: fails when
//! `CI` is set, skips with a message otherwise).

use std::path::Path;
use std::sync::atomic::AtomicBool;

mod common;

use rfx::multiscale::Chain;
use rfx::scene::Scene;
use rfx::sweep::adhesive_friction;

const PROFILE: &str = "../shared/surfaces/captif_station_0.dat";

fn scene(wet: bool) -> Scene {
    // own parameters: a 2 cm window, macro band 20..5 mm, micro band 5..2.5 mm
    let text = format!(
        r#"
[surface]
kind = "file"
path = "{PROFILE}"
window = [0.1, 0.02]

[scales]
cutoffs = [5.0e-3]
shortest_wavelength = 2.5e-3

[material]
preset = "filled_sbr"

[conditions]
pressure = 3.0e5
velocities = [1.0e-3, 1.0e-1]
temperature = 20.0
wet = {wet}
"#
    );
    Scene::from_toml(&text, Path::new("captif_test.toml")).unwrap()
}

/// `mu_total = mu_hys + mu_adh` with `mu_adh = tau(v) (A/A0) / p0` dry and 0 wet; below the
/// compound's loss peak (all road frequencies here are far below `1 / tau_HN = 1e7 1/s`) the
/// hysteresis rises with velocity and the stiffer rubber touches less (`A/A0` falls).
#[test]
fn captif_two_scales_dry_and_wet() {
    if !Path::new(PROFILE).exists() {
        common::input_missing(&format!(
            "{PROFILE} is missing (the shared data folder is not next to the crate)"
        ));
        return;
    }
    let dry = scene(false);
    let wet = scene(true);
    let chain = Chain::new(&dry).unwrap();
    assert_eq!(chain.windows.len(), 2);
    let cancel = AtomicBool::new(false);
    let mut rows = Vec::new();
    for &v in &dry.conditions.velocities {
        // the hysteresis problem is the same dry and wet (water only removes adhesion)
        let r = chain.solve_velocity_sync(v, &|_, _| {}, &cancel).unwrap();
        let (adh_dry, tau) = adhesive_friction(&dry, v, r.contact_area_ratio);
        let (adh_wet, _) = adhesive_friction(&wet, v, r.contact_area_ratio);
        println!(
            "v = {v:.0e} m/s: mu_hys {:.5}, mu_energy {:.5}, A/A0 {:.5}, tau {tau:.4e} Pa, \
             mu_adh dry {adh_dry:.5}, mu_total dry {:.5}, wet {:.5}",
            r.mu_hys,
            r.mu_energy,
            r.contact_area_ratio,
            r.mu_hys + adh_dry,
            r.mu_hys + adh_wet
        );
        common::print_scales(&r);
        assert_eq!(adh_wet, 0.0);
        let expected = tau * r.contact_area_ratio / dry.conditions.pressure;
        assert!((adh_dry - expected).abs() <= 1e-12 * expected);
        assert!(adh_dry > 0.0);
        // the energy check with the frictional work of the micro table
        assert!((r.mu_energy / r.mu_hys - 1.0).abs() < 0.08);
        // A/A0 at the finest resolution is the product through the scales (the micro band of
        // this window, end-matched, is in full contact at these pressures: a = 1)
        assert!(r.contact_area_ratio <= r.scales[0].contact_area_ratio * (1.0 + 1e-12));
        rows.push((r.mu_hys, r.contact_area_ratio));
    }
    assert!(
        rows[1].0 > rows[0].0,
        "mu_hys must rise with velocity: {rows:?}"
    );
    assert!(
        rows[1].1 < rows[0].1,
        "A/A0 must fall with velocity: {rows:?}"
    );
}

/// The shipped three-scale scene (down to 0.225 mm, small strain, steady state) on the same
/// window: each added scale multiplies into `A/A0` and adds hysteresis, and `mu_total` is the sum.
#[test]
fn captif_three_scales_resolve_the_micro_texture() {
    if !Path::new(PROFILE).exists() {
        common::input_missing(&format!(
            "{PROFILE} is missing (the shared data folder is not next to the crate)"
        ));
        return;
    }
    let three = Scene::load(Path::new("assets/scenes/captif_three_scale.toml")).unwrap();
    let two = Scene::load(Path::new("assets/scenes/captif_two_scale.toml")).unwrap();
    let cancel = AtomicBool::new(false);
    let v = 1.0e-2;
    let r3 = Chain::new(&three)
        .unwrap()
        .solve_velocity_sync(v, &|_, _| {}, &cancel)
        .unwrap();
    let r2 = Chain::new(&two)
        .unwrap()
        .solve_velocity_sync(v, &|_, _| {}, &cancel)
        .unwrap();
    println!(
        "three scales: mu_hys {:.4e}, A/A0 {:.4}; two scales: mu_hys {:.4e}, A/A0 {:.4}",
        r3.mu_hys, r3.contact_area_ratio, r2.mu_hys, r2.contact_area_ratio
    );
    assert_eq!(r3.scales.len(), 3);
    assert!(
        r3.mu_hys > 5.0 * r2.mu_hys,
        "the micro-texture adds hysteresis"
    );
    assert!(r3.contact_area_ratio < 0.5 * r2.contact_area_ratio);
    // the product through the scales: below every scale's own ratio
    for s in &r3.scales {
        assert!(r3.contact_area_ratio < s.contact_area_ratio);
    }
    assert!((r3.mu_energy / r3.mu_hys - 1.0).abs() < 0.01);
    let (adh, _) = adhesive_friction(&three, v, r3.contact_area_ratio);
    assert!(adh > 0.0);
}
