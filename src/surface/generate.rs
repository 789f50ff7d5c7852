//! Synthetic self-affine road profiles by the random-phase method.
//!
//! Target PSD (two-sided `C1`, convention of [`crate::surface::Psd`]), with `q = 2 pi / lambda`,
//! `q_L = 2 pi / lambda_L` (long cut-off), `q_r = 2 pi / lambda_r` (roll-off) and
//! `q_s = 2 pi / lambda_s` (short cut-off):
//!
//! ```text
//! C1(q) = C0                          q_L <= q <  q_r     (roll-off plateau)
//! C1(q) = C0 (q / q_r)^-(1 + 2H)      q_r <= q <= q_s     (self-affine, Hurst exponent H)
//! C1(q) = 0                           otherwise
//! ```
//!
//! `C0` is set so that the rms height is `rms_height` exactly. Each DFT mode `k` inside the band
//! gets the amplitude that gives `C1(q_k)` exactly, `|Z_k| = n sqrt(C1 dq)` (`n sqrt(2 C1 dq)` at
//! the Nyquist mode, which is real), and a phase drawn uniformly in `[0, 2 pi)` from a ChaCha8
//! generator seeded with `seed` (the Nyquist mode a random sign). There is no amplitude scatter,
//! so the periodogram of the result *is* the target PSD, and the height distribution is close to
//! Gaussian by the central limit theorem. The profile is periodic with period `length`.

use std::f64::consts::PI;

use num_complex::Complex;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::psd::inverse_spectrum;
use super::{Profile, SurfaceError};

/// Parameters of a self-affine random-phase profile (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelfAffine {
    /// Hurst exponent `H` in (0, 1].
    pub hurst: f64,
    /// Rms height (m).
    pub rms_height: f64,
    /// Period / profile length (m).
    pub length: f64,
    /// Number of samples.
    pub points: usize,
    /// Longest wavelength present `lambda_L` (m), at most `length`.
    pub long_cutoff: f64,
    /// Roll-off wavelength `lambda_r` (m): the PSD is flat between `lambda_L` and `lambda_r`.
    pub rolloff: f64,
    /// Shortest wavelength present `lambda_s` (m), at least `2 length / points`.
    pub short_cutoff: f64,
    /// Random seed.
    pub seed: u64,
}

impl SelfAffine {
    fn check(&self) -> Result<(), SurfaceError> {
        let bad = |name: &str, v: f64, why: String| Err(SurfaceError::parameter(name, v, why));
        if !(self.hurst > 0.0 && self.hurst <= 1.0) {
            return bad("hurst", self.hurst, "must lie in (0, 1]".into());
        }
        if !(self.rms_height.is_finite() && self.rms_height > 0.0) {
            return bad("rms_height", self.rms_height, "must be > 0 (m)".into());
        }
        if !(self.length.is_finite() && self.length > 0.0) {
            return bad("length", self.length, "must be > 0 (m)".into());
        }
        if self.points < 4 {
            return Err(SurfaceError::parameter(
                "points",
                self.points,
                "must be at least 4",
            ));
        }
        let nyquist = 2.0 * self.length / self.points as f64;
        let tol = 1.0 + 1e-9;
        if !(self.long_cutoff > 0.0 && self.long_cutoff <= self.length * tol) {
            return bad(
                "long_cutoff",
                self.long_cutoff,
                format!("must lie in (0, length = {}] (m)", self.length),
            );
        }
        if !(self.rolloff > 0.0 && self.rolloff <= self.long_cutoff * tol) {
            return bad(
                "rolloff",
                self.rolloff,
                format!("must lie in (0, long_cutoff = {}] (m)", self.long_cutoff),
            );
        }
        if !(self.short_cutoff * tol >= nyquist && self.short_cutoff < self.rolloff) {
            return bad(
                "short_cutoff",
                self.short_cutoff,
                format!(
                    "must lie in [2 length/points = {nyquist}, rolloff = {}) (m)",
                    self.rolloff
                ),
            );
        }
        Ok(())
    }

