//! The Richardson error estimate on sequences with a known limit.

use rfx::convergence::richardson;

#[test]
fn richardson_recovers_order_and_limit_of_a_power_law() {
    // m(h) = 1 + 0.3 h^2 - 0.1 h^3 at spacings refined by sqrt(2).
    let h: Vec<f64> = (0..5).map(|l| 0.2 / 2f64.sqrt().powi(l)).collect();
    let m: Vec<f64> = h
        .iter()
        .map(|h| 1.0 + 0.3 * h * h - 0.1 * h * h * h)
        .collect();
    let r = richardson(&h, &m);
    let p = r.observed_order.expect("order observed");
    assert!((p - 2.0).abs() < 0.2, "order {p}");
    assert!(
        (r.extrapolated - 1.0).abs() < 1e-4,
        "limit {}",
        r.extrapolated
    );
    for (i, (est, mi)) in r.estimates.iter().zip(&m).enumerate() {
        let truth = (mi - 1.0).abs();
        assert!(
            *est <= 3.0 * truth + 1e-6 && *est >= truth / 3.0 - 1e-6,
            "level {i}: estimate {est} vs true {truth}"
        );
    }
}

#[test]
fn richardson_claims_no_order_without_an_asymptotic_range() {
    let h = [1.0, 0.5, 0.25];
    let m = [1.0, 1.2, 0.9];
    let r = richardson(&h, &m);
    assert!(r.observed_order.is_none());
    // The finest level's estimate is the last difference, not zero.
    assert!((r.estimates[2] - (0.3 / 0.9)).abs() < 1e-12);
}

