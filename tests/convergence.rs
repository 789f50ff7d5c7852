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
