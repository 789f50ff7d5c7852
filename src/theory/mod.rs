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
//! * [`exact_full_contact_mu`]: a sum of sinusoids (a PSD) in full contact, term by term.
//! * [`westergaard_area`]: the elastic sinusoid, `A/A0 = (2/pi) arcsin(sqrt(p0/p*))`.
//! * [`persson`]: Persson's theory, line (1D) and isotropic (2D) forms;
//! * [`theory_for_continued`]: the same on a measured PSD continued self-affinely below its
//!   shortest wavelength (`[scales] extend_to`, [`crate::surface::continuation`]).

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

/// The exact full-contact friction of a sum of sinusoids given by its line PSD: each mode `k`
/// (amplitude `h_k = 2 sqrt(C1_k w_k)`, `w_k` the cell width of [`quadrature_weights`]) is an exact
/// sinusoid, and in full contact the small-strain problem is linear, so
/// `mu = sum_k q_k^2 h_k^2 Im E*(q_k v) / (4 p0) = sum_k w_k q_k^2 C1_k Im E*(q_k v) / p0`.
///
/// The PSD carries no phases, so full contact is only certain when the pressure can nowhere drop
/// below zero for any phases: `p0 >= sum_k (q_k h_k / 2) |E*(q_k v)|` (sufficient, conservative).
/// `None` otherwise, or for invalid input.
pub fn exact_full_contact_mu(
    psd: &Psd,
    material: &Material,
    pressure: f64,
    velocity: f64,
    temperature: f64,
) -> Option<f64> {
    if psd.q.is_empty()
        || psd.q.len() != psd.c1.len()
        || !(pressure.is_finite() && pressure > 0.0)
        || !(velocity.is_finite() && velocity >= 0.0)
    {
        return None;
    }
    let w = quadrature_weights(&psd.q);
    let (mut mu, mut amplitude_sum) = (0.0, 0.0);
    for ((&q, &c), &wk) in psd.q.iter().zip(&psd.c1).zip(&w) {
        if !(q.is_finite() && q > 0.0 && c.is_finite() && c >= 0.0) {
            return None;
        }
        let e = material.plane_strain_modulus(q * velocity, temperature);
        let h = 2.0 * (c * wk).sqrt();
        amplitude_sum += 0.5 * q * h * e.norm();
        mu += wk * q * q * c * e.im / pressure;
    }
    (amplitude_sum <= pressure && mu.is_finite()).then_some(mu)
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
    /// Exact `A/A0` of a sinusoid scene where there is one: 1 in full contact (when `mu_exact` is
    /// given); Westergaard's elastic result with the relaxed plane-strain modulus `E*(0)` at
    /// `v = 0` or for an elastic material; `None` for viscoelastic partial contact.
    pub area_exact: Option<f64>,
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
                area_exact: sinusoid
                    .and_then(|s| exact_sinusoid_area(material, s, pressure, v, temperature)),
            })
        })
        .collect()
}

/// The exact contact area of a sinusoid where one is known (see [`TheoryPoint::area_exact`]).
fn exact_sinusoid_area(
    material: &Material,
    s: Sinusoid,
    pressure: f64,
    velocity: f64,
    temperature: f64,
) -> Option<f64> {
    if exact_sinusoid_mu(
        material,
        s.amplitude,
        s.wavelength,
        pressure,
        velocity,
        temperature,
    )
    .is_some()
    {
        return Some(1.0);
    }
    if velocity == 0.0 || material.is_elastic() {
        let e = material.plane_strain_modulus(0.0, temperature).re;
        return Some(westergaard_area(e, s.amplitude, s.wavelength, pressure));
    }
    None
}

/// The part of a PSD with `q_min <= q <= q_max` (rad/m; bounds widened by 1e-12 relative so a
/// grid point on the bound stays).
pub fn band(psd: &Psd, q_min: f64, q_max: f64) -> Psd {
    let (lo, hi) = (q_min * (1.0 - 1e-12), q_max * (1.0 + 1e-12));
    let (q, c1) = psd
        .q
        .iter()
        .zip(&psd.c1)
        .filter(|(q, _)| **q >= lo && **q <= hi)
        .map(|(q, c)| (*q, *c))
        .unzip();
    Psd { q, c1 }
}

/// The theory curves of a scene's surface: the PSD of `profile` ([`crate::surface::psd::psd`],
/// or exactly [`sinusoid_psd`] when `sinusoid` is given), cut at `q1 = 2 pi / shortest_wavelength`
/// when one is given (pass the `lambda_min` the FE model uses; `None` keeps the PSD up to the
/// Nyquist wavenumber), then [`theory_curve`] with default [`PerssonOptions`] (`H` estimated).
pub fn theory_for_profile(
    profile: &crate::surface::Profile,
    sinusoid: Option<Sinusoid>,
    shortest_wavelength: Option<f64>,
    material: &Material,
    pressure: f64,
    temperature: f64,
    velocities: &[f64],
) -> Result<Vec<TheoryPoint>, TheoryError> {
    let full = match sinusoid {
        Some(s) => sinusoid_psd(s.amplitude, s.wavelength),
        None => crate::surface::psd::psd(profile),
    };
    let psd = match shortest_wavelength {
        Some(l) if l > 0.0 => band(&full, 0.0, 2.0 * PI / l),
        _ => full,
    };
    if psd.q.is_empty() {
        return Err(TheoryError::Psd(format!(
            "has no wavenumber below q1 = 2 pi / {} m",
            shortest_wavelength.unwrap_or(f64::NAN)
        )));
    }
    theory_curve(
        &psd,
        material,
        pressure,
        temperature,
        velocities,
        sinusoid,
        &PerssonOptions::default(),
    )
}

/// Points per decade of the continued part of the PSD in [`theory_for_continued`].
pub const CONTINUED_POINTS_PER_DECADE: usize = 50;

/// The theory curves on a measured PSD continued below its shortest wavelength: the PSD of
/// `profile` up to `q = 2 pi / from`, then the continued law `fit` to `2 pi / to`
/// ([`crate::surface::continuation::continued_psd`], [`CONTINUED_POINTS_PER_DECADE`] points a
/// decade), with the law's `H` for the 2D form's `C2` (rather than an estimate from the joined
/// PSD).
#[allow(clippy::too_many_arguments)]
pub fn theory_for_continued(
    profile: &crate::surface::Profile,
    fit: &crate::surface::continuation::PsdFit,
    from: f64,
    to: f64,
    material: &Material,
    pressure: f64,
    temperature: f64,
    velocities: &[f64],
) -> Result<Vec<TheoryPoint>, TheoryError> {
    let measured = crate::surface::psd::psd(profile);
    let psd = crate::surface::continuation::continued_psd(
        &measured,
        fit,
        from,
        to,
        CONTINUED_POINTS_PER_DECADE,
    );
    if psd.q.is_empty() {
        return Err(TheoryError::Psd(format!(
            "has no wavenumber below q = 2 pi / {to} m"
        )));
    }
    theory_curve(
        &psd,
        material,
        pressure,
        temperature,
        velocities,
        None,
        &PerssonOptions {
            hurst: Some(fit.hurst),
        },
    )
}
