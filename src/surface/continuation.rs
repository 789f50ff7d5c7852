//! Continuing a measured PSD below the instrument's reliable range (PHYSICS.md section 6):
//! the self-affine fit, the noise floor, the continued band's cut-offs and its random-phase
//! windows.
//!
//! # The fit and its range
//!
//! A road laser resolves the texture down to a few sampling steps, and its last octaves are
//! noise (CAPTIF: 37.5 um steps, PSD flattening below about 0.5 mm). The contact area that
//! carries adhesion is set by the micrometre roughness, so the measured spectrum is continued
//! self-affinely, `C1(q) = C_ref (q / q_ref)^-(1+2H)`, with `H` and the level fitted where the
//! measurement is reliable ([`fit_psd`]):
//!
//! 1. the PSD is binned in `log10 q`, [`BINS_PER_DECADE`] bins a decade; a bin's value is the
//!    mean `C1` of its modes (an unbiased density estimate) at the geometric mean of their `q`,
//!    and its weight is its number of modes `m` (the relative scatter of a mean of `m`
//!    periodogram values is `1/sqrt(m)`, so `m` is its inverse variance in `ln C1`);
//! 2. the fit starts at the long end of the reliable range, `lambda_long`: the end of the macro
//!    range (the scene's first cut-off; a quarter of the record without cut-offs). Longer
//!    wavelengths are the macro-texture's roll-off, few modes, and the window;
//! 3. a core power law is fitted on the first decade below `lambda_long` (weighted least
//!    squares in `ln C1` against `ln q`); walking on to shorter wavelengths, the first of two
//!    successive bins whose `C1` departs from the core law by more than a factor
//!    [`FLOOR_FACTOR`] = 1.5 (and by more than three times the bin's own scatter,
//!    `3/sqrt(m)`) ends the reliable range: above the law it is the noise floor (there the
//!    noise is half as strong as the texture), below it the instrument's or the generator's
//!    cut-off (the band ends). If no bin departs, the range runs to the Nyquist wavenumber.
//!    Why 1.5 and not 2 (noise as strong as the texture): on the CAPTIF records the PSD
//!    follows `q^-2.7` from 4 mm to 1 mm and then flattens gradually (local exponent -2.2 at
//!    0.5 mm, -1.8 at 0.2 mm); a range running to the factor 2 (0.18 mm) takes that
//!    flattening into the fit and gives `H` = 0.66 on station 0; at 1.5 the range ends at
//!    0.29 mm and `H` = 0.72 +- 0.02;
//! 4. the final fit is over the whole reliable range. `H = -(1 + slope)/2`; its standard error
//!    is half the slope's, from the weighted residuals (so a spectrum that is not a power law
//!    shows as a large error), and the level is given at `lambda_ref`, the weighted centre of
//!    the range, where it is best determined, with its relative standard error.
//!
//! `extend_hurst` fixes `H`; the level is then fitted alone with that slope. A scene window cut
//! from a longer record takes `H` and the range from the whole record and its level from its
//! own PSD ([`refit_level`]).
//!
//! # The continued band
//!
//! From the measured chain's shortest wavelength `lambda_min` down to `extend_to`, in scales of
//! at most [`DECADES_PER_SCALE`] = 1 decade each, equal in `log lambda`
//! ([`continued_bands`]): a decade per scale keeps each window at 40 shortest wavelengths (4
//! longest ones, [`crate::multiscale::WAVELENGTHS_PER_FINE_WINDOW`], times 10), which the
//! steady solver meshes with 2560 surface nodes at the standard 64 per shortest wavelength. The
//! window of each is a random-phase profile of the fitted PSD ([`band_profile`]): the modes of
//! the window inside the band with the amplitude that gives `C1(q_k)` exactly (no amplitude
//! scatter, as [`super::generate`]) and phases from a ChaCha8 stream of the seed, one stream
//! per continued scale.

use std::f64::consts::PI;