    /// The target (un-normalised, `C0 = 1`) PSD shape at wavenumber `q` (rad/m).
    pub fn shape(&self, q: f64) -> f64 {
        let (ql, qr, qs) = (
            2.0 * PI / self.long_cutoff,
            2.0 * PI / self.rolloff,
            2.0 * PI / self.short_cutoff,
        );
        let tol = 1e-9;
        if q < ql * (1.0 - tol) || q > qs * (1.0 + tol) {
            0.0
        } else if q < qr {
            1.0
        } else {
            (q / qr).powf(-(1.0 + 2.0 * self.hurst))
        }
    }
}

/// Generates the profile described by `params` (see the module doc).
pub fn self_affine(params: &SelfAffine) -> Result<Profile, SurfaceError> {
    params.check()?;
    let n = params.points;
    let l = params.length;
    let dq = 2.0 * PI / l;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut spec = vec![Complex::new(0.0, 0.0); n / 2 + 1];
    let mut power = 0.0; // (1/n) sum z^2 = (1/n^2)(2 sum' |Z|^2 + |Z_nyq|^2)
    for (k, zk) in spec.iter_mut().enumerate().skip(1) {
        let c = params.shape(k as f64 * dq);
        // Draw the phase for every mode so that the phases do not depend on the band.
        let phase = rng.random::<f64>() * 2.0 * PI;
        if c <= 0.0 {
            continue;
        }
        if n.is_multiple_of(2) && k == n / 2 {
            let sign = if phase < PI { 1.0 } else { -1.0 };
            *zk = Complex::new(sign * n as f64 * (2.0 * c * dq).sqrt(), 0.0);
            power += zk.norm_sqr() / (n as f64 * n as f64);
        } else {
            *zk = Complex::from_polar(n as f64 * (c * dq).sqrt(), phase);
            power += 2.0 * zk.norm_sqr() / (n as f64 * n as f64);
        }
    }
    if power <= 0.0 {
        return Err(SurfaceError::parameter(
            "long_cutoff",
            params.long_cutoff,
            format!(
                "no Fourier mode of the {} m window lies between the cut-offs",
                params.length
            ),
        ));
    }
    let s = params.rms_height / power.sqrt();
    spec.iter_mut().for_each(|c| *c *= s);
    Ok(Profile {
        dx: l / n as f64,
        z: inverse_spectrum(&spec, n),
        x0: 0.0,
        dropouts: 0,
        source: format!(
            "self-affine H={} rq={} m L={} m n={} lambda_L={} m lambda_r={} m lambda_s={} m seed={}",
            params.hurst,
            params.rms_height,
            params.length,
            params.points,
            params.long_cutoff,
            params.rolloff,
            params.short_cutoff,
            params.seed
        ),
    })
}

/// The parameters of the synthetic road profiles shipped in `sample_surfaces/` (file name,
/// parameters): a fine asphalt, a coarse chip seal and a worn (micro-texture polished) surface.
/// `examples/gen_surfaces.rs` writes them; the GUI may offer them as presets.
pub fn sample_surfaces() -> Vec<(&'static str, SelfAffine)> {
    vec![
        (
            "fine_asphalt.csv",
            SelfAffine {
                hurst: 0.8,
                rms_height: 0.3e-3,
                length: 0.1,
                points: 10_000,
                long_cutoff: 20e-3,
                rolloff: 5e-3,
                short_cutoff: 60e-6,
                seed: 1,
            },
        ),
        (
            "coarse_chip_seal.csv",
            SelfAffine {
                hurst: 0.7,
                rms_height: 1.2e-3,
                length: 0.25,
                points: 20_000,
                long_cutoff: 50e-3,
                rolloff: 15e-3,
                short_cutoff: 75e-6,
                seed: 2,
            },
        ),
        (
            "worn_surface.csv",
            SelfAffine {
                hurst: 0.9,
                rms_height: 0.5e-3,
                length: 0.1,
                points: 8_000,
                long_cutoff: 25e-3,
                rolloff: 8e-3,
                short_cutoff: 0.3e-3,
                seed: 3,
            },
        ),
    ]
}
