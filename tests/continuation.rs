//! The self-affine continuation of a measured PSD below its shortest wavelength (issue 15):
//! scene keys, the fit, the continued windows, realisations, the theory on the continued
//! spectrum, and the warning that `mu_adh` is an upper bound where the roughness stops above
//! 10 um.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use rfx::multiscale::Chain;
use rfx::scene::Scene;
use rfx::surface::continuation::continued_bands;
use rfx::surface::psd;

/// A generated self-affine road line (H = 0.8, 2 cm, 4096 samples: dx = 4.9 um, roll-off
/// 5 mm) with `scales` and `extra` keys, filled SBR, small strain, one velocity.
fn scene(scales: &str, wet: bool) -> String {
    scene_seed(scales, wet, 11)
}

fn scene_seed(scales: &str, wet: bool, seed: u64) -> String {
    format!(
        "[surface]\nkind = \"self_affine\"\nhurst = 0.8\nrms = 1.0e-4\nlength = 0.02\npoints = 4096\n\
         roll_off = 5.0e-3\nseed = {seed}\n\
         [scales]\n{scales}\n\
         [material]\npreset = \"filled_sbr\"\n\
         [conditions]\npressure = 3.0e5\nvelocities = [1.0e-2]\ntemperature = 20.0\nwet = {wet}\n\
         [numerics]\nmodel = \"small_strain\"\nelements_per_wavelength = 16\n"
    )
}

fn load(text: &str) -> Result<Scene, String> {
    Scene::from_toml(text, Path::new("cont.toml")).map_err(|e| e.to_string())
}

#[test]
fn keys_are_validated() {
    let ok = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2e-4\nextend_to = 1e-5\nextend_hurst = 0.7\n\
         extend_seed = 3\nextend_realisations = 4",
        false,
    ))
    .unwrap();
    let e = ok.scales.extension.as_ref().unwrap();
    assert_eq!((e.seed, e.realisations, e.fit.hurst), (3, 4, 0.7));
    assert_eq!(e.bands, continued_bands(2e-4, 1e-5));
    for (bad, key) in [
        (
            "cutoffs = [5e-3]\nextend_hurst = 0.7",
            "scales.extend_hurst",
        ),
        ("cutoffs = [5e-3]\nextend_seed = 2", "scales.extend_seed"),
        ("extend_realisations = 2", "scales.extend_realisations"),
        (
            "shortest_wavelength = 2e-4\nextend_to = 3e-4",
            "scales.extend_to",
        ),
        ("extend_to = -1e-6", "scales.extend_to"),
        (
            "extend_to = 1e-6\nextend_hurst = 1.5",
            "scales.extend_hurst",
        ),
        (
            "extend_to = 1e-6\nextend_realisations = 0",
            "scales.extend_realisations",
        ),
        ("extend_too = 1e-6", "extend_too"),
    ] {
        let e = load(&scene(bad, false)).unwrap_err();
        assert!(e.contains(key) && e.contains("cont.toml"), "{bad}: {e}");
    }
    let sine = "[surface]\nkind = \"sinusoid\"\namplitude = 1e-6\nwavelength = 1e-4\n\
                [scales]\nextend_to = 1e-6\n\
                [material]\npreset = \"filled_sbr\"\n\
                [conditions]\npressure = 5e6\nvelocities = [1e-3]\ntemperature = 20.0\nwet = true\n";
    let e = load(sine).unwrap_err();
    assert!(
        e.contains("scales.extend_to") && e.contains("sinusoid"),
        "{e}"
    );
}

/// On a generated self-affine line the fit finds the generator's law (its PSD has no noise
/// and no scatter), and each continued window carries that law in its band: the continuation
/// joins the measured spectrum with no step.
#[test]
fn continuation_joins_the_measured_law() {
    let s = load(&scene(
        "cutoffs = [5e-3, 1e-3]\nshortest_wavelength = 2e-4\nextend_to = 8e-6",
        false,
    ))
    .unwrap();
    let e = s.scales.extension.as_ref().unwrap();
    println!("fit: {:?}", e.fit);
    assert!((e.fit.hurst - 0.8).abs() < 1e-6, "H {}", e.fit.hurst);
    let measured = psd(&s.profile);
    let k = measured
        .q
        .iter()
        .position(|&q| q >= 2.0 * std::f64::consts::PI / 2.5e-4)
        .unwrap();
    assert!((e.fit.c1(measured.q[k]) / measured.c1[k] - 1.0).abs() < 1e-6);
    let chain = Chain::new(&s).unwrap();
    assert_eq!(chain.windows.len(), 3 + e.bands.len());
    for (w, &(short, long)) in chain.windows[3..].iter().zip(&e.bands) {
        assert!(w.continued);
        assert_eq!((w.shortest_wavelength, w.longest_wavelength), (short, long));
        assert!((w.profile.len() - 4.0 * long).abs() < 1e-9 * long);
        let p = psd(&w.profile);
        for (&q, &c) in p.q.iter().zip(&p.c1) {
            let lambda = 2.0 * std::f64::consts::PI / q;
            if lambda >= short * (1.0 + 1e-9) && lambda < long * (1.0 - 1e-9) {
                assert!((c / e.fit.c1(q) - 1.0).abs() < 1e-6);
            }
        }
    }
    assert!(chain.windows[..3].iter().all(|w| !w.continued));
    // another realisation: other phases, the same spectrum
    let other = Chain::realisation(&s, 1).unwrap();
    let (a, b) = (&chain.windows[3].profile, &other.windows[3].profile);
    assert!(a.z != b.z);
    assert!((psd(a).rms_height() / psd(b).rms_height() - 1.0).abs() < 1e-9);
}

