//! Power spectral density of a periodic profile.
//!
//! Convention (the one of [`Psd`], PHYSICS.md section 2): two-sided `C1(q)`,
//!
//! ```text
//! C1(q) = 1/(2 pi L) |integral_0^L z(x) e^{-i q x} dx|^2,   h_rms^2 = integral C1(q) dq
//! ```
//!
//! discretised on the periodic window `L = n dx` with the DFT `Z_k = sum_j z_j e^{-2 pi i jk/n}`:
//! `q_k = 2 pi k / L`, `dq = 2 pi / L`, and
//!
//! ```text
//! C1(q_k) = dx^2 |Z_k|^2 / (2 pi L)        k = 1 .. ceil(n/2) - 1
//! C1(q_{n/2}) = dx^2 |Z_{n/2}|^2 / (4 pi L)   (Nyquist, n even: it has no mirror image)
//! ```
//!
//! so that Parseval's theorem reads exactly `(1/n) sum_j (z_j - mean)^2 = 2 sum_{k>=1} C1(q_k) dq`.
//! The mean (`k = 0`) is not listed. No window function is applied: the profile is periodic by
//! construction (a detrended measured record still has an end mismatch, whose leakage is a
//! `q^-2` tail well below road spectra except at the highest wavenumbers).
//!
//! For a self-affine profile with Hurst exponent `H`, `C1(q) ~ q^-(1 + 2H)` (the 1D
//! line-profile exponent; Persson's 2D isotropic `C2 ~ q^-(2 + 2H)`).

use std::sync::Arc;

use num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};

use super::{Profile, Psd};

/// Forward real DFT of `z` (length n): `n/2 + 1` coefficients `Z_k = sum_j z_j e^{-2 pi i jk/n}`.
pub fn spectrum(z: &[f64]) -> Vec<Complex<f64>> {
    let n = z.len();
    if n == 0 {
        return Vec::new();
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let fft: Arc<dyn RealToComplex<f64>> = planner.plan_fft_forward(n);
    let mut input = z.to_vec();
    let mut out = fft.make_output_vec();
    // Lengths come from the plan itself, so the transform cannot fail.
    fft.process(&mut input, &mut out)
        .expect("realfft buffers made by the plan");
    out
}

/// Inverse of [`spectrum`]: real samples of length `n` from `n/2 + 1` coefficients,
/// `z_j = (1/n) sum_k Z_k e^{2 pi i jk/n}` (imaginary parts of `Z_0` and, for even `n`,
/// `Z_{n/2}` are ignored).
pub fn inverse_spectrum(spec: &[Complex<f64>], n: usize) -> Vec<f64> {
    if n == 0 {
        return Vec::new();
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(n);
    let mut input = ifft.make_input_vec();
    for (d, s) in input.iter_mut().zip(spec) {
        *d = *s;
    }
    input[0].im = 0.0;
    if n.is_multiple_of(2)
        && let Some(last) = input.last_mut()
    {
        last.im = 0.0;
    }
    let mut out = ifft.make_output_vec();
    ifft.process(&mut input, &mut out)
        .expect("realfft buffers made by the plan, real DC and Nyquist");
    let s = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= s);
    out
}

/// The PSD `C1(q)` of the periodic profile (convention in the module doc).
pub fn psd(p: &Profile) -> Psd {
    let n = p.z.len();
    if n < 2 {
        return Psd {
            q: Vec::new(),
            c1: Vec::new(),
        };
    }
    let spec = spectrum(&p.z);
    let l = p.len();
    let dq = 2.0 * std::f64::consts::PI / l;
    let scale = p.dx * p.dx / (2.0 * std::f64::consts::PI * l);
    let kmax = n / 2;
    let mut q = Vec::with_capacity(kmax);
    let mut c1 = Vec::with_capacity(kmax);
    for (k, zk) in spec.iter().enumerate().take(kmax + 1).skip(1) {
        let nyquist = n.is_multiple_of(2) && k == kmax;
        q.push(k as f64 * dq);
        c1.push(scale * zk.norm_sqr() * if nyquist { 0.5 } else { 1.0 });
    }
    Psd { q, c1 }
}

/// A power law `C1 = prefactor * q^exponent` fitted by least squares in log-log.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PowerLawFit {
    /// The exponent (for a self-affine profile `-(1 + 2H)`).
    pub exponent: f64,
    /// `C1` at `q = 1 rad/m` (m^3).
    pub prefactor: f64,
    /// Points used.
    pub points: usize,
}