use num_complex::Complex;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::psd::inverse_spectrum;
use super::split::in_band;
use super::{Profile, Psd, SurfaceError};

/// Bins per decade of `q` of the fit.
pub const BINS_PER_DECADE: usize = 10;

/// A bin departing from the core law by more than this factor (either way), and by more than
/// three times its own scatter, ends the reliable range.
pub const FLOOR_FACTOR: f64 = 1.5;

/// Largest width of one continued scale, in decades of wavelength.
pub const DECADES_PER_SCALE: f64 = 1.0;

/// Fewest bins of a fit.
pub const MIN_FIT_BINS: usize = 3;

/// Where the reliable range of the measured PSD ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RangeEnd {
    /// The PSD rises above the law: a noise floor.
    NoiseFloor,
    /// The PSD falls below the law: the instrument's (or generator's) cut-off.
    CutOff,
    /// The law holds to the Nyquist wavenumber.
    Nyquist,
}

/// The self-affine fit of a measured PSD (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsdFit {
    /// Hurst exponent of the continuation (fitted, or `extend_hurst`).
    pub hurst: f64,
    /// Standard error of `hurst` (0 when it was given).
    pub hurst_error: f64,
    /// The Hurst exponent the fit found (also when `extend_hurst` overrides it), and its error.
    pub fitted_hurst: f64,
    pub fitted_hurst_error: f64,
    /// `C1` (m^3) at `reference_wavelength` of the law used.
    pub level: f64,
    /// Relative standard error of `level`.
    pub level_error: f64,
    /// `lambda_ref` (m): the weighted centre of the fit range.
    pub reference_wavelength: f64,
    /// Long end of the fit range (m): the end of the macro range.
    pub fit_long: f64,
    /// Short end of the fit range (m): where the reliable range ends.
    pub fit_short: f64,
    /// What ends the reliable range.
    pub range_end: RangeEnd,
    /// The noise floor's level (m^3): the mean `C1` of the bins above the range end when it is
    /// a noise floor; `None` otherwise.
    pub noise_level: Option<f64>,
    /// Bins and modes in the fit.
    pub bins: usize,
    pub modes: usize,
    /// Rms of the fit's residuals in `ln C1` (per bin, weighted).
    pub residual_rms: f64,
    /// Length of the record whose PSD was fitted (m).
    pub record_length: f64,
    /// Where the level comes from: `None`, the record's fit; `Some(L)`, refitted with the
    /// record's `H` on the PSD of a window of length `L` (m) cut from it ([`refit_level`]).
    pub window_length: Option<f64>,
    /// The record's own level at `reference_wavelength` (m^3), when the level was refitted on a
    /// window.
    pub record_level: Option<f64>,
}

impl PsdFit {
    /// The continued law `C1(q)` (m^3) at `q` (rad/m).
    pub fn c1(&self, q: f64) -> f64 {
        let q_ref = 2.0 * PI / self.reference_wavelength;
        self.level * (q / q_ref).powf(-(1.0 + 2.0 * self.hurst))
    }

    /// The fitted law (with its own `H`) over its fit range: `points` log-spaced `(q, C1)`
    /// pairs, for plots.
    pub fn fit_line(&self, points: usize) -> Vec<(f64, f64)> {
        log_points(2.0 * PI / self.fit_long, 2.0 * PI / self.fit_short, points)
            .into_iter()
            .map(|q| (q, self.c1(q)))
            .collect()
    }

    /// The continuation `C1(q)` from `from` down to `to` (wavelengths, m): `points` log-spaced
    /// `(q, C1)` pairs, for plots.
    pub fn continuation_line(&self, from: f64, to: f64, points: usize) -> Vec<(f64, f64)> {
        log_points(2.0 * PI / from, 2.0 * PI / to, points)
            .into_iter()
            .map(|q| (q, self.c1(q)))
            .collect()
    }
}