/// The analytic theory on the continued spectrum equals the theory on the same line resolved
/// down to `extend_to` (the continued law is the generator's): Persson's `mu` and `A/A0`
/// within 2 % (the continued part is a log grid, the resolved one the FFT comb), both with
/// the generator's `H` in the 2D form.
#[test]
fn theory_on_the_continued_spectrum() {
    let continued = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2e-4\nextend_to = 2e-5",
        false,
    ))
    .unwrap();
    let resolved = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2e-5",
        false,
    ))
    .unwrap();
    let measured_only = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2e-4",
        false,
    ))
    .unwrap();
    let c = rfx::sweep::theory_points(&continued).unwrap()[0];
    let band = rfx::theory::band(
        &psd(&resolved.profile),
        0.0,
        2.0 * std::f64::consts::PI / 2e-5,
    );
    let r = rfx::theory::theory_curve(
        &band,
        &resolved.material,
        3e5,
        20.0,
        &[1e-2],
        None,
        &rfx::theory::PerssonOptions { hurst: Some(0.8) },
    )
    .unwrap()[0];
    let m = rfx::sweep::theory_points(&measured_only).unwrap()[0];
    println!("continued {c:?}\nresolved {r:?}\nmeasured band only {m:?}");
    for (a, b) in [
        (c.mu_persson_1d, r.mu_persson_1d),
        (c.area_persson_1d, r.area_persson_1d),
        (c.mu_persson_2d, r.mu_persson_2d),
        (c.area_persson_2d, r.area_persson_2d),
    ] {
        assert!((a / b - 1.0).abs() < 0.02, "{a} against {b}");
    }
    // and the continuation matters: more hysteresis, less area than the measured band alone
    assert!(c.mu_persson_1d > 1.5 * m.mu_persson_1d);
    assert!(c.area_persson_1d < 0.8 * m.area_persson_1d);
}

/// The chain with a continued finest scale against the same line resolved down to that
/// wavelength (the same band layout), on three generated lines (seeds 11, 12, 13): the
/// continued scale is another realisation of the same spectrum, so the means of `mu_hys` and
/// `A/A0` over the three lines agree within 10 % (measured: +4 %, +1 %). A single resolved
/// line scatters by about 10 % around the mean (its window's band is a periodogram sample of
/// the law), the continued realisations, which differ in their phases only, by about 2 %.
#[test]
fn continued_scale_stands_in_for_the_resolved_one() {
    let cancel = AtomicBool::new(false);
    let (mut mc, mut mr) = ([0.0; 2], [0.0; 2]);
    for seed in [11, 12, 13] {
        let continued = load(&scene_seed(
            "cutoffs = [5e-3, 1e-3]\nshortest_wavelength = 2e-4\nextend_to = 4e-5",
            true,
            seed,
        ))
        .unwrap();
        let resolved = load(&scene_seed(
            "cutoffs = [5e-3, 1e-3, 2e-4]\nshortest_wavelength = 4e-5",
            true,
            seed,
        ))
        .unwrap();
        let c = &rfx::sweep::run_scene(&continued, None, &|_| {}, &cancel)
            .unwrap()
            .results[0];
        let r = &rfx::sweep::run_scene(&resolved, None, &|_| {}, &cancel)
            .unwrap()
            .results[0];
        println!(
            "line {seed}: continued mu_hys {:.4e}, A/A0 {:.4}; resolved mu_hys {:.4e}, A/A0 {:.4}",
            c.mu_hys, c.contact_area_ratio, r.mu_hys, r.contact_area_ratio
        );
        assert!(c.scales.last().unwrap().continued && !r.scales.last().unwrap().continued);
        mc[0] += c.mu_hys / 3.0;
        mc[1] += c.contact_area_ratio / 3.0;
        mr[0] += r.mu_hys / 3.0;
        mr[1] += r.contact_area_ratio / 3.0;
    }
    println!("means: continued {mc:?}, resolved {mr:?}");
    assert!((mc[0] / mr[0] - 1.0).abs() < 0.1);
    assert!((mc[1] / mr[1] - 1.0).abs() < 0.1);
}

