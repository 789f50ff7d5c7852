//! Persson's theory of rubber friction and contact (Persson, J. Chem. Phys. 115, 3840 (2001);
//! Persson et al., J. Phys.: Condens. Matter 17, R1 (2005)), in the small-strain, frictionless,
//! hysteresis-only form, for a line profile given by its PSD.
//!
//! # PSD and quadrature
//!
//! The input is the two-sided line PSD `C1(q)` of [`Psd`]: `h_rms^2 = int_{-inf}^{inf} C1 dq`.
//! Its listed wavenumbers `q_k` are cell centres with cell widths `w_k` ([`quadrature_weights`]):
//! `w_k = (q_{k+1} - q_{k-1})/2` inside, the neighbouring gap at the two ends. On the FFT grid
//! `q_k = k dq` this gives `w_k = dq` exactly, so `int_{q0}^{q1} f(q) C1(q) dq` becomes the mode sum
//! `sum_k w_k C1_k f(q_k)` (exact for a periodic profile, whose spectrum is a comb of delta peaks
//! of weight `C1_k dq`); on a log-spaced grid it is the trapezoid rule. A sinusoid
//! `h0 cos(k x)` has `C1 = (h0^2/4) [delta(q - k) + delta(q + k)]`: one point `q = k` with
//! `C1 w = h0^2/4` ([`sinusoid_psd`]). The band `[q0, q1]` is the PSD's first to last point
//! (truncate the PSD to change it).
//!
//! # 1D (line) form, PHYSICS.md section 7
//!
//! `mu = int_{q0}^{q1} dq q^2 C1(q) P(q) Im E*(q v) / p0`, `P(q) = erf(1 / (2 sqrt(G1(q))))`,
//! `G1(q) = 1/4 int_{q0}^{q} dq' q'^2 C1(q') |E*(q' v) / p0|^2`, `A/A0 = P(q1)`.
//!
//! It is the 2D formula below applied to a grooved surface `C(q) = C1(q_x) delta(q_y)` (both
//! signs of `q_x` counted); for a sinusoid with `P = 1` it is exactly
//! `mu = k^2 h0^2 Im E*(k v)/(4 p0)`, the full-contact result. Discretely,
//! `G1(q_k) = sum_{j<k} g_j + g_k/2` with `g_j = w_j q_j^2 C1_j |E*(q_j v)/p0|^2 / 4` (the integral
//! to the centre of cell `k`), and `A/A0 = P` of the full sum.
//!
//! # 2D (isotropic) form
//!
//! `mu = 1/2 int dq q^3 C2(q) P(q) int_0^{2 pi} dphi cos(phi) Im E*(q v cos phi) / p0`,
//! `G(q) = 1/8 int_{q0}^{q} dq' q'^3 C2(q') int_0^{2 pi} dphi |E*(q' v cos phi) / p0|^2`,
//! `P = erf(1/(2 sqrt G))`, with Persson's `C2` normalised as `h_rms^2 = int d^2q C2 = 2 pi int q C2 dq`
//! and Persson's `E/(1 - nu^2)` taken as the plane-strain modulus `E*` (complex `nu` for finite
//! `K`, consistent with the 1D form and the FE model).
//!
//! `C2` from the line PSD: for an isotropic self-affine surface `C2 = A q^(-2(1+H))` a line scan
//! has `C1(q) = int dq_y C2(sqrt(q^2 + q_y^2)) = A q^(-(1+2H)) sqrt(pi) Gamma(H + 1/2)/Gamma(H + 1)`,
//! hence `C2(q) = c(H) C1(q)/q` with `c(H) = Gamma(1 + H)/(sqrt(pi) Gamma(H + 1/2))`
//! ([`c2_factor`]; `c(1/2) = 1/2`, the `C2 ~ C1/(2q)` of PHYSICS.md). `H` is given in
//! [`PerssonOptions`] or estimated from the PSD's log-log slope ([`estimate_hurst`]). Near the band
//! ends a band-limited isotropic surface departs from this power-law relation; that is the
//! approximation made. Substituting,
//!
//! `mu = c(H)/2 int dq q^2 C1(q) P(q) A(q v) / p0`,  `G(q) = c(H)/8 int dq' q'^2 C1 B(q' v)/p0^2`
//!
//! with `A(w) = int_0^{2pi} cos(phi) Im E*(w cos phi) dphi = 4 int_0^{pi/2} ...` and
//! `B(w) = int_0^{2pi} |E*(w cos phi)|^2 dphi`. These are evaluated with composite 8-point
//! Gauss-Legendre panels in `u = ln(pi/2 - phi)` (half a decade each, down to `pi/2 - phi = 1e-10`,
//! then one panel linear in `phi` to `pi/2`;
//! which resolves the relaxation features that crowd towards `phi = pi/2` where `w cos(phi)` sweeps
//! all frequencies), tabulated at 64 points per decade of `w` over the band's frequencies and
//! interpolated by 4-point Lagrange polynomials in `ln w` (the Persson sums agree with direct
//! evaluation at every `q` to better than 1e-7, tested).