fn log_points(a: f64, b: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// One log bin of the PSD.
#[derive(Debug, Clone)]
struct Bin {
    /// ln of the bin's abscissa: where the law takes the bin's mean (see [`Bin::place`]).
    x: f64,
    /// ln of the mean C1.
    y: f64,
    /// modes.
    m: usize,
    /// the wavenumbers of its modes
    q: Vec<f64>,
    c1: f64,
}

impl Bin {
    /// Places the bin where a power law of exponent `s` takes the bin's mean value,
    /// `q_b = (mean q^s)^(1/s)` (the geometric mean for `s = 0`): the mean of a steep law over
    /// a tenth of a decade lies 1.4 % above its value at the geometric mean (exponent -2.5).
    fn place(&mut self, s: f64) {
        let lnq = self.q.iter().map(|q| q.ln()).sum::<f64>() / self.m as f64;
        self.x = if s.abs() < 1e-12 {
            lnq
        } else {
            // mean of exp(s (ln q - lnq)), stable for steep s
            let mean = self
                .q
                .iter()
                .map(|q| (s * (q.ln() - lnq)).exp())
                .sum::<f64>()
                / self.m as f64;
            lnq + mean.ln() / s
        };
    }
}

fn bins(psd: &Psd) -> Vec<Bin> {
    let mut out: Vec<Bin> = Vec::new();
    let Some(&q0) = psd.q.first() else {
        return out;
    };
    if q0 <= 0.0 {
        return out;
    }
    let per = BINS_PER_DECADE as f64;
    let bin_of = |q: f64| ((q / q0).log10() * per + 1e-9).floor() as i64;
    let mut cur = i64::MIN;
    let mut qs: Vec<f64> = Vec::new();
    let mut sc = 0.0;
    let flush = |qs: &mut Vec<f64>, sc: f64, out: &mut Vec<Bin>| {
        if !qs.is_empty() && sc > 0.0 {
            let m = qs.len();
            let c1 = sc / m as f64;
            let mut b = Bin {
                x: 0.0,
                y: c1.ln(),
                m,
                q: std::mem::take(qs),
                c1,
            };
            b.place(0.0);
            out.push(b);
        }
        qs.clear();
    };
    for (&q, &c) in psd.q.iter().zip(&psd.c1) {
        let b = bin_of(q);
        if b != cur {
            flush(&mut qs, sc, &mut out);
            sc = 0.0;
            cur = b;
        }
        qs.push(q);
        sc += c.max(0.0);
    }
    flush(&mut qs, sc, &mut out);
    out
}

impl Bin {
    fn q_lo(&self) -> f64 {
        self.q[0]
    }
    fn q_hi(&self) -> f64 {
        self.q[self.m - 1]
    }
}

/// [`wls`] with the bins placed for the fitted exponent ([`Bin::place`]), twice.
fn wls_placed(bins: &mut [Bin], slope: Option<f64>) -> Option<(f64, f64, f64, f64, f64, f64)> {
    let mut r = wls(bins, slope)?;
    for _ in 0..2 {
        for b in bins.iter_mut() {
            b.place(r.0);
        }
        r = wls(bins, slope)?;
    }
    Some(r)
}

/// Weighted least squares `y = a + b (x - x_c)`: `(b, a, x_c, se_b, se_a, residual_rms)`,
/// `b` fixed when given (then `se_b = 0`). Standard errors from the weighted residuals.
fn wls(bins: &[Bin], slope: Option<f64>) -> Option<(f64, f64, f64, f64, f64, f64)> {
    let free = usize::from(slope.is_none()) + 1;
    if bins.len() <= free {
        return None;
    }
    let sw: f64 = bins.iter().map(|b| b.m as f64).sum();
    let xc = bins.iter().map(|b| b.m as f64 * b.x).sum::<f64>() / sw;
    let yc = bins.iter().map(|b| b.m as f64 * b.y).sum::<f64>() / sw;
    let sxx: f64 = bins.iter().map(|b| b.m as f64 * (b.x - xc).powi(2)).sum();
    let sxy: f64 = bins
        .iter()
        .map(|b| b.m as f64 * (b.x - xc) * (b.y - yc))
        .sum();
    let b = match slope {
        Some(s) => s,
        None if sxx > 0.0 => sxy / sxx,
        None => return None,
    };
    let a = yc;
    let ss: f64 = bins
        .iter()
        .map(|bn| bn.m as f64 * (bn.y - a - b * (bn.x - xc)).powi(2))
        .sum();
    let dof = (bins.len() - free) as f64;
    // residual variance per unit weight (a mode's variance in ln C1 times the misfit)
    let s2 = ss / dof;
    let se_b = if slope.is_some() {
        0.0
    } else {
        (s2 / sxx).sqrt()
    };
    let se_a = (s2 / sw).sqrt();
    let rms = (ss / sw).sqrt();
    Some((b, a, xc, se_b, se_a, rms))
}

/// The long end of the fit range for a profile of length `length` (m) and the scene's
/// cut-offs: the first cut-off (the end of the macro range), or a quarter of the record without
/// cut-offs.
pub fn default_fit_long(length: f64, cutoffs: &[f64]) -> f64 {
    cutoffs.first().copied().unwrap_or(0.25 * length)
}

/// Fits the self-affine law to `psd` from `long` (m, the end of the macro range) to where the
/// reliable range ends (see the module doc). `hurst` fixes `H`. Errors when the range holds
/// fewer than [`MIN_FIT_BINS`] bins or the fit is degenerate, naming the range.
pub fn fit_psd(psd: &Psd, long: f64, hurst: Option<f64>) -> Result<PsdFit, SurfaceError> {
    if !(long.is_finite() && long > 0.0) {
        return Err(SurfaceError::parameter(
            "fit_long",
            long,
            "must be a positive wavelength (m)",
        ));
    }
    if let Some(h) = hurst
        && !(h > 0.0 && h <= 1.0)
    {
        return Err(SurfaceError::parameter(
            "extend_hurst",
            h,
            "must lie in (0, 1]",
        ));
    }
    let record_length = match psd.q.first() {
        Some(&q) if q > 0.0 => 2.0 * PI / q,
        _ => {
            return Err(SurfaceError::parameter(
                "psd",
                "empty",
                "no wavenumbers to fit",
            ));
        }
    };
    let q_nyq = psd.q.last().copied().unwrap_or(0.0);
    let q_a = 2.0 * PI / long;
    let all: Vec<Bin> = bins(psd)
        .into_iter()
        .filter(|b| b.q_lo() >= q_a * (1.0 - 1e-9))
        .collect();
    let few = |what: &str, n: usize| {
        SurfaceError::parameter(
            "psd fit",
            format!("{n} bin(s)"),
            format!(
                "{what}: the measured PSD from {long:.3e} m (the end of the macro range) down to \
                 the Nyquist wavelength {:.3e} m holds too few modes to fit a power law (at \
                 least {MIN_FIT_BINS} log bins needed); lower the first cut-off or use a longer \
                 record",
                2.0 * PI / q_nyq
            ),
        )
    };
    let mut all = all;
    let n_core = all
        .iter()
        .take_while(|b| b.q_hi() <= 10.0 * q_a * (1.0 + 1e-9))
        .count();
    if n_core < MIN_FIT_BINS {
        return Err(few("core decade", n_core));
    }
    let (cb, ca, cxc, _, _, _) =
        wls_placed(&mut all[..n_core], None).ok_or_else(|| few("core decade", n_core))?;
    for b in all[n_core..].iter_mut() {
        b.place(cb);
    }
    let law = |x: f64| ca + cb * (x - cxc);
    // a bin of m modes scatters by 1/sqrt(m) in ln C1
    let off = |b: &Bin| (b.y - law(b.x)).abs() > FLOOR_FACTOR.ln().max(3.0 / (b.m as f64).sqrt());
    let mut end = all.len();
    let mut range_end = RangeEnd::Nyquist;
    for i in n_core..all.len() {
        let next_off = all.get(i + 1).is_none_or(off);
        if off(&all[i]) && next_off {
            end = i;
            range_end = if all[i].y > law(all[i].x) {
                RangeEnd::NoiseFloor
            } else {
                RangeEnd::CutOff
            };
            break;
        }
    }
    let fit_short = if end < all.len() {
        2.0 * PI / all[end].q_lo()
    } else {
        2.0 * PI / q_nyq
    };
    let noise_level = (range_end == RangeEnd::NoiseFloor).then(|| {
        let rest = &all[end..];
        rest.iter().map(|b| b.c1 * b.m as f64).sum::<f64>()
            / rest.iter().map(|b| b.m as f64).sum::<f64>()
    });
    let fit_bins = &mut all[..end];
    if fit_bins.len() < MIN_FIT_BINS {
        return Err(few("reliable range", fit_bins.len()));
    }
    let n_bins = fit_bins.len();
    let (b, a, xc, se_b, se_a, rms) =
        wls_placed(fit_bins, None).ok_or_else(|| few("reliable range", n_bins))?;
    let fitted_hurst = -0.5 * (1.0 + b);
    let fitted_hurst_error = 0.5 * se_b;
    let (h, h_err, a, se_a, rms) = match hurst {
        None => (fitted_hurst, fitted_hurst_error, a, se_a, rms),
        Some(h) => {
            let (_, a2, _, _, se2, rms2) = wls_placed(fit_bins, Some(-(1.0 + 2.0 * h)))
                .ok_or_else(|| few("reliable range", n_bins))?;
            (h, 0.0, a2, se2, rms2)
        }
    };
    if !(h.is_finite() && a.is_finite()) {
        return Err(SurfaceError::parameter(
            "psd fit",
            format!("H = {h}"),
            "the fit is degenerate",
        ));
    }
    if !(h > 0.0 && h <= 1.0) {
        return Err(SurfaceError::parameter(
            "psd fit",
            format!("H = {h:.3} +- {h_err:.3}"),
            format!(
                "the fitted Hurst exponent is outside (0, 1]: the measured PSD from {long:.3e} m                  to {:.3e} m is not a self-affine band to continue; set extend_hurst",
                2.0 * PI
                    / q_nyq.min(if end < all.len() {
                        all[end].q_lo()
                    } else {
                        q_nyq
                    })
            ),
        ));
    }
    Ok(PsdFit {
        hurst: h,
        hurst_error: h_err,
        fitted_hurst,
        fitted_hurst_error,
        level: a.exp(),
        level_error: se_a,
        reference_wavelength: 2.0 * PI / xc.exp(),
        fit_long: long,
        fit_short,
        range_end,
        noise_level,
        bins: n_bins,
        modes: all[..end].iter().map(|b| b.m).sum(),
        residual_rms: rms,
        record_length,
        window_length: None,
        record_level: None,
    })
}

/// The law of `fit` (its `H` and fit range) with the level refitted on `window`, the PSD of a
/// window cut from the fitted record: weighted least squares in `ln C1` with the slope fixed,
/// over the window's bins inside the fit range. A short window's PSD holds too few modes for
/// `H` (2 cm CAPTIF windows give fitted `H` from -0.3 to 0.9), but enough for the level of its
/// own micro-texture, which varies along a road by more than the fit's error (the rms slope of
/// the band 1 mm .. 0.225 mm is 0.46 to 2.35 in the 2 cm windows of CAPTIF station 0); so the
/// continuation takes `H` from the record and joins the window's own spectrum.
pub fn refit_level(fit: &PsdFit, window: &Psd) -> Result<PsdFit, SurfaceError> {
    let (qa, qb) = (2.0 * PI / fit.fit_long, 2.0 * PI / fit.fit_short);
    let mut inside: Vec<Bin> = bins(window)
        .into_iter()
        .filter(|b| b.q_lo() >= qa * (1.0 - 1e-9) && b.q_hi() < qb * (1.0 + 1e-9))
        .collect();
    let length = window.q.first().map_or(0.0, |q| 2.0 * PI / q);
    let n = inside.len();
    let (_, a, xc, _, se_a, rms) = wls_placed(&mut inside, Some(-(1.0 + 2.0 * fit.hurst)))
        .ok_or_else(|| {
            SurfaceError::parameter(
                "psd fit",
                format!("{n} bin(s)"),
                format!(
                    "the window ({length:.3e} m) holds too few modes between {:.3e} m and                      {:.3e} m to fit the level of its spectrum",
                    fit.fit_long, fit.fit_short
                ),
            )
        })?;
    let reference_wavelength = 2.0 * PI / xc.exp();
    Ok(PsdFit {
        level: a.exp(),
        level_error: se_a,
        record_level: Some(fit.c1(xc.exp())),
        reference_wavelength,
        residual_rms: rms,
        window_length: Some(length),
        bins: n,
        modes: inside.iter().map(|b| b.m).sum(),
        ..fit.clone()
    })
}

/// The fit of a scene's continuation from profiles: `H` and the range on `record` (the whole
/// file a window was cut from, or the scene's profile itself), the level refitted on `window`
/// when it is a window cut from `record` ([`refit_level`]). `long`: [`default_fit_long`].
pub fn fit_profiles(
    record: &Profile,
    window: Option<&Profile>,
    long: f64,
    hurst: Option<f64>,
) -> Result<PsdFit, SurfaceError> {
    let on_record = fit_psd(&super::psd(record), long, hurst)?;
    match window {
        Some(w) => refit_level(&on_record, &super::psd(w)),
        None => Ok(on_record),
    }
}

/// What a PSD plot draws of a continuation (all `(q rad/m, C1 m^3)`): the measured PSD
/// log-binned, the fitted law over its fit range, the continued law from `from` down to `to`,
/// and the noise floor (from the end of the reliable range to the Nyquist wavenumber, at its
/// mean level) when the range ended at one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsdCurves {
    pub measured: Vec<(f64, f64)>,
    pub fit: Vec<(f64, f64)>,
    pub continuation: Vec<(f64, f64)>,
    pub noise_floor: Option<[(f64, f64); 2]>,
    /// The fit range as wavelengths `[long, short]` (m), for markers.
    pub fit_range: [f64; 2],
}

