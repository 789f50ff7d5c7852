//! Analytic and semi-analytic references (PHYSICS.md section 7): the exact results for a periodic
//! sinusoid and Persson's theory, for `rfx theory` and the curves drawn beside the FE results.
//!
//! Conventions: small strain, a rigid rough surface sliding at velocity `v` (m/s) over a
//! viscoelastic half-space (half-plane in plane strain), nominal pressure `p0` (Pa), temperature
//! `T` (C). The contact modulus is the plane-strain modulus of the material,
//! `E*(w) = E/(1 - nu^2) = 4 G (3K + G)/(3K + 4G)` with the complex `G = G*(w)`
//! ([`Material::plane_strain_modulus`]); a roughness component of wavenumber `q` (rad/m) is felt at
//! the angular frequency `w = q v` (rad/s).
//!
//! * [`exact_sinusoid_mu`]: `z = h0 cos(k x)` in full contact, `mu = k^2 h0^2 Im E*(k v)/(4 p0)`.
//! * [`westergaard_area`]: the elastic sinusoid, `A/A0 = (2/pi) arcsin(sqrt(p0/p*))`.
//! * [`persson`]: Persson's theory, line (1D) and isotropic (2D) forms.

pub mod persson;

pub use persson::{
    PerssonOptions, PerssonResult, angular_integrals, c2_factor, estimate_hurst, persson_1d,
    persson_2d, quadrature_weights, resolve_hurst, sinusoid_psd,
};

use crate::material::{Material, MaterialError};
use crate::surface::Psd;
use serde::Serialize;
use std::f64::consts::PI;

/// Invalid input to a theory function; the message names the quantity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    #[error("theory: PSD {0}")]
    Psd(String),
    #[error("theory: pressure p0 = {0} Pa must be positive and finite")]
    Pressure(f64),
    #[error("theory: velocity {0} m/s must be finite and >= 0")]
    Velocity(f64),
    #[error("theory: Hurst exponent {0} must be in [0, 1]")]
    Hurst(f64),
    #[error("theory: {0}")]
    Material(#[from] MaterialError),
}

/// The full-contact pressure of an elastic sinusoid `z = h0 cos(2 pi x/lambda)` on a half-plane
/// of plane-strain modulus `modulus` (Pa): `p* = pi E* h0 / lambda = (k h0/2) E*`. For a
/// viscoelastic material pass `|E*(k v)|`.
pub fn full_contact_pressure(modulus: f64, amplitude: f64, wavelength: f64) -> f64 {
    PI * modulus * amplitude / wavelength
}

/// Westergaard's elastic sinusoid: the real contact area fraction under nominal pressure
/// `pressure` (Pa) for a half-plane of plane-strain modulus `modulus` (Pa, `E/(1 - nu^2)`),
/// `z = amplitude cos(2 pi x / wavelength)`:
/// `A/A0 = (2/pi) arcsin(sqrt(p0/p*))` for `p0 < p* = pi E* h0 / lambda`, 1 above.
/// (`0` for `p0 <= 0`.)
pub fn westergaard_area(modulus: f64, amplitude: f64, wavelength: f64, pressure: f64) -> f64 {
    let p_star = full_contact_pressure(modulus, amplitude, wavelength);
    if pressure <= 0.0 {
        0.0
    } else if pressure >= p_star {
        1.0
    } else {
        2.0 / PI * (pressure / p_star).sqrt().asin()
    }
}

/// The exact friction coefficient of a viscoelastic half-plane sliding at `velocity` (m/s) over
/// `z = amplitude cos(2 pi x / wavelength)` in full contact (small strain, frictionless
/// interface, periodic steady state):
///
/// `mu = k^2 h0^2 Im E*(k v) / (4 p0)`, `k = 2 pi / lambda`, `E*` the plane-strain modulus at
/// `w = k v` and temperature `temperature` (C).
///
/// The surface pressure is `p0 + (k h0/2) |E*(k v)| cos(k x' + phase)`, so the contact is full
/// only while `p0 >= (k h0/2) |E*(k v)|`: below that the formula does not hold and the result is
/// `None`. Also `None` for non-positive or non-finite inputs.
pub fn exact_sinusoid_mu(
    material: &Material,
    amplitude: f64,
    wavelength: f64,
    pressure: f64,
    velocity: f64,
    temperature: f64,
) -> Option<f64> {
    let valid = amplitude.is_finite()
        && amplitude >= 0.0
        && wavelength.is_finite()
        && wavelength > 0.0
        && pressure.is_finite()
        && pressure > 0.0
        && velocity.is_finite()
        && velocity >= 0.0;
    if !valid {
        return None;
    }
    let k = 2.0 * PI / wavelength;
    let e = material.plane_strain_modulus(k * velocity, temperature);
    if !e.is_finite() || pressure < 0.5 * k * amplitude * e.norm() {
        return None;
    }
    Some(k * k * amplitude * amplitude * e.im / (4.0 * pressure))
}

/// A sinusoidal roughness `z = amplitude cos(2 pi x / wavelength)` (m), for the exact result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sinusoid {
    pub amplitude: f64,
    pub wavelength: f64,
}

/// The analytic curves at one velocity: the row of `theory.csv` (CONTRACT.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TheoryPoint {
    /// Sliding velocity (m/s).
    pub velocity: f64,
    /// Persson, line (1D) form: hysteresis friction coefficient.
    pub mu_persson_1d: f64,
    /// Persson, line form: `A/A0 = P(q1)`.
    pub area_persson_1d: f64,
    /// Persson, isotropic (2D) form with `C2` from `C1`.
    pub mu_persson_2d: f64,
    /// Persson, isotropic form: `A/A0 = P(q1)`.
    pub area_persson_2d: f64,
    /// Exact full-contact sinusoid result, where the scene is a sinusoid in full contact.
    pub mu_exact: Option<f64>,
}

/// Persson's 1D and 2D curves (and the exact sinusoid value when `sinusoid` is given) for each
/// velocity, at nominal pressure `pressure` (Pa) and temperature `temperature` (C). The material
/// and temperature are validated once.
pub fn theory_curve(
    psd: &Psd,
    material: &Material,
    pressure: f64,
    temperature: f64,
    velocities: &[f64],
    sinusoid: Option<Sinusoid>,
    options: &PerssonOptions,
) -> Result<Vec<TheoryPoint>, TheoryError> {
    material.validate()?;
    material.validate_temperature(temperature)?;
    velocities
        .iter()
        .map(|&v| {
            let one = persson_1d(psd, material, pressure, v, temperature)?;
            let two = persson_2d(psd, material, pressure, v, temperature, options)?;
            Ok(TheoryPoint {
                velocity: v,
                mu_persson_1d: one.mu,
                area_persson_1d: one.area,
                mu_persson_2d: two.mu,
                area_persson_2d: two.area,
                mu_exact: sinusoid.and_then(|s| {
                    exact_sinusoid_mu(
                        material,
                        s.amplitude,
                        s.wavelength,
                        pressure,
                        v,
                        temperature,
                    )
                }),
            })
        })
        .collect()
}
