//! Physics of the surface module: statistics, PSD convention, scale split, band windows and the
//! self-affine generator, against closed forms.

use std::f64::consts::PI;

use rfx::surface::stats::{height_difference_all_lags, rms_curvature, rms_slope};
use rfx::surface::{
    Profile, SelfAffine, band_window, default_shortest_wavelength, height_difference_correlation,
    psd, self_affine, split_scales, surface_report, surface_stats,
};

/// `sum_i a_i cos(2 pi x / lambda_i + phi_i)` sampled at `x = j L / n`.
fn cosines(l: f64, n: usize, modes: &[(f64, f64, f64)]) -> Profile {
    let dx = l / n as f64;
    let z = (0..n)
        .map(|j| {
            let x = j as f64 * dx;
            modes
                .iter()
                .map(|&(a, lam, ph)| a * (2.0 * PI * x / lam + ph).cos())
                .sum()
        })
        .collect();
    Profile {
        dx,
        z,
        x0: 0.0,
        dropouts: 0,
        source: "test cosines".into(),
    }
}

fn fine_road(seed: u64) -> Profile {
    self_affine(&SelfAffine {
        hurst: 0.8,
        rms_height: 0.4e-3,
        length: 0.1,
        points: 8192,
        long_cutoff: 0.05,
        rolloff: 0.01,
        short_cutoff: 0.1e-3,
        seed,
    })
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sinusoid_rq_ra_rz_closed_forms() {
    let a = 3.0e-6;
    let p = Profile::sinusoid(a, 1.0e-3, 4096);
    let s = surface_stats(&p);
    assert!(rel(s.rq, a / 2f64.sqrt()) < 1e-12, "rq {}", s.rq);
    // Ra: the sampled mean of |cos| converges as 1/n^2 to 2/pi.
    assert!(rel(s.ra, 2.0 * a / PI) < 1e-6, "ra {}", s.ra);
    // Rz on 10 whole periods: each of the 5 segments holds 2 periods, so peak-to-valley 2a.
    let q = cosines(10.0e-3, 10 * 400, &[(a, 1.0e-3, 0.0)]);
    assert!(rel(surface_stats(&q).rz, 2.0 * a) < 1e-12);
    assert_eq!(s.points, 4096);
    assert!(rel(s.length, 1.0e-3) < 1e-15);
}

#[test]
fn slope_and_curvature_of_a_sinusoid() {
    let (a, lam, n) = (2.0e-6, 1.0e-3, 20 * 512);
    let p = cosines(20.0 * lam, n, &[(a, lam, 0.3)]);
    let k = 2.0 * PI / lam;
    let (s, c) = (rms_slope(&p.z, p.dx), rms_curvature(&p.z, p.dx));
    // Central differences see sin(k dx)/dx and (2 - 2 cos k dx)/dx^2 exactly; the interior-only
    // average over 20 periods leaves an O(1/n) remainder.
    let s_discrete = a * (k * p.dx).sin() / p.dx / 2f64.sqrt();
    let c_discrete = a * (2.0 - 2.0 * (k * p.dx).cos()) / (p.dx * p.dx) / 2f64.sqrt();
    assert!(rel(s, s_discrete) < 2e-4, "{s} vs {s_discrete}");
    assert!(rel(c, c_discrete) < 2e-4, "{c} vs {c_discrete}");
    // ... and the continuum values a k / sqrt 2, a k^2 / sqrt 2 to O((k dx)^2).
    assert!(rel(s, a * k / 2f64.sqrt()) < 1e-4);
    assert!(rel(c, a * k * k / 2f64.sqrt()) < 1e-4);
    // The spectral moments give the continuum values exactly for a band-limited profile.
    let m = psd(&p);
    assert!(rel(m.moment(1).sqrt(), a * k / 2f64.sqrt()) < 1e-10);
    assert!(rel(m.moment(2).sqrt(), a * k * k / 2f64.sqrt()) < 1e-10);
}

#[test]
fn psd_parseval_to_1e12() {
    for (n, seed) in [(8192usize, 1u64), (8191, 2), (1000, 3)] {
        let g = self_affine(&SelfAffine {
            hurst: 0.6,
            rms_height: 1.0e-3,
            length: 0.2,
            points: n,
            long_cutoff: 0.2,
            rolloff: 0.02,
            short_cutoff: 2.0 * 0.2 / n as f64,
            seed,
        })
        .unwrap();
        // Add a mean and a non-band-limited ramp so the test is not about generated data only.
        let mut p = g.clone();
        for (i, v) in p.z.iter_mut().enumerate() {
            *v += 5e-3 + 1e-4 * (i as f64 / n as f64) + 1e-5 * ((i * 7919) % 13) as f64;
        }
        let rq = surface_stats(&p).rq;
        let s = psd(&p);
        let sum = 2.0 * s.c1.iter().sum::<f64>() * s.dq();
        assert!(rel(sum, rq * rq) < 1e-12, "n={n}: {sum} vs {}", rq * rq);
        assert_eq!(s.q.len(), n / 2);
        assert!(rel(s.dq(), 2.0 * PI / p.len()) < 1e-15);
    }
}

#[test]
fn psd_of_a_sinusoid_is_one_line() {
    let (a, lam) = (1.0e-6, 2.0e-3);
    let p = cosines(8.0 * lam, 1024, &[(a, lam, 1.1)]);
    let s = psd(&p);
    let k_line = 8; // L / lambda
    let q_line = s.q[k_line - 1];
    assert!(rel(q_line, 2.0 * PI / lam) < 1e-14);
    // a^2/2 = 2 C1 dq at the line, nothing elsewhere.
    assert!(rel(2.0 * s.c1[k_line - 1] * s.dq(), a * a / 2.0) < 1e-12);
    let elsewhere: f64 =
        s.c1.iter()
            .enumerate()
            .filter(|(i, _)| *i != k_line - 1)
            .map(|(_, c)| c)
            .sum();
    assert!(elsewhere * s.dq() < 1e-24 * a * a);
    // C1 = |Z|^2 dx^2 / (2 pi L) in absolute terms: a / 2 amplitude per side.
    let expected_c1 = (a * a / 4.0) * p.len() / (2.0 * PI);
    assert!(rel(s.c1[k_line - 1], expected_c1) < 1e-12);
}

#[test]
fn log_binned_psd_keeps_the_power_law() {
    let p = fine_road(5);
    let s = psd(&p);
    let b = s.log_binned(10);
    assert!(b.q.len() < s.q.len() && b.q.len() > 20);
    assert!(b.q.windows(2).all(|w| w[1] > w[0]));
    // In the self-affine range the binned spectrum follows q^-(1+2H) too.
    let f = b
        .power_law_fit(2.0 * PI / 0.008, 2.0 * PI / 0.2e-3)
        .unwrap();
    assert!(
        (f.hurst() - 0.8).abs() < 0.03,
        "H from binned PSD {}",
        f.hurst()
    );
}

#[test]
fn generator_hurst_exponent_from_psd_slope() {
    // 1D line profile: C1 ~ q^-(1 + 2H) between the roll-off and the short cut-off.
    for &h in &[0.3, 0.5, 0.8, 1.0] {
        let g = SelfAffine {
            hurst: h,
            rms_height: 0.5e-3,
            length: 0.1,
            points: 4096,
            long_cutoff: 0.1,
            rolloff: 0.01,
            short_cutoff: 0.2e-3,
            seed: 11,
        };
        let p = self_affine(&g).unwrap();
        let s = psd(&p);
        let f = s
            .power_law_fit(2.0 * PI / g.rolloff, 2.0 * PI / g.short_cutoff)
            .unwrap();
        assert!(
            (f.exponent + 1.0 + 2.0 * h).abs() < 1e-9,
            "H={h}: {}",
            f.exponent
        );
        assert!((f.hurst() - h).abs() < 1e-9);
        // Roll-off plateau flat, nothing beyond the cut-offs.
        let plateau: Vec<f64> =
            s.q.iter()
                .zip(&s.c1)
                .filter(|(q, _)| **q < 2.0 * PI / g.rolloff * 0.999)
                .map(|(_, c)| *c)
                .collect();
        assert!(plateau.iter().all(|c| rel(*c, plateau[0]) < 1e-9));
        let beyond: f64 =
            s.q.iter()
                .zip(&s.c1)
                .filter(|(q, _)| **q > 2.0 * PI / g.short_cutoff * 1.001)
                .map(|(_, c)| *c)
                .sum();
        assert!(beyond * s.dq() < 1e-26);
        // Rms height exactly as asked.
        assert!(rel(surface_stats(&p).rq, g.rms_height) < 1e-12);
    }
}

#[test]
fn generator_hurst_exponent_from_height_difference_correlation() {
    // Real-space check, independent of the PSD convention: C_z(l) ~ l^(2H) for lags well inside
    // the self-affine range (short cut-off << l << roll-off). Random phases make it noisy, so a
    // loose tolerance and an average over seeds.
    let h = 0.7;
    let mut est = 0.0;
    let seeds = [1u64, 2, 3, 4];
    for &seed in &seeds {
        let p = self_affine(&SelfAffine {
            hurst: h,
            rms_height: 1.0e-3,
            length: 1.0,
            points: 1 << 16,
            long_cutoff: 1.0,
            rolloff: 0.5,
            short_cutoff: 4.0 * 1.0 / (1 << 16) as f64,
            seed,
        })
        .unwrap();
        let c = height_difference_correlation(&p, 10);
        let pts: Vec<(f64, f64)> =
            c.l.iter()
                .zip(&c.cz)
                .filter(|(l, _)| **l >= 1e-3 && **l <= 3e-2)
                .map(|(l, v)| (l.ln(), v.ln()))
                .collect();
        let n = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        est += slope / 2.0 / seeds.len() as f64;
    }
    assert!((est - h).abs() < 0.05, "H from C_z = {est}");
}

#[test]
fn height_difference_correlation_matches_direct_sum_and_sinusoid() {
    let p = fine_road(9);
    let z = &p.z[..3000];
    let fast = height_difference_all_lags(z);
    for &m in &[1usize, 2, 17, 500, 2999] {
        let direct: f64 = (0..z.len() - m)
            .map(|j| (z[j + m] - z[j]).powi(2))
            .sum::<f64>()
            / (z.len() - m) as f64;
        assert!(
            rel(fast[m], direct) < 1e-9,
            "lag {m}: {} vs {direct}",
            fast[m]
        );
    }
    // Sinusoid: C_z(l) -> a^2 (1 - cos k l) (exact for the periodic mean; here the pair average
    // over 100 periods leaves a small remainder).
    let (a, lam) = (1.0e-6, 1.0e-3);
    let s = cosines(100.0 * lam, 100 * 64, &[(a, lam, 0.0)]);
    let c = height_difference_all_lags(&s.z);
    for &m in &[1usize, 8, 16, 32, 50] {
        let l = m as f64 * s.dx;
        let exact = a * a * (1.0 - (2.0 * PI * l / lam).cos());
        assert!((c[m] - exact).abs() < 2e-2 * a * a, "lag {m}");
    }
}

#[test]
fn scale_split_sums_back_exactly() {
    let p = fine_road(21);
    let cut = [5e-3, 1e-3, 0.3e-3];
    for shortest in [None, Some(2.0 * p.dx)] {
        let scales = split_scales(&p, &cut, shortest).unwrap();
        assert_eq!(scales.len(), 4);
        let scale = p.z.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for i in 0..p.points() {
            let sum: f64 = scales.iter().map(|s| s.z[i]).sum();
            assert!((sum - p.z[i]).abs() < 1e-12 * scale, "sample {i}");
        }
    }
}

#[test]
fn scale_split_bands_are_sharp_and_orthogonal() {
    let p = fine_road(22);
    let cut = [5e-3, 1e-3];
    assert!(rel(default_shortest_wavelength(p.dx), 6.0 * p.dx) < 1e-15);
    // A lambda_min inside the generated band (0.1 mm .. 50 mm) so that the low-pass bites.
    let lmin = 0.2e-3;
    let scales = split_scales(&p, &cut, Some(lmin)).unwrap();
    let full = psd(&p);
    let bounds = [(cut[0], f64::INFINITY), (cut[1], cut[0]), (lmin, cut[1])];
    let mut rq2 = 0.0;
    let total = surface_stats(&p).rq.powi(2);
    for (s, &(short, long)) in scales.iter().zip(&bounds) {
        let ps = psd(s);
        for ((q, c), cf) in ps.q.iter().zip(&ps.c1).zip(&full.c1) {
            let lam = 2.0 * PI / q;
            if lam >= short * (1.0 - 1e-9) && lam < long * (1.0 - 1e-9) {
                assert!(
                    (c - cf).abs() <= 1e-9 * cf + 1e-26 * total / ps.dq(),
                    "kept mode altered at lambda {lam}"
                );
            } else {
                assert!(*c * ps.dq() < 1e-26 * total, "leak at lambda {lam}");
            }
        }
        rq2 += surface_stats(s).rq.powi(2);
    }
    // Sum of the scales' Rq^2 = Rq^2 of the low-passed profile = 2 sum_{lambda >= lmin} C1 dq.
    let low: f64 = 2.0
        * full.dq()
        * full
            .q
            .iter()
            .zip(&full.c1)
            .filter(|(q, _)| 2.0 * PI / **q >= lmin * (1.0 - 1e-9))
            .map(|(_, c)| c)
            .sum::<f64>();
    assert!(rel(rq2, low) < 1e-10);
    assert!(low < surface_stats(&p).rq.powi(2));
    // Report: one entry per scale, same rq.
    let r = surface_report(&p, &cut, Some(lmin)).unwrap();
    assert_eq!(r.scales.len(), 3);
    for (info, s) in r.scales.iter().zip(&scales) {
        assert!(rel(info.rq, surface_stats(s).rq) < 1e-12);
    }
    assert!(rel(r.scales[0].longest_wavelength, p.len()) < 1e-15);
    assert_eq!(r.scales[2].shortest_wavelength, lmin);
}

#[test]
fn split_rejects_bad_cutoffs() {
    let p = fine_road(1);
    let e = split_scales(&p, &[1e-3, 5e-3], None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cutoffs[1]") && e.contains("decreasing"), "{e}");
    let e = split_scales(&p, &[1e-3], Some(2e-3))
        .unwrap_err()
        .to_string();
    assert!(e.contains("shortest_wavelength"), "{e}");
    assert!(split_scales(&p, &[-1.0], None).is_err());
    assert!(split_scales(&p, &[f64::NAN], None).is_err());
}

#[test]
fn band_window_keeps_only_its_band() {
    // Three cosines with whole periods in a 40 mm sub-window starting at x = 10 mm.
    let (l, n) = (0.1, 10_000);
    let modes = [(50e-6, 20e-3, 0.4), (10e-6, 4e-3, 1.3), (2e-6, 0.5e-3, 2.0)];
    let p = cosines(l, n, &modes);
    let (x_start, length) = (0.01, 0.04);
    for points in [400usize, 333, 1024] {
        let w = band_window(&p, x_start, length, Some(10e-3), 1e-3, points).unwrap();
        assert_eq!(w.points(), points);
        assert!(rel(w.len(), length) < 1e-12);
        assert!((w.x0 - x_start).abs() < 1e-12);
        let (a, lam, ph) = modes[1];
        for (j, v) in w.z.iter().enumerate() {
            let x = w.x0 + j as f64 * w.dx;
            let exact = a * (2.0 * PI * x / lam + ph).cos();
            assert!((v - exact).abs() < 1e-9 * a, "points {points}, sample {j}");
        }
    }
    // Open upper band: the long mode is kept as well.
    let w = band_window(&p, x_start, length, None, 1e-3, 800).unwrap();
    for (j, v) in w.z.iter().enumerate() {
        let x = w.x0 + j as f64 * w.dx;
        let exact: f64 = modes[..2]
            .iter()
            .map(|&(a, lam, ph)| a * (2.0 * PI * x / lam + ph).cos())
            .sum();
        assert!((v - exact).abs() < 1e-9 * modes[0].0);
    }
    // Too few points for the band's shortest mode.
    let e = band_window(&p, x_start, length, Some(10e-3), 1e-3, 60).unwrap_err();
    assert!(e.to_string().contains("points"), "{e}");
}

#[test]
fn band_window_removes_the_window_trend_and_wraps() {
    // A pure ramp: the window's own linear trend is removed, nothing is left.
    let n = 2000;
    let p = Profile {
        dx: 1e-5,
        z: (0..n).map(|i| 1e-3 + 2e-6 * i as f64).collect(),
        x0: 0.0,
        dropouts: 0,
        source: "ramp".into(),
    };
    let w = band_window(&p, 3e-3, 8e-3, None, 1e-4, 500).unwrap();
    assert!(w.z.iter().all(|v| v.abs() < 1e-15), "{:?}", &w.z[..3]);
    // Periodic wrap: a window starting near the end continues at the start.
    let q = cosines(0.02, 2000, &[(1e-6, 2e-3, 0.0)]);
    let w = band_window(&q, 0.015, 0.01, None, 0.5e-3, 200).unwrap();
    for (j, v) in w.z.iter().enumerate() {
        let x = 0.015 + j as f64 * w.dx;
        assert!((v - 1e-6 * (2.0 * PI * x / 2e-3).cos()).abs() < 1e-12);
    }
}

#[test]
fn generator_is_reproducible_and_validates() {
    let a = fine_road(7);
    let b = fine_road(7);
    let c = fine_road(8);
    assert_eq!(a.z, b.z);
    assert_ne!(a.z, c.z);
    let bad = SelfAffine {
        hurst: 1.5,
        rms_height: 1e-3,
        length: 0.1,
        points: 1000,
        long_cutoff: 0.1,
        rolloff: 0.01,
        short_cutoff: 1e-3,
        seed: 0,
    };
    let e = self_affine(&bad).unwrap_err().to_string();
    assert!(e.contains("hurst"), "{e}");
    let e = self_affine(&SelfAffine {
        hurst: 0.5,
        short_cutoff: 1e-4,
        ..bad.clone()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("short_cutoff"), "{e}");
    let e = self_affine(&SelfAffine {
        hurst: 0.5,
        long_cutoff: 0.2,
        ..bad
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("long_cutoff"), "{e}");
}