/// The curves of [`PsdCurves`] for `profile` (the scene's) and its continuation `fit` from
/// `from` to `to` (wavelengths, m). `bins_per_decade` bins the measured PSD.
pub fn psd_curves(
    profile: &Profile,
    fit: &PsdFit,
    from: f64,
    to: f64,
    bins_per_decade: usize,
) -> PsdCurves {
    let measured = super::psd(profile).log_binned(bins_per_decade);
    let q_nyq = PI / profile.dx;
    PsdCurves {
        measured: measured.q.iter().copied().zip(measured.c1).collect(),
        fit: fit.fit_line(32),
        continuation: fit.continuation_line(from, to, 32),
        noise_floor: fit
            .noise_level
            .map(|n| [(2.0 * PI / fit.fit_short, n), (q_nyq, n)]),
        fit_range: [fit.fit_long, fit.fit_short],
    }
}

/// The continued bands `[short, long)` from `from` (m, the measured chain's shortest
/// wavelength, exclusive) down to `to` (m), coarsest first: `ceil(log10(from/to) /
/// DECADES_PER_SCALE)` scales of equal width in `log lambda`. Empty when `to >= from`.
pub fn continued_bands(from: f64, to: f64) -> Vec<(f64, f64)> {
    if !(from.is_finite() && to.is_finite() && to > 0.0 && to < from) {
        return Vec::new();
    }
    let decades = (from / to).log10();
    let n = ((decades / DECADES_PER_SCALE) - 1e-9).ceil().max(1.0) as usize;
    let r = (from / to).powf(1.0 / n as f64);
    let mut long = from;
    (0..n)
        .map(|i| {
            let short = if i + 1 == n { to } else { long / r };
            let band = (short, long);
            long = short;
            band
        })
        .collect()
}

