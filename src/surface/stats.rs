//! Profile statistics.
//!
//! Definitions used (heights `z_i`, mean `zbar`, `n` samples, step `dx`):
//!
//! * `Rq = sqrt( (1/n) sum (z_i - zbar)^2 )`, `Ra = (1/n) sum |z_i - zbar|` (ISO 4287).
//! * `Rz`: the profile is cut into 5 consecutive segments of (nearly) equal sample counts; `Rz`
//!   is the mean of the 5 peak-to-valley heights `max z - min z` of the segments (ISO 4287 with 5
//!   sampling lengths). Records with fewer than 10 samples use one segment.
//! * rms slope and rms curvature: second-order central differences of the *interior* samples,
//!   `z'_i = (z_{i+1} - z_{i-1}) / (2 dx)` and `z''_i = (z_{i+1} - 2 z_i + z_{i-1}) / dx^2`,
//!   `i = 1 .. n-2`. Not periodic on purpose: a measured record, even detrended, does not join
//!   smoothly at its ends, and one wrap-around jump of a few mm over one step would dominate the
//!   statistics. (The periodic spectral moments are [`crate::surface::Psd::moment`].) For a
//!   sinusoid of wavenumber `k` the differences see `sin(k dx)/dx` and `(2 - 2 cos(k dx))/dx^2`
//!   instead of `k` and `k^2`: within 1 % when `k dx < 0.25`, i.e. 25 samples per wavelength.
//! * Height-difference correlation `C_z(l) = <(z(x + l) - z(x))^2>`, averaged over all pairs
//!   inside the record (not wrapped), computed for all lags at once by a zero-padded FFT.
//!   For a self-affine profile `C_z(l) ~ l^(2H)`.

use serde::Serialize;

use super::Profile;
use super::psd::{inverse_spectrum, spectrum};

/// The statistics reported for a profile (SI units: m, m/m, 1/m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceStats {
    /// Number of samples.
    pub points: usize,
    /// Sampling step (m).
    pub spacing: f64,
    /// Period `n dx` (m).
    pub length: f64,
    /// Rms height about the mean (m).
    pub rq: f64,
    /// Mean absolute height about the mean (m).
    pub ra: f64,
    /// Mean peak-to-valley height of 5 segments (m).
    pub rz: f64,
    /// Rms slope (central differences, interior).
    pub rms_slope: f64,
    /// Rms curvature (1/m, central second differences, interior).
    pub rms_curvature: f64,
    /// Heights that were missing in the source and were filled.
    pub dropouts: usize,
}

fn mean(z: &[f64]) -> f64 {
    if z.is_empty() {
        0.0
    } else {
        z.iter().sum::<f64>() / z.len() as f64
    }
}

/// Rms height about the mean (m); 0 for an empty slice.
pub fn rq(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    let m = mean(z);
    (z.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / z.len() as f64).sqrt()
}

/// Mean absolute deviation from the mean (m).
pub fn ra(z: &[f64]) -> f64 {
    if z.is_empty() {
        return 0.0;
    }
    let m = mean(z);
    z.iter().map(|v| (v - m).abs()).sum::<f64>() / z.len() as f64
}

/// Mean of the peak-to-valley heights of 5 consecutive segments (1 segment below 10 samples).
pub fn rz(z: &[f64]) -> f64 {
    let n = z.len();
    if n == 0 {
        return 0.0;
    }
    let segs = if n >= 10 { 5 } else { 1 };
    let mut total = 0.0;
    for s in 0..segs {
        let (a, b) = (s * n / segs, (s + 1) * n / segs);
        let (lo, hi) = z[a..b]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        total += hi - lo;
    }
    total / segs as f64
}

/// Rms slope from central differences of the interior samples; 0 below 3 samples.
pub fn rms_slope(z: &[f64], dx: f64) -> f64 {
    let n = z.len();
    if n < 3 {
        return 0.0;
    }
    let s: f64 = z
        .windows(3)
        .map(|w| {
            let d = (w[2] - w[0]) / (2.0 * dx);
            d * d
        })
        .sum();
    (s / (n - 2) as f64).sqrt()
}

