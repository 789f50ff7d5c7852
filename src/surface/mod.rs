//! Road profiles: loading, cleaning, statistics, PSD, scale separation and generation.
//!
//! A [`Profile`] is always uniformly sampled and treated as periodic with period `len() = n dx`.
//!
//! * [`options`]: what the loader takes and reports ([`LoadOptions`], units, [`LoadReport`]) and
//!   the parsed columns before cleaning, shared by the parser and the cleaning chain;
//! * [`load`]: files to a [`Profile`] (two-column text, CAPTIF `.dat`);
//! * [`clean`]: reference plates, window, drop-outs, resampling, spikes, trend (the chain the
//!   loader runs, and its parts);
//! * [`stats`]: `Rq`, `Ra`, `Rz`, rms slope and curvature, `C_z(l)`;
//! * [`mod@psd`]: `C1(q)` (two-sided, `h_rms^2 = 2 sum_{q>0} C1 dq`), log binning, power-law fits;
//! * [`split`]: sharp spectral scale separation and per-scale periodic FE windows;
//! * [`generate`]: self-affine random-phase profiles;
//! * [`continuation`]: the self-affine fit of a measured PSD, its noise floor, and the continued
//!   band below the instrument (cut-offs, random-phase windows);
//! * [`report`]: the `rfx surface` JSON and the PSD CSV file.
//!
//! Units are SI (m) everywhere after loading.

use serde::Serialize;

pub mod clean;
pub mod continuation;
mod error;
pub mod generate;
pub mod load;
pub mod options;
pub mod psd;
pub mod report;
pub mod split;
pub mod stats;

pub use error::SurfaceError;
pub use generate::{SelfAffine, self_affine};
pub use load::{load_profile, load_profile_with_report, read_profile};
pub use options::PlateCut;
pub use options::{FileFormat, LengthUnit, LoadOptions, LoadReport, Periodic, PlateMode, Units};
pub use psd::{PowerLawFit, psd};
pub use report::{ScaleInfo, SurfaceReport, surface_report, write_psd_csv};
pub use split::{band_window, default_shortest_wavelength, split_scales};
pub use stats::{
    HeightDifferenceCorrelation, SurfaceStats, height_difference_correlation, surface_stats,
};

/// A uniformly sampled line profile `z(x_i)`, `x_i = x0 + i dx`, heights in m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// Sampling step (m).
    pub dx: f64,
    /// Heights (m), positive up.
    pub z: Vec<f64>,
    /// Abscissa of the first sample (m).
    pub x0: f64,
    /// Number of samples that were missing in the source and were filled.
    pub dropouts: usize,
    /// Where it came from (file path or generator description), for messages and views.
    pub source: String,
}

impl Profile {
    /// Number of samples.
    pub fn points(&self) -> usize {
        self.z.len()
    }

    /// Period of the window, `n dx` (m).
    pub fn len(&self) -> f64 {
        self.z.len() as f64 * self.dx
    }

    pub fn is_empty(&self) -> bool {
        self.z.is_empty()
    }

    /// Height at `x` (m, measured from `x0`), periodic, linearly interpolated.
    pub fn height_at(&self, x: f64) -> f64 {
        let n = self.z.len();
        let s = (x / self.dx).rem_euclid(n as f64);
        let i = (s.floor() as usize).min(n - 1);
        let f = s - i as f64;
        let j = (i + 1) % n;
        self.z[i] * (1.0 - f) + self.z[j] * f
    }

    /// A sampled sinusoid `z = amplitude cos(2 pi x / wavelength)` over one wavelength.
    pub fn sinusoid(amplitude: f64, wavelength: f64, points: usize) -> Profile {
        let dx = wavelength / points as f64;
        let z = (0..points)
            .map(|i| amplitude * (2.0 * std::f64::consts::PI * i as f64 / points as f64).cos())
            .collect();
        Profile {
            dx,
            z,
            x0: 0.0,
            dropouts: 0,
            source: format!("sinusoid a={amplitude} m, lambda={wavelength} m"),
        }
    }
}

/// Power spectral density, two-sided `C1(q)` convention (PHYSICS.md section 2):
/// `h_rms^2 = integral_{-inf}^{inf} C1(q) dq = 2 * sum_{q>0} C1(q_k) dq`, `q = 2 pi / lambda` (rad/m).
/// Listed for `q_k = 2 pi k / L`, `k = 1..n/2`; `dq = 2 pi / L`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    /// Wavenumbers (rad/m), ascending, positive.
    pub q: Vec<f64>,
    /// `C1(q)` (m^3).
    pub c1: Vec<f64>,
}
