//! Lawson-Hanson NNLS, the Prony fit, the master-curve loader and the shipped presets.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rfx::material::nnls::nnls;
use rfx::material::presets::{
    HN_PRESETS, PRESET_FIT_RANGE, fit_preset, hn_preset, material_to_toml, preset_toml,
};
use rfx::material::{
    Branch, FitError, HavriliakNegami, MasterCurve, MasterCurveError, Material, ModulusUnit,
    PRESET_NAMES, PronyFitOptions, Wlf, fit_prony, load_master_curve, preset,
};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Exact NNLS by enumeration of all active sets (small n): the best feasible unconstrained
/// least-squares solution over every subset of free variables.
fn brute_force_nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> f64 {
    let n = a.ncols();
    let mut best = b.norm();
    for mask in 1u32..(1 << n) {
        let cols: Vec<usize> = (0..n).filter(|j| mask & (1 << j) != 0).collect();
        let mut sub = DMatrix::zeros(a.nrows(), cols.len());
        for (k, &j) in cols.iter().enumerate() {
            sub.set_column(k, &a.column(j));
        }
        let y = sub.clone().svd(true, true).solve(b, 1e-13).unwrap();
        if y.iter().all(|v| *v >= 0.0) {
            best = best.min((sub * y - b).norm());
        }
    }
    best
}

#[test]
fn nnls_matches_brute_force_and_kkt_on_random_problems() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in 0..60 {
        let m = 4 + case % 9;
        let n = 2 + case % 6;
        let a = DMatrix::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
        let b = DVector::from_fn(m, |_, _| rng.random_range(-1.0..1.0));
        let s = nnls(&a, &b).unwrap();
        assert!(s.x.iter().all(|v| *v >= 0.0));
        let exact = brute_force_nnls(&a, &b);
        assert!(
            (s.residual_norm - exact).abs() <= 1e-10 * (1.0 + exact),
            "case {case}: nnls {} brute force {exact}",
            s.residual_norm
        );
        // KKT: gradient A^T (A x - b) is zero on free variables, >= 0 on bound ones.
        let grad = a.transpose() * (&a * &s.x - &b);
        for j in 0..n {
            if s.x[j] > 0.0 {
                assert!(grad[j].abs() < 1e-9, "case {case}: free grad {}", grad[j]);
            } else {
                assert!(grad[j] > -1e-9, "case {case}: bound grad {}", grad[j]);
            }
        }
    }
}

#[test]
fn nnls_orthogonal_columns_clip_negative_parts() {
    // For orthonormal columns the NNLS solution is max(A^T b, 0) componentwise.
    let a = DMatrix::from_row_slice(4, 3, &[1., 0., 0., 0., 1., 0., 0., 0., 2., 0., 0., 0.]);
    let b = DVector::from_row_slice(&[3.0, -2.0, 5.0, 7.0]);
    let s = nnls(&a, &b).unwrap();
    assert!((s.x[0] - 3.0).abs() < 1e-14);
    assert_eq!(s.x[1], 0.0);
    assert!((s.x[2] - 2.5).abs() < 1e-14);
    assert!((s.residual_norm - (4.0f64 + 49.0).sqrt()).abs() < 1e-12);
    assert!(nnls(&a, &DVector::from_row_slice(&[1.0, 2.0])).is_err());
}