use super::TheoryError;
use crate::material::Material;
use crate::surface::Psd;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Options of the 2D form.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerssonOptions {
    /// Hurst exponent `H` in [0, 1] for `C2 = c(H) C1/q`; `None`: estimated from the PSD
    /// ([`estimate_hurst`]).
    pub hurst: Option<f64>,
}

/// Friction coefficient and real contact area fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerssonResult {
    /// Hysteresis friction coefficient `mu` (dimensionless).
    pub mu: f64,
    /// `A/A0 = P(q1)`.
    pub area: f64,
    /// `G(q1)`: the dimensionless contact-area variable at the finest scale.
    pub g_total: f64,
}

/// A sinusoid `z = amplitude cos(2 pi x / wavelength)` as a one-point PSD: a window of one
/// wavelength, `q = [k]`, `C1 = [h0^2 / (4 k)]` (the cell width is `dq = 2 pi / L = k`), so that
/// `h_rms^2 = 2 C1 dq = h0^2 / 2`.
pub fn sinusoid_psd(amplitude: f64, wavelength: f64) -> Psd {
    let k = 2.0 * PI / wavelength;
    Psd {
        q: vec![k],
        c1: vec![amplitude * amplitude / (4.0 * k)],
    }
}

/// Cell widths `w_k` of the listed wavenumbers (see the module doc): `(q_{k+1} - q_{k-1})/2`
/// inside, the neighbouring gap at the ends, `q_0` for a single point (the FFT grid `q_1 = dq`).
pub fn quadrature_weights(q: &[f64]) -> Vec<f64> {
    let n = q.len();
    match n {
        0 => Vec::new(),
        1 => vec![q[0]],
        _ => (0..n)
            .map(|k| {
                if k == 0 {
                    q[1] - q[0]
                } else if k == n - 1 {
                    q[n - 1] - q[n - 2]
                } else {
                    0.5 * (q[k + 1] - q[k - 1])
                }
            })
            .collect(),
    }
}

/// `c(H) = Gamma(1 + H) / (sqrt(pi) Gamma(H + 1/2))`, the factor of `C2(q) = c(H) C1(q)/q` for an
/// isotropic self-affine surface of Hurst exponent `H` (`c(0) = 1/pi`, `c(1/2) = 1/2`,
/// `c(1) = 2/pi`).
pub fn c2_factor(hurst: f64) -> f64 {
    libm::tgamma(1.0 + hurst) / (PI.sqrt() * libm::tgamma(hurst + 0.5))
}

/// Estimates `H` from the slope `s` of `ln C1` against `ln q` (`C1 ~ q^-(1+2H)`, so
/// `H = -(1 + s)/2`), by least squares with weight `w_k/q_k` (equal weight per log interval of
/// `q`, so the many high-`q` FFT points do not dominate), over the points with `C1 > 0`; clamped
/// to [0, 1]. `None` when fewer than two such points or a single wavenumber.
pub fn estimate_hurst(psd: &Psd) -> Option<f64> {
    let w = quadrature_weights(&psd.q);
    let pts: Vec<(f64, f64, f64)> = psd
        .q
        .iter()
        .zip(&psd.c1)
        .zip(&w)
        .filter(|((q, c), _)| **c > 0.0 && **q > 0.0)
        .map(|((q, c), w)| (q.ln(), c.ln(), w / q))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((-(1.0 + slope) / 2.0).clamp(0.0, 1.0))
}