impl PowerLawFit {
    /// Hurst exponent of a 1D self-affine profile from the PSD exponent: `H = -(1 + exponent)/2`.
    pub fn hurst(&self) -> f64 {
        -0.5 * (1.0 + self.exponent)
    }
}

impl Psd {
    /// Wavenumber step `dq = 2 pi / L` of an unbinned PSD (the first wavenumber); 0 if empty.
    pub fn dq(&self) -> f64 {
        self.q.first().copied().unwrap_or(0.0)
    }

    /// `h_rms = sqrt(2 sum C1 dq)`, for an unbinned PSD from [`psd`].
    pub fn rms_height(&self) -> f64 {
        (2.0 * self.c1.iter().sum::<f64>() * self.dq()).sqrt()
    }

    /// Spectral moment `2 sum q^(2m) C1 dq` of an unbinned PSD: `m = 0` gives `h_rms^2`, `m = 1`
    /// the mean square slope of the trigonometric interpolant, `m = 2` the mean square curvature.
    pub fn moment(&self, m: i32) -> f64 {
        2.0 * self.dq()
            * self
                .q
                .iter()
                .zip(&self.c1)
                .map(|(q, c)| q.powi(2 * m) * c)
                .sum::<f64>()
    }

    /// Log-binned PSD for plots: `bins_per_decade` equal bins in `log10 q`; each non-empty bin
    /// gives the arithmetic mean of its `q` and of its `C1` (the mean, not a log mean, so that a
    /// bin's `C1` stays an unbiased estimate of the spectral density).
    pub fn log_binned(&self, bins_per_decade: usize) -> Psd {
        let mut out = Psd {
            q: Vec::new(),
            c1: Vec::new(),
        };
        let Some(&q0) = self.q.first() else {
            return out;
        };
        if q0 <= 0.0 || bins_per_decade == 0 {
            return self.clone();
        }
        let per = bins_per_decade as f64;
        let bin_of = |q: f64| ((q / q0).log10() * per + 1e-9).floor() as i64;
        let mut cur = i64::MIN;
        let (mut sq, mut sc, mut cnt) = (0.0, 0.0, 0usize);
        for (&q, &c) in self.q.iter().zip(&self.c1) {
            let b = bin_of(q);
            if b != cur && cnt > 0 {
                out.q.push(sq / cnt as f64);
                out.c1.push(sc / cnt as f64);
                sq = 0.0;
                sc = 0.0;
                cnt = 0;
            }
            cur = b;
            sq += q;
            sc += c;
            cnt += 1;
        }
        if cnt > 0 {
            out.q.push(sq / cnt as f64);
            out.c1.push(sc / cnt as f64);
        }
        out
    }

    /// Least-squares power law through the points with `q_min <= q <= q_max` and `C1 > 0`;
    /// `None` with fewer than two such points.
    pub fn power_law_fit(&self, q_min: f64, q_max: f64) -> Option<PowerLawFit> {
        let pts: Vec<(f64, f64)> = self
            .q
            .iter()
            .zip(&self.c1)
            .filter(|(q, c)| **q >= q_min && **q <= q_max && **c > 0.0)
            .map(|(q, c)| (q.ln(), c.ln()))
            .collect();
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len() as f64;
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let slope = sxy / sxx;
        Some(PowerLawFit {
            exponent: slope,
            prefactor: (my - slope * mx).exp(),
            points: pts.len(),
        })
    }
}