/// A known Prony material with finite K (own numbers), some grid terms absent.
fn known_material() -> Material {
    Material {
        name: "known".into(),
        shear_modulus: 0.8e6,
        bulk_modulus: 1.5e9,
        branches: vec![
            Branch {
                shear_modulus: 40e6,
                relaxation_time: 1e-7,
            },
            Branch {
                shear_modulus: 12e6,
                relaxation_time: 1e-5,
            },
            Branch {
                shear_modulus: 3e6,
                relaxation_time: 1e-4,
            },
            Branch {
                shear_modulus: 0.5e6,
                relaxation_time: 1e-1,
            },
        ],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

#[test]
fn nnls_fit_recovers_a_known_prony_series() {
    let truth = known_material();
    let curve = MasterCurve::sample("synthetic", 1e-3, 1e9, 8, |w| {
        truth.complex_youngs_modulus(w, 20.0)
    });
    // The grid holds the true times and others that must come out zero.
    let grid: Vec<f64> = (-9..=1).map(|k| 10f64.powi(k)).collect();
    let options = PronyFitOptions {
        relaxation_times: Some(grid.clone()),
        ..Default::default()
    };
    let fit = fit_prony(&curve, truth.bulk_modulus, &options).unwrap();
    assert!(
        rel(fit.shear_modulus, 0.8e6) < 1e-7,
        "G_eq {}",
        fit.shear_modulus
    );
    assert_eq!(fit.relaxation_times, grid);
    let mut found = fit.branches.clone();
    // Terms below 1e-9 of the total are rounding.
    found.retain(|b| b.shear_modulus > 1e-9 * truth.glassy_shear_modulus());
    assert_eq!(found.len(), 4, "{found:?}");
    for (f, t) in found.iter().zip(&truth.branches) {
        assert!(rel(f.relaxation_time, t.relaxation_time) < 1e-12);
        assert!(
            rel(f.shear_modulus, t.shear_modulus) < 1e-7,
            "{f:?} vs {t:?}"
        );
    }
    assert!(fit.max_modulus_error < 1e-8);
    // The same data fitted as if G = E/3 (K -> inf) does not reproduce the moduli: the K-consistent
    // conversion matters.
    let wrong = fit_prony(&curve, 1e15, &options).unwrap();
    assert!(rel(wrong.shear_modulus, 0.8e6) > 1e-4 || wrong.max_modulus_error > 1e-6);
}

#[test]
fn fit_rejects_bad_input_with_location() {
    let truth = known_material();
    let curve = MasterCurve::sample("synthetic", 1e-2, 1e4, 2, |w| {
        truth.complex_youngs_modulus(w, 20.0)
    });
    // |E| above 9K: not reachable with this K.
    let err = fit_prony(&curve, 1e5, &PronyFitOptions::default()).unwrap_err();
    assert!(matches!(err, FitError::Point { .. }), "{err}");
    assert!(err.to_string().contains("synthetic, point 0"), "{err}");
    assert!(matches!(
        fit_prony(&curve, -1.0, &PronyFitOptions::default()),
        Err(FitError::BulkModulus(_))
    ));
    let opt = PronyFitOptions {
        terms_per_decade: 0.0,
        ..Default::default()
    };
    let err = fit_prony(&curve, 2e9, &opt).unwrap_err();
    assert!(err.to_string().contains("terms_per_decade"), "{err}");
}

#[test]
fn master_curve_csv_units_and_errors() {
    let text = "# DMA master curve at 20 C\n# units: MPa\nf,E',E''\n0.01, 3.0, 0.01\n1;4.0;0.2\n\n100\t9.0\t2.0\n";
    let c = MasterCurve::parse(text, "dma.csv", None).unwrap();
    assert_eq!(c.points.len(), 3);
    assert_eq!(c.lines, vec![4, 5, 7]);
    assert_eq!(c.points[1].frequency, 1.0);
    assert!(rel(c.points[1].storage, 4.0e6) < 1e-15);
    assert!(rel(c.points[2].loss, 2.0e6) < 1e-15);
    // Units from the header, and from the option; Pa by default.
    let c = MasterCurve::parse("f (Hz),E' (kPa),E'' (kPa)\n1,5,1\n2,6,1\n", "h.csv", None).unwrap();
    assert!(rel(c.points[0].storage, 5e3) < 1e-15);
    let c =
        MasterCurve::parse("f,E',E''\n1,5,1\n2,6,1\n", "o.csv", Some(ModulusUnit::GPa)).unwrap();
    assert!(rel(c.points[1].storage, 6e9) < 1e-15);
    let c = MasterCurve::parse("f,E',E''\n1,5,1\n2,6,1\n", "p.csv", None).unwrap();
    assert_eq!(c.points[1].storage, 6.0);

    let expect_err = |text: &str, unit: Option<ModulusUnit>, needle: &str| {
        let err = MasterCurve::parse(text, "bad.csv", unit).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(needle), "expected `{needle}` in `{msg}`");
    };
    expect_err(
        "f,E',E''\n1,2,3\n2,x,3\n",
        None,
        "bad.csv:3: E' = `x` is not a number",
    );
    expect_err(
        "f,E',E''\n1,2,3\n2,3\n",
        None,
        "bad.csv:3: expected 3 values",
    );
    expect_err("1,2,3\n2,3,4\n", None, "bad.csv:1: missing header");
    expect_err("f,E',E''\n-1,2,3\n2,3,4\n", None, "bad.csv:2: frequency");
    expect_err("f,E',E''\n1,0,3\n2,3,4\n", None, "bad.csv:2: E' = 0");
    expect_err("f,E',E''\n1,2,-3\n2,3,4\n", None, "bad.csv:2: E'' = -3");
    expect_err(
        "# units: psi\nf,E',E''\n1,2,3\n",
        None,
        "bad.csv:1: unknown modulus unit",
    );
    expect_err(
        "# units: MPa\nf,E' (Pa),E'' (Pa)\n1,2,3\n2,3,4\n",
        None,
        "bad.csv:2: column",
    );
    expect_err(
        "# units: MPa\nf,E',E''\n1,2,3\n2,3,4\n",
        Some(ModulusUnit::Pa),
        "bad.csv: the file states MPa",
    );
    expect_err(
        "w (rad/s),E',E''\n1,2,3\n2,3,4\n",
        None,
        "bad.csv:1: frequency column",
    );
    expect_err("f,E',E''\n1,2,3\n", None, "at least 2 data rows");

    let missing = std::path::Path::new("/nonexistent/curve.csv");
    let err = load_master_curve(missing, None).unwrap_err();
    assert!(matches!(err, MasterCurveError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/curve.csv"));
}

#[test]
fn csv_round_trip_then_fit() {
    // A smooth broad spectrum (own Havriliak-Negami parameters, as DMA data look), written in MPa.
    let hn = HavriliakNegami {
        relaxed_modulus: 4.5e6,
        glassy_modulus: 1.2e9,
        tau: 2e-6,
        alpha: 0.42,
        beta: 0.45,
    };
    let k = 2.4e9;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curve.csv");
    let mut text = String::from("# units: MPa\nf (Hz),E' (MPa),E'' (MPa)\n");
    for i in 0..=120 {
        let f = 10f64.powf(-4.0 + 15.0 * i as f64 / 120.0);
        let e = hn.modulus_at_frequency(f) / 1e6;
        text.push_str(&format!("{f:e},{:e},{:e}\n", e.re, e.im));
    }
    std::fs::write(&path, text).unwrap();
    let curve = load_master_curve(&path, None).unwrap();
    assert_eq!(curve.points.len(), 121);
    assert_eq!(curve.lines[0], 3);
    let fit = fit_prony(&curve, k, &PronyFitOptions::default()).unwrap();
    let m = fit.to_material("fit", Wlf::default(), None);
    m.validate().unwrap();
    // Checked between the data points, away from the ends.
    let (mut e_abs, mut e_loss) = (0.0f64, 0.0f64);
    for i in 0..=330 {
        let f = 10f64.powf(-2.0 + 11.0 * i as f64 / 330.0);
        let e = m.youngs_modulus_at_frequency(f, 20.0);
        let t = hn.modulus_at_frequency(f);
        e_abs = e_abs.max(rel(e.norm(), t.norm()));
        e_loss = e_loss.max(rel(e.im, t.im));
    }
    println!("csv fit: max |E*| error {e_abs:.2e}, max E'' error {e_loss:.2e}");
    assert!(e_abs < 5e-3, "|E*| error {e_abs}");
    assert!(e_loss < 1e-2, "E'' error {e_loss}");
}

#[test]
fn havriliak_negami_tan_delta_near_physics_table() {
    // PHYSICS.md: about 0.02 / 0.08 / 0.40 at 1 Hz and 0.19 / 0.39 / 0.58 at 100 Hz.
    // The HN formula itself gives 0.0230 / 0.0826 / 0.4036 and 0.1902 / 0.3881 / 0.5828.
    let table = [
        ("soft_tread", 0.02, 0.19),
        ("filled_sbr", 0.08, 0.39),
        ("high_tg_tread", 0.40, 0.58),
    ];
    for (name, t1, t100) in table {
        let p = hn_preset(name).unwrap();
        let (a, b) = (p.curve.tan_delta(1.0), p.curve.tan_delta(100.0));
        println!("{name}: HN tan delta 1 Hz {a:.4}, 100 Hz {b:.4}");
        assert!((a - t1).abs() < 0.005, "{name} 1 Hz: {a}");
        assert!((b - t100).abs() < 0.005, "{name} 100 Hz: {b}");
    }
}

#[test]
fn presets_reproduce_their_havriliak_negami_curves() {
    assert_eq!(PRESET_NAMES.len(), HN_PRESETS.len());
    assert!(preset("no_such_rubber").is_none());
    for p in &HN_PRESETS {
        let m = preset(p.name).unwrap_or_else(|| panic!("preset {} does not parse", p.name));
        m.validate().unwrap();
        assert_eq!(m.name, p.name);
        assert_eq!(m.bulk_modulus, 2e9);
        assert_eq!(m.wlf, p.wlf);
        assert_eq!(m.adhesion, Some(p.adhesion));
        // Dense check between the fit's sample points over 1e-2..1e10 Hz.
        let (mut e_abs, mut e_loss) = (0.0f64, 0.0f64);
        for k in 0..=480 {
            let f = 10f64.powf(-2.0 + 12.0 * k as f64 / 480.0);
            let e = m.youngs_modulus_at_frequency(f, 20.0);
            let h = p.curve.modulus_at_frequency(f);
            e_abs = e_abs.max(rel(e.norm(), h.norm()));
            e_loss = e_loss.max(rel(e.im, h.im));
        }
        println!(
            "{}: max |E*| error {e_abs:.2e}, max E'' error {e_loss:.2e}",
            p.name
        );
        assert!(e_abs < 0.01, "{}: |E*| error {e_abs}", p.name);
        assert!(e_loss < 0.015, "{}: E'' error {e_loss}", p.name);
        for f in [1.0, 100.0] {
            let (tf, th) = (m.tan_delta(f, 20.0), p.curve.tan_delta(f));
            assert!(
                rel(tf, th) < 0.015,
                "{} tan delta at {f} Hz: {tf} vs {th}",
                p.name
            );
        }
        // Relaxed and glassy shear moduli follow the K-consistent conversion G = 3KE/(9K - E).
        let k = p.bulk_modulus;
        let (er, eg) = (p.curve.relaxed_modulus, p.curve.glassy_modulus);
        // It approaches E_r only as w^alpha: at the bottom of the fit range (1e-4 Hz) it is still
        // above it (4 % for high_tg_tread), and the Prony relaxed modulus sits in between.
        let bottom = p.curve.modulus_at_frequency(PRESET_FIT_RANGE.0).norm();
        let g_bottom = 3.0 * k * bottom / (9.0 * k - bottom);
        let g_relaxed = 3.0 * k * er / (9.0 * k - er);
        let g = m.shear_modulus;
        assert!(
            g > g_relaxed && g < 1.01 * g_bottom,
            "{}: {g} not in [{g_relaxed}, {g_bottom}]",
            p.name
        );
        // The Havriliak-Negami curve approaches E_g only as w^(-alpha beta): at the top of the fit
        // range (1e12 Hz) it is still below it, and the Prony glassy modulus sits in between.
        let top = p.curve.modulus_at_frequency(PRESET_FIT_RANGE.1).norm();
        let g_top = 3.0 * k * top / (9.0 * k - top);
        let g_glassy = 3.0 * k * eg / (9.0 * k - eg);
        let g = m.glassy_shear_modulus();
        assert!(
            g > 0.99 * g_top && g < g_glassy,
            "{}: {g} not in [{g_top}, {g_glassy}]",
            p.name
        );
    }
}

#[test]
fn shipped_assets_are_the_current_fit() {
    for p in &HN_PRESETS {
        let fit = fit_preset(p).unwrap();
        let fresh = fit.to_material(p.name, p.wlf, Some(p.adhesion));
        let shipped = preset(p.name).unwrap();
        assert_eq!(
            fresh.branches.len(),
            shipped.branches.len(),
            "{}: re-run the fit_presets example",
            p.name
        );
        assert!(rel(fresh.shear_modulus, shipped.shear_modulus) < 1e-9);
        for (a, b) in fresh.branches.iter().zip(&shipped.branches) {
            assert!(
                rel(a.shear_modulus, b.shear_modulus) < 1e-9,
                "{}: stale asset",
                p.name
            );
            assert!(rel(a.relaxation_time, b.relaxation_time) < 1e-12);
        }
        // The writer round-trips exactly, and the asset states how it was made.
        let back: Material = toml::from_str(&material_to_toml(&fresh)).unwrap();
        assert_eq!(back, fresh);
        let text = preset_toml(p.name).unwrap();
        assert!(text.contains("cargo run --no-default-features --example fit_presets"));
        assert!(text.contains("Fit error"));
    }
}
