//! Linear viscoelasticity of the Prony model against closed forms, WLF shift, relaxation modulus,
//! validation messages and the Havriliak-Negami curve.

use num_complex::Complex64;
use rfx::material::{AdhesionLaw, Branch, HavriliakNegami, Material, MaterialError, Wlf};
use std::f64::consts::PI;

/// A standard linear solid: one branch. Own parameters.
fn sls(bulk: f64) -> Material {
    Material {
        name: "sls".into(),
        shear_modulus: 1.3e6,
        bulk_modulus: bulk,
        branches: vec![Branch {
            shear_modulus: 7.7e6,
            relaxation_time: 2.5e-3,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sls_shear_modulus_matches_closed_form() {
    let m = sls(2e9);
    let (g0, g1, tau) = (1.3e6, 7.7e6, 2.5e-3);
    for k in -30..=30 {
        let w = 10f64.powf(k as f64 / 10.0) / tau;
        let x = w * tau;
        let g_storage = g0 + g1 * x * x / (1.0 + x * x);
        let g_loss = g1 * x / (1.0 + x * x);
        let g = m.complex_shear_modulus(w, 20.0);
        assert!(rel(g.re, g_storage) < 1e-13, "G' at w tau = {x}");
        assert!(rel(g.im, g_loss) < 1e-13, "G'' at w tau = {x}");
    }
}

#[test]
fn sls_loss_peak_is_at_unit_omega_tau() {
    let m = sls(2e9);
    let tau = 2.5e-3;
    // Fine log scan of G''.
    let mut best = (0.0, 0.0);
    for k in -4000..=4000 {
        let w = 10f64.powf(k as f64 / 2000.0) / tau;
        let g = m.complex_shear_modulus(w, 20.0).im;
        if g > best.1 {
            best = (w * tau, g);
        }
    }
    assert!((best.0 - 1.0).abs() < 2e-3, "peak at w tau = {}", best.0);
    assert!(rel(best.1, 7.7e6 / 2.0) < 1e-9, "peak G'' = {}", best.1);
}

#[test]
fn youngs_helpers_match_closed_form_in_hz() {
    let k = 2e9;
    let m = sls(k);
    let (g0, g1, tau) = (1.3e6, 7.7e6, 2.5e-3);
    for f in [1e-3, 0.3, 1.0, 63.66, 1e3, 1e6] {
        let x = 2.0 * PI * f * tau;
        let g = Complex64::new(g0 + g1 * x * x / (1.0 + x * x), g1 * x / (1.0 + x * x));
        let e = 9.0 * k * g / (3.0 * k + g);
        assert!(rel(m.storage_modulus(f, 20.0), e.re) < 1e-12);
        assert!(rel(m.loss_modulus(f, 20.0), e.im) < 1e-12);
        assert!(rel(m.tan_delta(f, 20.0), e.im / e.re) < 1e-12);
    }
    // Incompressible limit: E* = 3 G*, so the E'' peak sits at w tau = 1 too (f = 1/(2 pi tau)).
    let m = sls(1e30);
    let f_peak = 1.0 / (2.0 * PI * tau);
    let e_peak = m.loss_modulus(f_peak, 20.0);
    assert!(rel(e_peak, 3.0 * g1 / 2.0) < 1e-12);
    assert!(m.loss_modulus(f_peak * 1.01, 20.0) < e_peak);
    assert!(m.loss_modulus(f_peak / 1.01, 20.0) < e_peak);
}

#[test]
fn plane_strain_modulus_is_e_over_one_minus_nu_squared() {
    // Elastic check of E*/(1 - nu^2) = 4 G (3K + G)/(3K + 4G) with real moduli.
    let mut m = sls(5e6);
    m.branches.clear();
    let (g, k) = (1.3e6, 5e6);
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let ps = m.plane_strain_modulus(1.0, 20.0);
    assert!(rel(ps.re, e / (1.0 - nu * nu)) < 1e-13);
    assert_eq!(ps.im, 0.0);
}

#[test]
fn wlf_shift_factor_and_time_temperature_superposition() {
    let m = sls(2e9);
    let w = m.wlf;
    assert_eq!(w.shift_factor(20.0), 1.0);
    // Closed form at T = 30 C: log10 a_T = -8.86 * 10 / 111.6.
    let expected = 10f64.powf(-8.86 * 10.0 / 111.6);
    assert!(rel(m.shift_factor(30.0), expected) < 1e-14);
    assert!(m.shift_factor(0.0) > 1.0 && m.shift_factor(50.0) < 1.0);
    // Hot rubber at w behaves like reference rubber at w a_T.
    for t in [-20.0, 0.0, 35.0, 80.0] {
        let a = m.shift_factor(t);
        for omega in [0.1, 10.0, 1e3, 1e5] {
            let hot = m.complex_shear_modulus(omega, t);
            let reference = m.complex_shear_modulus(omega * a, 20.0);
            assert!((hot - reference).norm() / reference.norm() < 1e-12);
            // at_temperature gives the same material with shifted times.
            let shifted = m.at_temperature(t).complex_shear_modulus(omega, t);
            assert!((shifted - hot).norm() / hot.norm() < 1e-12);
        }
    }
    assert!(m.validate_temperature(-81.0).is_ok());
    let err = m.validate_temperature(-81.6).unwrap_err();
    assert!(matches!(err, MaterialError::Temperature { .. }));
    assert!(err.to_string().contains("wlf.c2"), "{err}");
    assert!(m.validate_temperature(f64::NAN).is_err());
}

#[test]
fn relaxation_modulus_limits() {
    let mut m = sls(2e9);
    m.branches.push(Branch {
        shear_modulus: 2.2e6,
        relaxation_time: 4.0,
    });
    assert!(rel(m.relaxation_modulus(0.0, 20.0), m.glassy_shear_modulus()) < 1e-15);
    assert!(rel(m.relaxation_modulus(1e6, 20.0), 1.3e6) < 1e-15);
    // One relaxation time of the fast branch later it has decayed to 1/e (the slow one barely).
    let g = m.relaxation_modulus(2.5e-3, 20.0);
    let expected = 1.3e6 + 7.7e6 / std::f64::consts::E + 2.2e6 * (-2.5e-3f64 / 4.0).exp();
    assert!(rel(g, expected) < 1e-14);
    // Monotone decreasing.
    let mut previous = f64::INFINITY;
    for k in -60..60 {
        let g = m.relaxation_modulus(10f64.powf(k as f64 / 10.0), 20.0);
        assert!(g <= previous);
        previous = g;
    }
    // Hotter rubber relaxes faster: G(t, 40 C) = G(t / a_T, 20 C) with a_T < 1.
    let a = m.shift_factor(40.0);
    assert!(
        rel(
            m.relaxation_modulus(1e-2, 40.0),
            m.relaxation_modulus(1e-2 / a, 20.0)
        ) < 1e-14
    );
    // Storage modulus from the relaxation modulus: G'(w) = G_eq + w int_0^inf (G(t) - G_eq) sin(w t) dt.
    let omega = 300.0;
    let n = 400_000;
    let t_max = 60.0;
    let h = t_max / n as f64;
    let mut integral = 0.0;
    for i in 0..=n {
        let t = i as f64 * h;
        // Simpson's rule.
        let weight = if i == 0 || i == n {
            1.0 / 3.0
        } else if i % 2 == 1 {
            4.0 / 3.0
        } else {
            2.0 / 3.0
        };
        integral += weight * (m.relaxation_modulus(t, 20.0) - 1.3e6) * (omega * t).sin();
    }
    let storage = 1.3e6 + omega * integral * h;
    assert!(rel(storage, m.complex_shear_modulus(omega, 20.0).re) < 1e-4);
}

#[test]
fn validation_names_the_field() {
    let good = Material {
        adhesion: Some(AdhesionLaw {
            tau0: 4e6,
            v0: 1e-3,
            c: 0.1,
        }),
        ..sls(2e9)
    };
    assert!(good.validate().is_ok());
    let mut m = good.clone();
    m.branches = vec![
        Branch {
            shear_modulus: 1e6,
            relaxation_time: 1e-3,
        },
        Branch {
            shear_modulus: 0.0,
            relaxation_time: 1e-2,
        },
        Branch {
            shear_modulus: 1e6,
            relaxation_time: -1.0,
        },
    ];
    let msg = m.validate().unwrap_err().to_string();
    assert!(msg.contains("branches[2].relaxation_time"), "{msg}");
    type Breaker = Box<dyn Fn(&mut Material)>;
    let cases: Vec<(Breaker, &str)> = vec![
        (Box::new(|m| m.shear_modulus = 0.0), "`shear_modulus`"),
        (Box::new(|m| m.bulk_modulus = f64::NAN), "`bulk_modulus`"),
        (
            Box::new(|m| m.branches[0].shear_modulus = -1.0),
            "branches[0].shear_modulus",
        ),
        (
            Box::new(|m| m.branches[0].relaxation_time = f64::INFINITY),
            "branches[0].relaxation_time",
        ),
        (Box::new(|m| m.wlf.c2 = -5.0), "wlf.c2"),
        (Box::new(|m| m.wlf.c1 = f64::NAN), "wlf.c1"),
        (
            Box::new(|m| m.wlf.reference_temperature = f64::INFINITY),
            "wlf.reference_temperature",
        ),
        (
            Box::new(|m| m.adhesion.as_mut().unwrap().v0 = 0.0),
            "adhesion.v0",
        ),
        (
            Box::new(|m| m.adhesion.as_mut().unwrap().tau0 = -1.0),
            "adhesion.tau0",
        ),
        (
            Box::new(|m| m.adhesion.as_mut().unwrap().c = f64::NAN),
            "adhesion.c",
        ),
    ];
    for (break_it, field) in cases {
        let mut m = good.clone();
        break_it(&mut m);
        let msg = m.validate().unwrap_err().to_string();
        assert!(msg.contains(field), "expected {field} in: {msg}");
        assert!(msg.contains("`sls`"), "material name missing: {msg}");
    }
}

#[test]
fn havriliak_negami_limits_and_debye_case() {
    let hn = HavriliakNegami {
        relaxed_modulus: 4e6,
        glassy_modulus: 900e6,
        tau: 3e-6,
        alpha: 0.55,
        beta: 0.3,
    };
    assert!(rel(hn.modulus(0.0).re, 4e6) < 1e-15);
    assert!(hn.modulus(1e-12).im >= 0.0);
    assert!(rel(hn.modulus(1e30).re, 900e6) < 1e-3);
    // Storage modulus rises monotonically, loss modulus positive.
    let mut previous = 0.0;
    for k in -40..=40 {
        let e = hn.modulus(10f64.powf(k as f64 / 4.0) / 3e-6);
        assert!(e.re > previous && e.im > 0.0);
        previous = e.re;
    }
    // alpha = beta = 1 is a Debye (standard linear solid) curve: closed form.
    let debye = HavriliakNegami {
        alpha: 1.0,
        beta: 1.0,
        ..hn
    };
    for x in [0.01, 0.5, 1.0, 2.0, 100.0] {
        let e = debye.modulus(x / 3e-6);
        let d = 896e6;
        assert!(rel(e.re, 4e6 + d * x * x / (1.0 + x * x)) < 1e-12);
        assert!(rel(e.im, d * x / (1.0 + x * x)) < 1e-12);
    }
    // Small-w asymptote: E - E_r ~ (E_g - E_r) beta (i w tau)^alpha.
    let w = 1e-6 / 3e-6;
    let asym =
        (900e6 - 4e6) * 0.3 * Complex64::from_polar((w * 3e-6f64).powf(0.55), 0.55 * PI / 2.0);
    let e = hn.modulus(w);
    assert!(rel(e.im, asym.im) < 1e-3);
}
