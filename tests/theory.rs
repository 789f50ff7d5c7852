//! The analytic references: exact sinusoid, Westergaard, Persson's 1D and 2D forms.

use rfx::material::{Branch, Material, Wlf, preset};
use rfx::surface::Psd;
use rfx::theory::{
    PerssonOptions, Sinusoid, TheoryError, angular_integrals, c2_factor, estimate_hurst,
    exact_full_contact_mu, exact_sinusoid_mu, full_contact_pressure, persson_1d, persson_2d,
    quadrature_weights, sinusoid_psd, theory_curve, westergaard_area,
};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Standard linear solid; `bulk = 1e30` makes it incompressible (`E* = 4 G`).
fn sls(bulk: f64) -> Material {
    Material {
        name: "sls".into(),
        shear_modulus: 1.1e6,
        bulk_modulus: bulk,
        branches: vec![Branch {
            shear_modulus: 6.4e6,
            relaxation_time: 4e-4,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

/// A self-affine line PSD on the FFT grid of a window of length `l` with `n` samples:
/// `C1 = c0 (q/q_min)^-(1+2H)`, scaled to the rms height `h_rms` (two-sided convention).
fn self_affine_psd(l: f64, n: usize, hurst: f64, h_rms: f64) -> Psd {
    let dq = 2.0 * PI / l;
    let q: Vec<f64> = (1..=n / 2).map(|k| k as f64 * dq).collect();
    let shape: Vec<f64> = q
        .iter()
        .map(|q| (q / dq).powf(-(1.0 + 2.0 * hurst)))
        .collect();
    let variance: f64 = 2.0 * shape.iter().sum::<f64>() * dq;
    let c0 = h_rms * h_rms / variance;
    Psd {
        q,
        c1: shape.iter().map(|s| c0 * s).collect(),
    }
}

#[test]
fn exact_sinusoid_matches_closed_form_and_contact_condition() {
    let m = sls(3e9);
    let (h0, lambda, v) = (20e-6, 2e-3, 0.35);
    let k = 2.0 * PI / lambda;
    // E* from the closed forms (G of the SLS, then 4G(3K+G)/(3K+4G)).
    let x = k * v * 4e-4;
    let g = num_complex::Complex64::new(
        1.1e6 + 6.4e6 * x * x / (1.0 + x * x),
        6.4e6 * x / (1.0 + x * x),
    );
    let e = 4.0 * g * (9e9 + g) / (9e9 + 4.0 * g);
    let p_star = 0.5 * k * h0 * e.norm();
    let p0 = 1.5 * p_star;
    let mu = exact_sinusoid_mu(&m, h0, lambda, p0, v, 20.0).unwrap();
    assert!(rel(mu, k * k * h0 * h0 * e.im / (4.0 * p0)) < 1e-12);
    assert!(exact_sinusoid_mu(&m, h0, lambda, 1.0001 * p_star, v, 20.0).is_some());
    assert!(exact_sinusoid_mu(&m, h0, lambda, 0.9999 * p_star, v, 20.0).is_none());
    assert!(exact_sinusoid_mu(&m, h0, lambda, -1.0, v, 20.0).is_none());
    // mu -> 0 at both velocity limits, maximum near k v tau = 1 for the incompressible SLS.
    let m = sls(1e30);
    let p = 1e9;
    let mu_at = |v: f64| exact_sinusoid_mu(&m, h0, lambda, p, v, 20.0).unwrap();
    let v_peak = 1.0 / (k * 4e-4);
    assert!(mu_at(v_peak * 1e-6) < 1e-5 * mu_at(v_peak));
    assert!(mu_at(v_peak * 1e6) < 1e-5 * mu_at(v_peak));
    assert!(mu_at(v_peak) > mu_at(v_peak * 1.02) && mu_at(v_peak) > mu_at(v_peak / 1.02));
    assert!(rel(mu_at(v_peak), k * k * h0 * h0 * 4.0 * 3.2e6 / (4.0 * p)) < 1e-12);
}

#[test]
fn westergaard_area_closed_form() {
    let (e, h0, lambda) = (8e6, 10e-6, 1e-3);
    let p_star = full_contact_pressure(e, h0, lambda);
    assert!(rel(p_star, PI * e * h0 / lambda) < 1e-15);
    assert_eq!(westergaard_area(e, h0, lambda, p_star), 1.0);
    assert_eq!(westergaard_area(e, h0, lambda, 2.0 * p_star), 1.0);
    assert_eq!(westergaard_area(e, h0, lambda, 0.0), 0.0);
    // arcsin(sqrt(1/2)) = pi/4: half the surface in contact at half the full-contact pressure.
    assert!((westergaard_area(e, h0, lambda, 0.5 * p_star) - 0.5).abs() < 1e-15);
    // Small loads: A/A0 ~ (2/pi) sqrt(p0/p*).
    let a = westergaard_area(e, h0, lambda, 1e-8 * p_star);
    assert!(rel(a, 2.0 / PI * 1e-4) < 1e-8);
    let mut previous = 0.0;
    for i in 1..100 {
        let a = westergaard_area(e, h0, lambda, p_star * i as f64 / 100.0);
        assert!(a > previous);
        previous = a;
    }
}

#[test]
fn persson_1d_equals_exact_sinusoid_in_full_contact() {
    let m = preset("filled_sbr").unwrap();
    let (h0, lambda) = (15e-6, 1.5e-3);
    let psd = sinusoid_psd(h0, lambda);
    // Two-sided convention: h_rms^2 = 2 sum C1 dq = h0^2/2.
    let w = quadrature_weights(&psd.q);
    assert!(rel(2.0 * psd.c1[0] * w[0], h0 * h0 / 2.0) < 1e-15);
    let k = 2.0 * PI / lambda;
    for v in [1e-5, 1e-3, 0.1, 10.0] {
        for t in [0.0, 20.0, 50.0] {
            let p_star = 0.5 * k * h0 * m.plane_strain_modulus(k * v, t).norm();
            let p0 = 10.0 * p_star;
            let exact = exact_sinusoid_mu(&m, h0, lambda, p0, v, t).unwrap();
            let r = persson_1d(&psd, &m, p0, v, t).unwrap();
            assert!(
                rel(r.mu, exact) < 1e-12,
                "v = {v}, T = {t}: {} vs {exact}",
                r.mu
            );
            assert!(r.area > 1.0 - 1e-12);
            // At the full-contact pressure Persson's P < 1 underestimates.
            let at = persson_1d(&psd, &m, p_star, v, t).unwrap();
            let exact = exact_sinusoid_mu(&m, h0, lambda, p_star, v, t).unwrap();
            assert!(at.mu < exact && at.mu > 0.8 * exact && at.area < 1.0);
        }
    }
}

#[test]
fn persson_1d_sums_sinusoids_term_by_term_in_full_contact() {
    // Three modes on an FFT grid (window L, modes 3, 7, 20): C1 w = h_k^2 / 4.
    let m = preset("soft_tread").unwrap();
    let l = 6e-3;
    let dq = 2.0 * PI / l;
    let modes = [(3usize, 12e-6), (7, 5e-6), (20, 1.5e-6)];
    let q: Vec<f64> = (1..=32).map(|k| k as f64 * dq).collect();
    let mut c1 = vec![0.0; 32];
    for &(k, h) in &modes {
        c1[k - 1] = h * h / (4.0 * dq);
    }
    let psd = Psd { q, c1 };
    let p0 = 1e9;
    for v in [1e-4, 1e-2, 1.0] {
        let sum: f64 = modes
            .iter()
            .map(|&(k, h)| exact_sinusoid_mu(&m, h, l / k as f64, p0, v, 20.0).unwrap())
            .sum();
        let r = persson_1d(&psd, &m, p0, v, 20.0).unwrap();
        assert!(rel(r.mu, sum) < 1e-9, "v = {v}: {} vs {sum}", r.mu);
        let exact = exact_full_contact_mu(&psd, &m, p0, v, 20.0).unwrap();
        assert!(rel(exact, sum) < 1e-12);
        // The sufficient full-contact pressure: the sum of the modes' pressure amplitudes.
        let p_full: f64 = modes
            .iter()
            .map(|&(k, h)| {
                let q = k as f64 * dq;
                0.5 * q * h * m.plane_strain_modulus(q * v, 20.0).norm()
            })
            .sum();
        assert!(exact_full_contact_mu(&psd, &m, 1.0001 * p_full, v, 20.0).is_some());
        assert!(exact_full_contact_mu(&psd, &m, 0.9999 * p_full, v, 20.0).is_none());
    }
}

#[test]
fn angular_integrals_match_closed_form_for_incompressible_sls() {
    let m = sls(1e30);
    let (g0, g1, tau) = (1.1e6, 6.4e6, 4e-4);
    for a in [1e-4, 0.3, 1.0, 7.0, 1e3, 1e8] {
        let (ai, bi) = angular_integrals(&m, 20.0, a / tau);
        // 1 - 1/sqrt(1 + a^2), without cancellation at small a.
        let r = (1.0 + a * a).sqrt();
        let s = a * a / (r * (1.0 + r));
        let a_exact = 8.0 * PI * g1 * s / a;
        let b_exact = 16.0 * 2.0 * PI * (g0 * g0 + (2.0 * g0 * g1 + g1 * g1) * s);
        assert!(
            rel(ai, a_exact) < 1e-9,
            "A at w tau = {a}: {ai} vs {a_exact}"
        );
        assert!(
            rel(bi, b_exact) < 1e-10,
            "B at w tau = {a}: {bi} vs {b_exact}"
        );
    }
    let (a0, b0) = angular_integrals(&m, 20.0, 0.0);
    assert_eq!(a0, 0.0);
    assert!(rel(b0, 2.0 * PI * 16.0 * g0 * g0) < 1e-12);
}

#[test]
fn c2_factor_is_the_line_scan_integral() {
    assert!(rel(c2_factor(0.5), 0.5) < 1e-14);
    assert!(rel(c2_factor(1.0), 2.0 / PI) < 1e-14);
    assert!(rel(c2_factor(0.0), 1.0 / PI) < 1e-14);
    // C1(q) = int dq_y C2(|q|) for C2 ~ q^-(2+2H): c(H) int (1+u^2)^-(1+H) du = 1. With
    // u = sinh(s) the integrand is cosh(s)^-(1+2H), smooth and exponentially decaying, where the
    // trapezoid rule converges spectrally.
    for h in [0.1, 0.35, 0.7, 0.95] {
        let step = 0.01;
        let integral: f64 = (-8000..=8000)
            .map(|i| (i as f64 * step).cosh().powf(-(1.0 + 2.0 * h)) * step)
            .sum();
        assert!(rel(c2_factor(h) * integral, 1.0) < 1e-12, "H = {h}");
    }
}

#[test]
fn hurst_estimate_recovers_power_law() {
    for h in [0.2, 0.55, 0.8] {
        let psd = self_affine_psd(0.02, 2048, h, 50e-6);
        assert!((estimate_hurst(&psd).unwrap() - h).abs() < 1e-10);
    }
    assert!(estimate_hurst(&sinusoid_psd(1e-6, 1e-3)).is_none());
}

#[test]
fn persson_2d_against_closed_form_ratios_and_direct_quadrature() {
    // Incompressible SLS, P = 1 (huge p0): at low velocity Im E ~ eta w, so A(w) = pi Im E(w)
    // and mu_2d/mu_1d = pi c(H)/2; at high velocity Im E ~ C/w, A(w) = 2 pi Im E(w) and the
    // ratio is pi c(H).
    let m = sls(1e30);
    let psd = self_affine_psd(0.01, 512, 0.8, 30e-6);
    let (q_lo, q_hi) = (psd.q[0], psd.q[psd.q.len() - 1]);
    let p0 = 1e12;
    for h in [0.5, 0.8] {
        let opt = PerssonOptions { hurst: Some(h) };
        let c = c2_factor(h);
        let v_low = 1e-5 / (q_hi * 4e-4);
        let ratio = persson_2d(&psd, &m, p0, v_low, 20.0, &opt).unwrap().mu
            / persson_1d(&psd, &m, p0, v_low, 20.0).unwrap().mu;
        assert!(rel(ratio, PI * c / 2.0) < 1e-6, "low v, H = {h}: {ratio}");
        let v_high = 1e6 / (q_lo * 4e-4);
        let ratio = persson_2d(&psd, &m, p0, v_high, 20.0, &opt).unwrap().mu
            / persson_1d(&psd, &m, p0, v_high, 20.0).unwrap().mu;
        assert!(rel(ratio, PI * c) < 1e-5, "high v, H = {h}: {ratio}");
    }
    // The tabulated angular integrals against direct evaluation at every q, partial contact.
    let m = preset("high_tg_tread").unwrap();
    let psd = self_affine_psd(0.01, 256, 0.7, 40e-6);
    let (p0, v, t) = (3e5, 2e-3, 10.0);
    let opt = PerssonOptions { hurst: Some(0.7) };
    let r = persson_2d(&psd, &m, p0, v, t, &opt).unwrap();
    let c = c2_factor(0.7);
    let w = quadrature_weights(&psd.q);
    let (mut g, mut mu) = (0.0, 0.0);
    for ((&q, &c1), &wk) in psd.q.iter().zip(&psd.c1).zip(&w) {
        let (a, b) = angular_integrals(&m, t, q * v);
        let base = wk * q * q * c1;
        let gc = c / 8.0 * base * b / (p0 * p0);
        let p = libm::erf(0.5 / (g + 0.5 * gc).sqrt());
        mu += c / 2.0 * base * p * a / p0;
        g += gc;
    }
    assert!(rel(r.mu, mu) < 1e-7, "{} vs {mu}", r.mu);
    assert!(rel(r.g_total, g) < 1e-7);
    assert!(
        r.area > 0.0 && r.area < 0.9,
        "partial contact expected, area {}",
        r.area
    );
}

#[test]
fn persson_2d_elastic_area_is_the_1d_area_with_scaled_g() {
    // Elastic material: B = 2 pi E^2, so G_2d = pi c(H) G_1d.
    let mut m = sls(2e9);
    m.branches.clear();
    let psd = self_affine_psd(0.01, 1024, 0.6, 25e-6);
    let opt = PerssonOptions { hurst: None };
    let one = persson_1d(&psd, &m, 2e5, 0.01, 20.0).unwrap();
    let two = persson_2d(&psd, &m, 2e5, 0.01, 20.0, &opt).unwrap();
    let h = estimate_hurst(&psd).unwrap();
    assert!(rel(two.g_total, PI * c2_factor(h) * one.g_total) < 1e-10);
    assert!(rel(two.area, libm::erf(0.5 / two.g_total.sqrt())) < 1e-14);
    assert_eq!(one.mu, 0.0);
    assert_eq!(two.mu, 0.0);
}

#[test]
fn persson_velocity_limits_and_area_trends() {
    let m = preset("filled_sbr").unwrap();
    let psd = self_affine_psd(0.01, 1024, 0.8, 40e-6);
    let opt = PerssonOptions::default();
    let p0 = 2e5;
    let at = |v: f64| {
        (
            persson_1d(&psd, &m, p0, v, 20.0).unwrap(),
            persson_2d(&psd, &m, p0, v, 20.0, &opt).unwrap(),
        )
    };
    // Peak friction over the velocity range.
    let peak = (-8..=4)
        .map(|k| at(10f64.powi(k)))
        .fold((0.0f64, 0.0f64), |acc, (a, b)| {
            (acc.0.max(a.mu), acc.1.max(b.mu))
        });
    assert!(peak.0 > 0.05 && peak.1 > 0.05, "peak {peak:?}");
    // v -> 0: every q v tau << 1 (tau up to 5e3 s, q up to 3.2e5 rad/m).
    let (slow_1d, slow_2d) = at(1e-15);
    assert!(slow_1d.mu < 1e-3 * peak.0 && slow_2d.mu < 1e-3 * peak.1);
    let (zero_1d, zero_2d) = at(0.0);
    assert_eq!((zero_1d.mu, zero_2d.mu), (0.0, 0.0));
    // v -> inf: every q v tau >> 1 (tau down to 5e-14 s, q from 628 rad/m).
    let (fast_1d, fast_2d) = at(1e14);
    assert!(fast_1d.mu < 1e-3 * peak.0 && fast_2d.mu < 1e-3 * peak.1);
    // The rubber stiffens with velocity: the contact area falls.
    let mut previous = (1.0, 1.0);
    for v in [1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2] {
        let (a, b) = at(v);
        assert!(a.area < previous.0 && b.area < previous.1, "v = {v}");
        assert!(a.area > 0.0 && b.area > 0.0);
        previous = (a.area, b.area);
    }
    // High pressure: full contact.
    let r = persson_1d(&psd, &m, 1e11, 1e-2, 20.0).unwrap();
    let s = persson_2d(&psd, &m, 1e11, 1e-2, 20.0, &opt).unwrap();
    assert!(r.area > 1.0 - 1e-9 && s.area > 1.0 - 1e-9);
    // Hotter rubber is softer at the same velocity: more contact.
    let cold = persson_1d(&psd, &m, p0, 1e-2, 0.0).unwrap().area;
    let hot = persson_1d(&psd, &m, p0, 1e-2, 60.0).unwrap().area;
    assert!(hot > cold);
}

#[test]
fn theory_curve_rows_and_input_errors() {
    let m = preset("soft_tread").unwrap();
    let (h0, lambda) = (5e-6, 1e-3);
    let psd = sinusoid_psd(h0, lambda);
    let s = Some(Sinusoid {
        amplitude: h0,
        wavelength: lambda,
    });
    let vs = [1e-4, 1e-2, 1.0];
    let rows = theory_curve(&psd, &m, 1e8, 20.0, &vs, s, &PerssonOptions::default()).unwrap();
    assert_eq!(rows.len(), 3);
    for (row, &v) in rows.iter().zip(&vs) {
        assert_eq!(row.velocity, v);
        let exact = row.mu_exact.unwrap();
        assert!(rel(row.mu_persson_1d, exact) < 1e-12);
        assert!(row.area_persson_1d > 0.999_999 && row.area_persson_2d > 0.999_999);
    }
    // Low pressure: not in full contact, no exact value.
    let rows = theory_curve(&psd, &m, 1e3, 20.0, &vs, s, &PerssonOptions::default()).unwrap();
    assert!(
        rows.iter()
            .all(|r| r.mu_exact.is_none() && r.area_persson_1d < 1.0)
    );

    let opt = PerssonOptions::default();
    let empty = Psd {
        q: vec![],
        c1: vec![],
    };
    assert!(matches!(
        persson_1d(&empty, &m, 1e5, 1.0, 20.0),
        Err(TheoryError::Psd(_))
    ));
    let unsorted = Psd {
        q: vec![2.0, 1.0],
        c1: vec![1e-12, 1e-12],
    };
    let err = persson_1d(&unsorted, &m, 1e5, 1.0, 20.0).unwrap_err();
    assert!(err.to_string().contains("q[1]"), "{err}");
    let negative = Psd {
        q: vec![1.0, 2.0],
        c1: vec![1e-12, -1e-12],
    };
    assert!(
        persson_1d(&negative, &m, 1e5, 1.0, 20.0)
            .unwrap_err()
            .to_string()
            .contains("c1[1]")
    );
    assert!(matches!(
        persson_1d(&psd, &m, 0.0, 1.0, 20.0),
        Err(TheoryError::Pressure(_))
    ));
    assert!(matches!(
        persson_1d(&psd, &m, 1e5, -1.0, 20.0),
        Err(TheoryError::Velocity(_))
    ));
    assert!(matches!(
        persson_2d(&psd, &m, 1e5, 1.0, -90.0, &opt),
        Err(TheoryError::Material(_))
    ));
    let bad_h = PerssonOptions { hurst: Some(1.5) };
    assert!(matches!(
        persson_2d(&psd, &m, 1e5, 1.0, 20.0, &bad_h),
        Err(TheoryError::Hurst(_))
    ));
    let mut broken = m.clone();
    broken.bulk_modulus = -1.0;
    let err = theory_curve(&psd, &broken, 1e5, 20.0, &vs, None, &opt).unwrap_err();
    assert!(err.to_string().contains("bulk_modulus"), "{err}");
}