/// A periodic random-phase window of the law `fit` over `length` (m), `points` samples, holding
/// the modes with `short <= lambda < long`, phases from a ChaCha8 generator seeded with `seed`
/// on stream `stream` (one stream per continued scale). Errors when `points` cannot represent
/// the band's shortest mode or no mode falls in the band.
pub fn band_profile(
    fit: &PsdFit,
    length: f64,
    points: usize,
    short: f64,
    long: f64,
    seed: u64,
    stream: u64,
) -> Result<Profile, SurfaceError> {
    if !(length.is_finite() && length > 0.0 && short > 0.0 && long > short) {
        return Err(SurfaceError::parameter(
            "band",
            format!("[{short}, {long}) over {length}"),
            "needs 0 < short < long and a positive window length (m)",
        ));
    }
    if (points as f64) <= 2.0 * length / short {
        return Err(SurfaceError::parameter(
            "points",
            points,
            format!(
                "too few to represent the wavelength {short} m on a window of {length} m: need \
                 more than {:.0}",
                2.0 * length / short
            ),
        ));
    }
    let n = points;
    let dq = 2.0 * PI / length;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut spec = vec![Complex::new(0.0, 0.0); n / 2 + 1];
    let mut any = false;
    for (k, zk) in spec.iter_mut().enumerate().skip(1) {
        // draw for every mode, so that the phases do not depend on the band
        let phase = rng.random::<f64>() * 2.0 * PI;
        let lambda = length / k as f64;
        if !in_band(lambda, short, Some(long)) {
            continue;
        }
        let c = fit.c1(k as f64 * dq);
        any = true;
        *zk = if n.is_multiple_of(2) && k == n / 2 {
            let sign = if phase < PI { 1.0 } else { -1.0 };
            Complex::new(sign * n as f64 * (2.0 * c * dq).sqrt(), 0.0)
        } else {
            Complex::from_polar(n as f64 * (c * dq).sqrt(), phase)
        };
    }
    if !any {
        return Err(SurfaceError::parameter(
            "band",
            format!("[{short}, {long})"),
            format!("no Fourier mode of the {length} m window lies in the band"),
        ));
    }
    Ok(Profile {
        dx: length / n as f64,
        z: inverse_spectrum(&spec, n),
        x0: 0.0,
        dropouts: 0,
        source: format!(
            "continuation H={:.3} seed={seed} stream={stream} [{short:.3e} m <= lambda < {long:.3e} m]",
            fit.hurst
        ),
    })
}