/// `rfx convergence` writes `convergence.png` next to the CSV: a valid PNG of the stated size,
/// with the estimate and the true error (Westergaard's elastic sinusoid has an exact `A/A0`).
#[test]
fn convergence_writes_a_png_next_to_the_csv() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("westergaard.toml");
    std::fs::write(
        &scene,
        "[surface]\nkind = \"sinusoid\"\namplitude = 1.0e-6\nwavelength = 1.0e-3\n\n\
         [material]\nshear_modulus = 1.0e6\nbulk_modulus = 2.0e9\nbranches = []\n\n\
         [conditions]\npressure = 2.0e3\nvelocities = [1.0e-2]\ntemperature = 20.0\nwet = true\n\n\
         [numerics]\nmodel = \"small_strain\"\nelements_per_wavelength = 16\n\
         steps_per_wavelength = 8\n",
    )
    .expect("write scene");
    let out = dir.path().join("out");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_rfx"))
        .args(["convergence", scene.to_str().unwrap_or_default(), "--out"])
        .arg(&out)
        .arg("--quiet")
        .output()
        .expect("run rfx");
    assert!(
        st.status.success(),
        "rfx convergence failed: {}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert!(out.join("convergence.csv").is_file());
    let bytes = std::fs::read(out.join("convergence.png")).expect("convergence.png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("PNG header");
    let (w, h) = rfx::convergence::PNG_SIZE;
    assert_eq!((reader.info().width, reader.info().height), (w, h));
    // nothing half-written left behind
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("list out")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "staging left behind: {leftovers:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("convergence.json")).expect("json"))
            .expect("json parses");
    let exact = json["exact_area"]
        .as_f64()
        .expect("Westergaard's exact area");
    assert!(exact > 0.0 && exact < 1.0, "partial contact: {exact}");
}

/// The two exact cases of `examples/work_precision.rs` as scenes (small strain, block two
/// wavelengths deep, the default solver of a small-strain scene).
fn reference_scene(branches: &str, pressure: f64, velocity: f64) -> rfx::scene::Scene {
    let text = format!(
        "[surface]\nkind = \"sinusoid\"\namplitude = 1.0e-6\nwavelength = 1.0e-3\n\n\
         [material]\nshear_modulus = 0.8e6\nbulk_modulus = 2.0e9\nbranches = {branches}\n\n\
         [conditions]\npressure = {pressure:e}\nvelocities = [{velocity:e}]\n\
         temperature = 20.0\nwet = true\n\n\
         [numerics]\nmodel = \"small_strain\"\ndepth_factor = 2.0\n"
    );
    rfx::scene::Scene::from_toml(&text, std::path::Path::new(".")).expect("valid scene")
}

/// The README's work-precision levels (16/8 to 128/64 elements / steps per wavelength).
const FACTORS: [f64; 7] = [
    0.25,
    0.353_553_390_593_273_8,
    0.5,
    std::f64::consts::FRAC_1_SQRT_2,
    1.0,
    std::f64::consts::SQRT_2,
    2.0,
];

/// `rfx convergence`'s estimate is within a factor 3 of the true error at every level of both
/// exact cases (steady state and condensed face: milliseconds per level). The sliding case has
/// an observed order; Westergaard's contact edge jumps node by node (no order): there the
/// estimate is the distance to the finest level plus the stated floor.
#[test]
fn estimate_within_a_factor_3_of_the_true_error_at_every_level() {
    use std::f64::consts::PI;
    let never = std::sync::atomic::AtomicBool::new(false);
    // full-contact viscoelastic sinusoid: SLS at k v tau = 1, p0 = 1.5 (k h0 / 2) |E*(k v)|
    let (k, tau) = (2.0 * PI / 1.0e-3, 2.0e-3);
    let v = 1.0 / (k * tau);
    let sls = "[ { shear_modulus = 7.2e6, relaxation_time = 2.0e-3 } ]";
    let probe = reference_scene(sls, 1.0e3, v);
    let e = probe.material.plane_strain_modulus(k * v, 20.0).norm();
    let sliding = reference_scene(sls, 1.5 * 0.5 * k * 1.0e-6 * e, v);
    let st = rfx::convergence::study_levels(&sliding, &FACTORS, &mut |_| {}, &never)
        .expect("steady study");
    assert!(st.observed_order.is_some(), "an asymptotic range");
    let exact = st.exact_mu_hys.expect("exact mu");
    assert!(
        (st.extrapolated_mu_hys / exact - 1.0).abs() < 1e-4,
        "the Richardson limit {:e} sits on the exact value {exact:e}",
        st.extrapolated_mu_hys
    );
    for l in &st.levels {
        let truth = l.exact_error.expect("true error");
        let ratio = l.error_estimate / truth;
        assert!(
            (1.0 / 3.0..=3.0).contains(&ratio),
            "sliding, level {}: estimate {:e} against true {truth:e}",
            l.level,
            l.error_estimate
        );
    }
    // Westergaard, elastic, p0 = 0.4 p*
    let probe = reference_scene("[]", 1.0e3, 1.0e-2);
    let p_star = PI * probe.material.plane_strain_modulus(0.0, 20.0).re * 1.0e-6 / 1.0e-3;
    let elastic = reference_scene("[]", 0.4 * p_star, 1.0e-2);
    let st = rfx::convergence::study_levels(&elastic, &FACTORS, &mut |_| {}, &never)
        .expect("Westergaard study");
    let floor = st.area_error_floor.expect("no order: a stated floor");
    assert!(floor > 0.0);
    for l in &st.levels {
        let truth = l.area_exact_error.expect("true area error");
        let ratio = l.area_error_estimate / truth;
        assert!(
            (1.0 / 3.0..=3.0).contains(&ratio),
            "Westergaard, level {}: estimate {:e} against true {truth:e}",
            l.level,
            l.area_error_estimate
        );
    }
}

/// The 0.1 % offset of the steady solver's limit from the exact full-contact value was the
/// graded mesh: with the grading `r` of the element heights fixed, the rows in the bulk (height
/// about `(r - 1) y` at depth `y`) do not shrink with the surface elements, and the limit is
/// that of the graded mesh. At `r = 1.15` it stays near +0.09 % from 128 to 512 elements per
/// wavelength; with `r - 1` refined with `h` (what `rfx convergence` does,
/// `convergence::refined`) the error falls with the mesh to below 0.01 %.
#[test]
fn fixed_grading_limits_the_steady_solver_not_the_mesh() {
    use std::f64::consts::PI;
    let (k, tau) = (2.0 * PI / 1.0e-3, 2.0e-3);
    let v = 1.0 / (k * tau);
    let sls = "[ { shear_modulus = 7.2e6, relaxation_time = 2.0e-3 } ]";
    let probe = reference_scene(sls, 1.0e3, v);
    let e = probe.material.plane_strain_modulus(k * v, 20.0).norm();
    let scene = reference_scene(sls, 1.5 * 0.5 * k * 1.0e-6 * e, v);
    let exact = rfx::sweep::theory_points(&scene).expect("theory")[0]
        .mu_exact
        .expect("full contact");
    let error = |epw: usize, grading: f64| {
        let mut s = scene.clone();
        s.numerics.elements_per_wavelength = Some(epw);
        s.numerics.grading = Some(grading);
        let chain = rfx::multiscale::Chain::new(&s).expect("chain");
        let r = chain
            .solve_velocity(
                v,
                &mut |_, _| {},
                &std::sync::atomic::AtomicBool::new(false),
            )
            .expect("steady");
        r.mu_hys / exact - 1.0
    };
    for epw in [128, 256, 512] {
        let e = error(epw, 1.15);
        assert!(
            (0.0008..0.0011).contains(&e),
            "grading 1.15, {epw} elements: {e:+e}: the graded mesh's own limit"
        );
    }
    let refined = [(128, 1.15), (256, 1.075), (512, 1.0375)].map(|(n, r)| error(n, r).abs());
    assert!(
        refined[0] > refined[1] && refined[1] > refined[2] && refined[2] < 1e-4,
        "grading refined with the mesh converges to the exact value: {refined:?}"
    );
}
