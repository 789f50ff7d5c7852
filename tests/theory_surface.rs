//! Persson's theory fed by the surface module's PSD: the conventions of the two modules agree.

use rfx::material::preset;
use rfx::surface::Profile;
use rfx::surface::generate::{SelfAffine, self_affine};
use rfx::surface::psd::psd;
use rfx::theory::{
    PerssonOptions, Sinusoid, band, exact_sinusoid_mu, persson_1d, persson_2d, sinusoid_psd,
    theory_curve, theory_for_profile, westergaard_area,
};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sampled_sinusoid_psd_gives_the_exact_full_contact_friction() {
    let (h0, lambda) = (8e-6, 0.8e-3);
    let spectrum = psd(&Profile::sinusoid(h0, lambda, 64));
    let one = sinusoid_psd(h0, lambda);
    assert!(rel(spectrum.q[0], one.q[0]) < 1e-12);
    assert!(rel(spectrum.c1[0], one.c1[0]) < 1e-12);
    let m = preset("high_tg_tread").unwrap();
    for v in [1e-4, 1e-2, 1.0] {
        let p0 = 1e8;
        let exact = exact_sinusoid_mu(&m, h0, lambda, p0, v, 20.0).unwrap();
        let r = persson_1d(&spectrum, &m, p0, v, 20.0).unwrap();
        assert!(rel(r.mu, exact) < 1e-9, "v = {v}: {} vs {exact}", r.mu);
    }
}

#[test]
fn log_binned_psd_gives_nearly_the_same_curves() {
    let profile = self_affine(&SelfAffine {
        hurst: 0.8,
        rms_height: 60e-6,
        length: 0.02,
        points: 4096,
        long_cutoff: 0.02,
        rolloff: 0.005,
        short_cutoff: 4e-5,
        seed: 7,
    })
    .unwrap();
    let full = psd(&profile);
    let binned = full.log_binned(20);
    assert!(binned.q.len() < full.q.len() / 10);
    let m = preset("filled_sbr").unwrap();
    let opt = PerssonOptions { hurst: Some(0.8) };
    for v in [1e-4, 1e-2, 1.0] {
        let a = persson_1d(&full, &m, 2e5, v, 20.0).unwrap();
        let b = persson_1d(&binned, &m, 2e5, v, 20.0).unwrap();
        let c = persson_2d(&full, &m, 2e5, v, 20.0, &opt).unwrap();
        let d = persson_2d(&binned, &m, 2e5, v, 20.0, &opt).unwrap();
        println!(
            "v = {v}: 1D mu {} / {}, A {} / {}; 2D mu {} / {}, A {} / {}",
            a.mu, b.mu, a.area, b.area, c.mu, d.mu, c.area, d.area
        );
        assert!(rel(b.mu, a.mu) < 0.01 && rel(b.area, a.area) < 0.01);
        assert!(rel(d.mu, c.mu) < 0.01 && rel(d.area, c.area) < 0.01);
    }
}

#[test]
fn theory_for_profile_cuts_at_the_shortest_wavelength() {
    let profile = self_affine(&SelfAffine {
        hurst: 0.7,
        rms_height: 50e-6,
        length: 0.01,
        points: 2048,
        long_cutoff: 0.01,
        rolloff: 0.0025,
        short_cutoff: 2e-5,
        seed: 3,
    })
    .unwrap();
    let m = preset("soft_tread").unwrap();
    let vs = [1e-3, 1e-1];
    let all = theory_for_profile(&profile, None, None, &m, 2e5, 20.0, &vs).unwrap();
    let cut = theory_for_profile(&profile, None, Some(2e-4), &m, 2e5, 20.0, &vs).unwrap();
    let manual = theory_curve(
        &band(&psd(&profile), 0.0, 2.0 * PI / 2e-4),
        &m,
        2e5,
        20.0,
        &vs,
        None,
        &PerssonOptions::default(),
    )
    .unwrap();
    assert_eq!(cut, manual);
    for (a, c) in all.iter().zip(&cut) {
        // Less roughness resolved: more contact, less hysteresis.
        assert!(c.area_persson_1d > a.area_persson_1d && c.mu_persson_1d < a.mu_persson_1d);
        assert!(a.mu_exact.is_none() && a.area_exact.is_none());
    }
    assert!(theory_for_profile(&profile, None, Some(1.0), &m, 2e5, 20.0, &vs).is_err());
    // A sinusoid scene: exact values where they exist.
    let (h0, lambda) = (5e-6, 1e-3);
    let s = Some(Sinusoid {
        amplitude: h0,
        wavelength: lambda,
    });
    let sine = Profile::sinusoid(h0, lambda, 256);
    let rows = theory_for_profile(&sine, s, None, &m, 1e8, 20.0, &vs).unwrap();
    assert!(
        rows.iter()
            .all(|r| r.area_exact == Some(1.0) && r.mu_exact.is_some())
    );
    let rows = theory_for_profile(&sine, s, None, &m, 1e3, 20.0, &[0.0, 1e-2]).unwrap();
    let e0 = m.plane_strain_modulus(0.0, 20.0).re;
    assert_eq!(
        rows[0].area_exact,
        Some(westergaard_area(e0, h0, lambda, 1e3))
    );
    assert_eq!(rows[1].area_exact, None);
}