/// The measured PSD up to `2 pi / from` joined to the continued law from there to
/// `2 pi / to` (rad/m), for the analytic theory: the continued points start one `dq` above the
/// last measured one and grow geometrically to `points_per_decade` a decade, so that the
/// quadrature cells of [`crate::theory::quadrature_weights`] change smoothly at the junction.
pub fn continued_psd(
    measured: &Psd,
    fit: &PsdFit,
    from: f64,
    to: f64,
    points_per_decade: usize,
) -> Psd {
    let q1 = 2.0 * PI / from;
    let q2 = 2.0 * PI / to;
    let mut out = Psd {
        q: Vec::new(),
        c1: Vec::new(),
    };
    for (&q, &c) in measured.q.iter().zip(&measured.c1) {
        if q <= q1 * (1.0 + 1e-12) {
            out.q.push(q);
            out.c1.push(c);
        }
    }
    let dq = measured.dq().max(f64::MIN_POSITIVE);
    let ratio = 10f64.powf(1.0 / points_per_decade.max(1) as f64);
    let mut q = out.q.last().copied().unwrap_or(q1);
    loop {
        q = (q + dq).max(q * ratio);
        if q > q2 * (1.0 + 1e-12) {
            break;
        }
        out.q.push(q);
        out.c1.push(fit.c1(q));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{SelfAffine, psd, self_affine};

    #[test]
    fn bands_cover_the_continued_range() {
        let b = continued_bands(225e-6, 1e-6);
        assert_eq!(b.len(), 3);
        assert!((b[0].1 - 225e-6).abs() < 1e-18 && (b[2].0 - 1e-6).abs() < 1e-18);
        for w in b.windows(2) {
            assert_eq!(w[0].0, w[1].1);
        }
        let r = b[0].1 / b[0].0;
        assert!(r <= 10.0 && (r - (225.0f64).powf(1.0 / 3.0)).abs() < 1e-9);
        assert_eq!(continued_bands(1e-4, 1e-5).len(), 1);
        assert!(continued_bands(1e-5, 1e-4).is_empty());
    }

    #[test]
    fn fit_recovers_a_generated_law_and_finds_its_cut_off() {
        let p = self_affine(&SelfAffine {
            hurst: 0.75,
            rms_height: 1e-4,
            length: 0.1,
            points: 20_000,
            long_cutoff: 0.1,
            rolloff: 10e-3,
            short_cutoff: 100e-6,
            seed: 4,
        })
        .unwrap();
        let f = fit_psd(&psd(&p), 5e-3, None).unwrap();
        assert!((f.hurst - 0.75).abs() < 1e-3, "H {}", f.hurst);
        assert_eq!(f.range_end, RangeEnd::CutOff);
        assert!((90e-6..130e-6).contains(&f.fit_short), "{}", f.fit_short);
        // the level is the generator's law
        let s = psd(&p);
        let k = s.q.iter().position(|&q| q > 2.0 * PI / 1e-3).unwrap();
        assert!((f.c1(s.q[k]) / s.c1[k] - 1.0).abs() < 1e-6);
        let fixed = fit_psd(&psd(&p), 5e-3, Some(0.5)).unwrap();
        assert_eq!((fixed.hurst, fixed.hurst_error), (0.5, 0.0));
        assert!((fixed.fitted_hurst - 0.75).abs() < 1e-3);
    }

    #[test]
    fn band_profile_has_the_law_in_its_band() {
        let fit = PsdFit {
            hurst: 0.8,
            hurst_error: 0.0,
            fitted_hurst: 0.8,
            fitted_hurst_error: 0.0,
            level: 1e-15,
            level_error: 0.0,
            reference_wavelength: 1e-4,
            fit_long: 1e-3,
            fit_short: 1e-4,
            range_end: RangeEnd::Nyquist,
            noise_level: None,
            bins: 10,
            modes: 100,
            residual_rms: 0.0,
            record_length: 1e-2,
            window_length: None,
            record_level: None,
        };
        let p = band_profile(&fit, 4e-4, 1024, 1e-5, 1e-4, 3, 1).unwrap();
        let s = psd(&p);
        for (&q, &c) in s.q.iter().zip(&s.c1) {
            let lambda = 2.0 * PI / q;
            if in_band(lambda, 1e-5, Some(1e-4)) {
                assert!((c / fit.c1(q) - 1.0).abs() < 1e-9);
            } else {
                assert!(c < 1e-12 * fit.c1(q));
            }
        }
        // another stream, other phases, the same spectrum
        let p2 = band_profile(&fit, 4e-4, 1024, 1e-5, 1e-4, 3, 2).unwrap();
        assert!(p.z != p2.z);
        assert!((psd(&p2).rms_height() / s.rms_height() - 1.0).abs() < 1e-9);
    }
}
