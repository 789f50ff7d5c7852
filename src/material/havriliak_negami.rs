//! The Havriliak-Negami master curve of a Young's modulus (PHYSICS.md section 3):
//!
//! `E*(w) = E_g + (E_r - E_g) / (1 + (i w tau_HN)^alpha)^beta`
//!
//! with the relaxed modulus `E_r` as `w -> 0`, the glassy modulus `E_g` as `w -> inf`,
//! `0 < alpha <= 1`, `0 < beta <= 1`. Powers of complex numbers are principal values:
//! `(i x)^alpha = x^alpha (cos(alpha pi/2) + i sin(alpha pi/2))` for `x >= 0`, and
//! `(1 + z)^beta = exp(beta Log(1 + z))` with `Re(1 + z) > 0`, so the branch is never crossed.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Parameters of a Havriliak-Negami curve. Moduli in Pa, `tau` in s (at the curve's reference
/// temperature).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HavriliakNegami {
    /// Relaxed modulus `E_r` (Pa), the limit `w -> 0`.
    pub relaxed_modulus: f64,
    /// Glassy modulus `E_g` (Pa), the limit `w -> inf`.
    pub glassy_modulus: f64,
    /// Characteristic time `tau_HN` (s).
    pub tau: f64,
    /// Symmetric broadening exponent `alpha` (0, 1].
    pub alpha: f64,
    /// Asymmetric broadening exponent `beta` (0, 1].
    pub beta: f64,
}

impl HavriliakNegami {
    /// The complex modulus `E*(w)` (Pa) at angular frequency `omega` (rad/s, `>= 0`).
    pub fn modulus(&self, omega: f64) -> Complex64 {
        let x = (omega * self.tau).max(0.0);
        let z = Complex64::from_polar(x.powf(self.alpha), self.alpha * PI / 2.0);
        let denominator = (Complex64::new(1.0, 0.0) + z).powf(self.beta);
        Complex64::new(self.glassy_modulus, 0.0)
            + (self.relaxed_modulus - self.glassy_modulus) / denominator
    }

    /// `E*` at frequency `frequency` (Hz), `w = 2 pi f`.
    pub fn modulus_at_frequency(&self, frequency: f64) -> Complex64 {
        self.modulus(2.0 * PI * frequency)
    }

    /// `tan delta = E'' / E'` at frequency `frequency` (Hz).
    pub fn tan_delta(&self, frequency: f64) -> f64 {
        let e = self.modulus_at_frequency(frequency);
        e.im / e.re
    }
}