/// Three phase realisations: the result is their mean, the spread is reported, and the files
/// carry both (mu_v.csv columns, summary.json `realisations` and `continuation`).
#[test]
fn realisations_report_mean_and_spread() {
    let s = load(&scene(
        "cutoffs = [5e-3, 1e-3]\nshortest_wavelength = 2e-4\nextend_to = 4e-5\n\
         extend_realisations = 3",
        false,
    ))
    .unwrap();
    let cancel = AtomicBool::new(false);
    let run = rfx::sweep::run_scene(&s, None, &|_| {}, &cancel).unwrap();
    let c = &run.results[0];
    let sp = c.realisations.as_ref().unwrap();
    println!("{sp:?}");
    assert_eq!(sp.seeds, vec![1, 2, 3]);
    assert_eq!(sp.mu_hys.values.len(), 3);
    assert!(sp.mu_hys.std > 0.0 && sp.contact_area_ratio.std > 0.0);
    let mean = sp.mu_hys.values.iter().sum::<f64>() / 3.0;
    assert!((mean - c.mu_hys).abs() < 1e-15 && (sp.mu_hys.mean - c.mu_hys).abs() < 1e-15);
    assert!((sp.mu_total.mean - c.mu_total).abs() < 1e-12);
    // realisation 0 is the chain of Chain::new
    let one = Chain::new(&s)
        .unwrap()
        .solve_velocity_sync(1e-2, &|_, _| {}, &cancel)
        .unwrap();
    assert_eq!(one.mu_hys, sp.mu_hys.values[0]);
    // the explorer's call gives the same point, with the fields for the views
    let chains = rfx::sweep::realisation_chains(&s).unwrap();
    assert_eq!(chains.len(), 3);
    let (p, fields) = rfx::sweep::solve_point(&s, &chains, 0, &mut |_, _| {}, &cancel).unwrap();
    assert_eq!(p.mu_hys, c.mu_hys);
    assert_eq!(p.contact_area_ratio, c.contact_area_ratio);
    assert_eq!(p.diagnostics.warnings, c.diagnostics.warnings);
    assert!(fields.is_some());
    let d = tempfile::tempdir().unwrap();
    rfx::sweep::write_run(&s, &run, d.path()).unwrap();
    let csv = std::fs::read_to_string(d.path().join("mu_v.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "realisations",
        "mu_hys_std",
        "contact_area_ratio_std",
        "mu_adh_std",
    ] {
        assert!(header.split(',').any(|h| h == col), "{col} in {header}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("summary.json")).unwrap())
            .unwrap();
    assert!((summary["continuation"]["fit"]["hurst"].as_f64().unwrap() - 0.8).abs() < 1e-6);
    assert!(summary["continuation"]["fit"]["hurst_error"].is_number());
    assert_eq!(
        summary["results"][0]["realisations"]["mu_hys"]["values"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
}

#[test]
fn mu_adh_above_ten_micrometres_is_an_upper_bound() {
    let cancel = AtomicBool::new(false);
    let warned = |r: &rfx::sweep::VelocityResult| {
        r.diagnostics
            .warnings
            .iter()
            .any(|w| w.contains("mu_adh") && w.contains("upper bound"))
    };
    let coarse = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2.5e-3",
        false,
    ))
    .unwrap();
    let r = rfx::sweep::run_scene(&coarse, None, &|_| {}, &cancel).unwrap();
    println!("{:?}", r.results[0].diagnostics.warnings);
    assert!(warned(&r.results[0]));
    assert_ne!(r.results[0].diagnostics.status, rfx::results::Status::Ok);
    // wet: no adhesion, no warning
    let wet = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2.5e-3",
        true,
    ))
    .unwrap();
    let r = rfx::sweep::run_scene(&wet, None, &|_| {}, &cancel).unwrap();
    assert!(!warned(&r.results[0]));
    // continued to 10 um: the area is the one adhesion needs
    let fine = load(&scene(
        "cutoffs = [5e-3]\nshortest_wavelength = 2.5e-3\nextend_to = 1e-5",
        false,
    ))
    .unwrap();
    let r = rfx::sweep::run_scene(&fine, None, &|_| {}, &cancel).unwrap();
    assert!(
        !warned(&r.results[0]),
        "{:?}",
        r.results[0].diagnostics.warnings
    );
}