fn check_inputs(psd: &Psd, pressure: f64, velocity: f64) -> Result<(), TheoryError> {
    if psd.q.is_empty() {
        return Err(TheoryError::Psd("is empty".into()));
    }
    if psd.q.len() != psd.c1.len() {
        return Err(TheoryError::Psd(format!(
            "has {} wavenumbers but {} values",
            psd.q.len(),
            psd.c1.len()
        )));
    }
    for (k, (&q, &c)) in psd.q.iter().zip(&psd.c1).enumerate() {
        if !(q.is_finite() && q > 0.0) {
            return Err(TheoryError::Psd(format!(
                "q[{k}] = {q} rad/m must be positive"
            )));
        }
        if k > 0 && q <= psd.q[k - 1] {
            return Err(TheoryError::Psd(format!(
                "q[{k}] = {q} rad/m is not above q[{}]",
                k - 1
            )));
        }
        if !(c.is_finite() && c >= 0.0) {
            return Err(TheoryError::Psd(format!("c1[{k}] = {c} m^3 must be >= 0")));
        }
    }
    if !(pressure.is_finite() && pressure > 0.0) {
        return Err(TheoryError::Pressure(pressure));
    }
    if !(velocity.is_finite() && velocity >= 0.0) {
        return Err(TheoryError::Velocity(velocity));
    }
    Ok(())
}

/// `erf(1 / (2 sqrt(g)))`, 1 for `g = 0`.
fn contact_probability(g: f64) -> f64 {
    if g <= 0.0 {
        1.0
    } else {
        libm::erf(0.5 / g.sqrt())
    }
}

/// The shared sums of both forms: `mu = s_mu sum_k w_k q_k^2 C1_k P_k a_k / p0` and
/// `G = s_g sum w_k q_k^2 C1_k b_k / p0^2`, with `a_k`, `b_k` the loss and magnitude terms.
fn persson_sums(
    psd: &Psd,
    pressure: f64,
    s_mu: f64,
    s_g: f64,
    terms: impl Fn(f64) -> (f64, f64),
) -> PerssonResult {
    let w = quadrature_weights(&psd.q);
    let mut g_before = 0.0;
    let mut mu = 0.0;
    for ((&q, &c), &wk) in psd.q.iter().zip(&psd.c1).zip(&w) {
        let (a, b) = terms(q);
        let base = wk * q * q * c;
        let g_cell = s_g * base * b / (pressure * pressure);
        let p = contact_probability(g_before + 0.5 * g_cell);
        mu += s_mu * base * p * a / pressure;
        g_before += g_cell;
    }
    PerssonResult {
        mu,
        area: contact_probability(g_before),
        g_total: g_before,
    }
}

/// Persson's line (1D) form (module doc) at velocity `velocity` (m/s), nominal pressure
/// `pressure` (Pa), temperature `temperature` (C).
pub fn persson_1d(
    psd: &Psd,
    material: &Material,
    pressure: f64,
    velocity: f64,
    temperature: f64,
) -> Result<PerssonResult, TheoryError> {
    check_inputs(psd, pressure, velocity)?;
    material.validate_temperature(temperature)?;
    Ok(persson_sums(psd, pressure, 1.0, 0.25, |q| {
        let e = material.plane_strain_modulus(q * velocity, temperature);
        (e.im, e.norm_sqr())
    }))
}

/// The Hurst exponent the 2D form uses: the option, else [`estimate_hurst`], else 1/2.
pub fn resolve_hurst(psd: &Psd, options: &PerssonOptions) -> Result<f64, TheoryError> {
    match options.hurst {
        Some(h) if (0.0..=1.0).contains(&h) => Ok(h),
        Some(h) => Err(TheoryError::Hurst(h)),
        None => Ok(estimate_hurst(psd).unwrap_or(0.5)),
    }
}

/// Persson's isotropic (2D) form (module doc), `C2 = c(H) C1 / q`.
pub fn persson_2d(
    psd: &Psd,
    material: &Material,
    pressure: f64,
    velocity: f64,
    temperature: f64,
    options: &PerssonOptions,
) -> Result<PerssonResult, TheoryError> {
    check_inputs(psd, pressure, velocity)?;
    material.validate_temperature(temperature)?;
    let c = c2_factor(resolve_hurst(psd, options)?);
    let table = AngularTable::new(
        material,
        temperature,
        psd.q[0] * velocity,
        psd.q[psd.q.len() - 1] * velocity,
    );
    Ok(persson_sums(psd, pressure, 0.5 * c, c / 8.0, |q| {
        table.eval(q * velocity)
    }))
}