/// Rms curvature (1/m) from central second differences of the interior samples.
pub fn rms_curvature(z: &[f64], dx: f64) -> f64 {
    let n = z.len();
    if n < 3 {
        return 0.0;
    }
    let s: f64 = z
        .windows(3)
        .map(|w| {
            let d = (w[2] - 2.0 * w[1] + w[0]) / (dx * dx);
            d * d
        })
        .sum();
    (s / (n - 2) as f64).sqrt()
}

/// All statistics of [`SurfaceStats`] in one pass per quantity.
pub fn surface_stats(p: &Profile) -> SurfaceStats {
    SurfaceStats {
        points: p.points(),
        spacing: p.dx,
        length: p.len(),
        rq: rq(&p.z),
        ra: ra(&p.z),
        rz: rz(&p.z),
        rms_slope: rms_slope(&p.z, p.dx),
        rms_curvature: rms_curvature(&p.z, p.dx),
        dropouts: p.dropouts,
    }
}

/// Height-difference correlation `C_z(l)` at a set of lags.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeightDifferenceCorrelation {
    /// Lags (m), ascending.
    pub l: Vec<f64>,
    /// `C_z(l)` (m^2).
    pub cz: Vec<f64>,
}

/// `C_z(m dx) = 1/(n-m) sum_{j < n-m} (z_{j+m} - z_j)^2` for every lag `m = 0 .. n-1` (m^2),
/// by the linear (zero-padded) autocorrelation: `sum (z_{j+m} - z_j)^2 = S_tail(m) + S_head(m) -
/// 2 A(m)`, `A(m) = sum_{j<n-m} z_j z_{j+m}`, from an FFT of length `>= 2n`.
pub fn height_difference_all_lags(z: &[f64]) -> Vec<f64> {
    let n = z.len();
    if n == 0 {
        return Vec::new();
    }
    let m0 = mean(z);
    let y: Vec<f64> = z.iter().map(|v| v - m0).collect();
    let len = (2 * n).next_power_of_two();
    let mut padded = vec![0.0; len];
    padded[..n].copy_from_slice(&y);
    let mut spec = spectrum(&padded);
    for c in spec.iter_mut() {
        *c = num_complex::Complex::new(c.norm_sqr(), 0.0);
    }
    let acf = inverse_spectrum(&spec, len);
    // prefix sums of y^2
    let mut pre = vec![0.0; n + 1];
    for i in 0..n {
        pre[i + 1] = pre[i] + y[i] * y[i];
    }
    let total = pre[n];
    (0..n)
        .map(|m| {
            if m == 0 {
                return 0.0;
            }
            let head = pre[n - m]; // sum_{j < n-m} y_j^2
            let tail = total - pre[m]; // sum_{j >= m} y_j^2
            ((head + tail - 2.0 * acf[m]) / (n - m) as f64).max(0.0)
        })
        .collect()
}

/// `C_z(l)` at about `per_decade` logarithmically spaced lags per decade from `dx` to half the
/// record (integer multiples of `dx`, without repeats).
pub fn height_difference_correlation(
    p: &Profile,
    per_decade: usize,
) -> HeightDifferenceCorrelation {
    let n = p.z.len();
    let all = height_difference_all_lags(&p.z);
    let mut out = HeightDifferenceCorrelation {
        l: Vec::new(),
        cz: Vec::new(),
    };
    if n < 4 || per_decade == 0 {
        return out;
    }
    let max = n / 2;
    let mut last = 0usize;
    let mut t = 0.0f64;
    loop {
        let m = 10f64.powf(t / per_decade as f64).round() as usize;
        if m > max {
            break;
        }
        if m > last {
            out.l.push(m as f64 * p.dx);
            out.cz.push(all[m]);
            last = m;
        }
        t += 1.0;
    }
    out
}