/// 8-point Gauss-Legendre nodes and weights on [-1, 1].
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_48),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_48),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// The angular integrals `A(w) = int_0^{2pi} cos(phi) Im E*(w cos phi) dphi` and
/// `B(w) = int_0^{2pi} |E*(w cos phi)|^2 dphi`, by composite Gauss-Legendre quadrature (module
/// doc), evaluated directly.
pub fn angular_integrals(material: &Material, temperature: f64, omega: f64) -> (f64, f64) {
    if omega == 0.0 {
        let e = material.plane_strain_modulus(0.0, temperature);
        return (0.0, 2.0 * PI * e.norm_sqr());
    }
    // t = pi/2 - phi, cos(phi) = sin(t); u = ln t from ln(1e-10) to ln(pi/2).
    let u_lo = (1e-10f64).ln();
    let u_hi = (PI / 2.0).ln();
    let panels = ((u_hi - u_lo) / (0.5 * std::f64::consts::LN_10)).ceil() as usize;
    let h = (u_hi - u_lo) / panels as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for p in 0..panels {
        let centre = u_lo + (p as f64 + 0.5) * h;
        for &(x, wgt) in &GL8 {
            let t = (centre + 0.5 * h * x).exp();
            let s = t.sin();
            let e: Complex64 = material.plane_strain_modulus(omega * s, temperature);
            let jac = 0.5 * h * wgt * t;
            a += jac * s * e.im;
            b += jac * e.norm_sqr();
        }
    }
    // The last bit, t in [0, 1e-10], by one Gauss-Legendre panel in t itself (it carries the
    // relaxed-modulus part of B, 1e-10 of the whole).
    let t_min = u_lo.exp();
    for &(x, wgt) in &GL8 {
        let t = 0.5 * t_min * (1.0 + x);
        let s = t.sin();
        let e: Complex64 = material.plane_strain_modulus(omega * s, temperature);
        let jac = 0.5 * t_min * wgt;
        a += jac * s * e.im;
        b += jac * e.norm_sqr();
    }
    (4.0 * a, 4.0 * b)
}

/// `A(w)`, `B(w)` tabulated at 64 points per decade over `[w_lo, w_hi]` (with two nodes of margin)
/// and interpolated by 4-point Lagrange polynomials in `ln w`.
struct AngularTable {
    ln_w0: f64,
    step: f64,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Velocity zero: constant values.
    zero: Option<(f64, f64)>,
}

impl AngularTable {
    fn new(material: &Material, temperature: f64, w_lo: f64, w_hi: f64) -> AngularTable {
        if w_lo <= 0.0 {
            return AngularTable {
                ln_w0: 0.0,
                step: 1.0,
                a: Vec::new(),
                b: Vec::new(),
                zero: Some(angular_integrals(material, temperature, 0.0)),
            };
        }
        let step = std::f64::consts::LN_10 / 64.0;
        let ln_w0 = w_lo.ln() - 2.0 * step;
        let n = ((w_hi.ln() - ln_w0) / step).ceil() as usize + 3;
        let (a, b) = (0..n)
            .map(|j| angular_integrals(material, temperature, (ln_w0 + j as f64 * step).exp()))
            .unzip();
        AngularTable {
            ln_w0,
            step,
            a,
            b,
            zero: None,
        }
    }

    fn eval(&self, omega: f64) -> (f64, f64) {
        if let Some(z) = self.zero {
            return z;
        }
        let s = (omega.ln() - self.ln_w0) / self.step;
        let n = self.a.len();
        let i = (s.floor() as usize).clamp(1, n - 3);
        let x = s - i as f64;
        // Lagrange basis on the nodes -1, 0, 1, 2 (relative to i).
        let l = [
            -x * (x - 1.0) * (x - 2.0) / 6.0,
            (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
            -(x + 1.0) * x * (x - 2.0) / 2.0,
            (x + 1.0) * x * (x - 1.0) / 6.0,
        ];
        let mut out = (0.0, 0.0);
        for (k, lk) in l.iter().enumerate() {
            out.0 += lk * self.a[i - 1 + k];
            out.1 += lk * self.b[i - 1 + k];
        }
        out
    }
}
