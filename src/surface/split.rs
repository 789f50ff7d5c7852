//! Scale separation by a sharp spectral band split on the periodic window.
//!
//! A Fourier mode `k` of a window of length `L` has wavelength `lambda_k = L / k` (the mean,
//! `k = 0`, has infinite wavelength). A band `[short, long)` holds the modes with
//! `short <= lambda < long`; the thresholds are compared with a relative tolerance of `1e-9`, so a
//! mode that falls exactly on a cut-off belongs to the coarser band, and a mode exactly at
//! `lambda_min` is kept. With cut-offs `lambda_1 > lambda_2 > ... > lambda_m` and the shortest
//! kept wavelength `lambda_min`:
//!
//! * scale 0 (macro): `lambda >= lambda_1`, including the mean;
//! * scale i: `lambda_{i+1} <= lambda < lambda_i`;
//! * scale m (micro): `lambda_min <= lambda < lambda_m`.
//!
//! The bands are disjoint and cover `lambda >= lambda_min`, so the scales sum to the profile
//! low-passed at `lambda_min`, and exactly to the profile when `lambda_min` is `None` or at most
//! the Nyquist wavelength `2 dx`. Each scale is orthogonal to the others, so their `Rq^2` add up.

use num_complex::Complex;

use super::psd::{inverse_spectrum, spectrum};
use super::{Profile, SurfaceError};

/// Relative tolerance of the band thresholds.
const BAND_TOL: f64 = 1e-9;

/// Sampling steps per shortest kept wavelength by default.
pub const DEFAULT_SHORTEST_STEPS: f64 = 6.0;

/// Default shortest kept wavelength `lambda_min = 6 dx`.
///
/// Why 6 steps: the last octave and a half below it is where a laser profiler's spot size
/// (typically a few sampling steps wide), its noise floor and the anti-aliasing roll-off live,
/// so those modes describe the instrument rather than the road; a wavelength of 6 steps is still
/// represented by 6 samples, which a finite-element contact surface with a few elements per
/// sample resolves; and it stays well below the texture wavelengths that drive hysteresis
/// friction (macro-texture down to 0.5 mm, micro-texture below). For CAPTIF's 37.5 um step it
/// gives 0.225 mm. On the CAPTIF station files the log-binned `C1` falls as `q^-2.7`
/// (`H` about 0.85) from 14 mm down to about 0.7 mm, then flattens steadily (local exponent
/// 2.2 at 0.45 mm, 1.7 at 0.18 mm, 1.3 at 0.11 mm): a noise floor. At 0.225 mm the measured PSD
/// is about twice the extrapolated texture spectrum, i.e. noise and texture are comparable there,
/// so 6 dx is the resolution limit rather than a safe margin; studies of the micro-scale should
/// raise it. It changes `mu_hys` and `A/A0` strongly, so it is always shown and is a user
/// setting.
pub fn default_shortest_wavelength(dx: f64) -> f64 {
    DEFAULT_SHORTEST_STEPS * dx
}

/// Is a mode of wavelength `lambda` inside the band `[short, long)` (`long = None`: no upper
/// bound)?
pub fn in_band(lambda: f64, short: f64, long: Option<f64>) -> bool {
    lambda >= short * (1.0 - BAND_TOL) && long.is_none_or(|l| lambda < l * (1.0 - BAND_TOL))
}

fn check_cutoffs(cutoffs: &[f64], shortest: Option<f64>) -> Result<(), SurfaceError> {
    for (i, &c) in cutoffs.iter().enumerate() {
        if !(c.is_finite() && c > 0.0) {
            return Err(SurfaceError::parameter(
                format!("cutoffs[{i}]"),
                c,
                "a cut-off wavelength must be a finite length > 0 (m)",
            ));
        }
        if i > 0 && c >= cutoffs[i - 1] {
            return Err(SurfaceError::parameter(
                format!("cutoffs[{i}]"),
                c,
                format!(
                    "cut-offs must be strictly decreasing (largest first); the previous one is {}",
                    cutoffs[i - 1]
                ),
            ));
        }
    }
    if let Some(s) = shortest {
        if !(s.is_finite() && s > 0.0) {
            return Err(SurfaceError::parameter(
                "shortest_wavelength",
                s,
                "must be a finite length > 0 (m)",
            ));
        }
        if let Some(&last) = cutoffs.last()
            && s >= last
        {
            return Err(SurfaceError::parameter(
                "shortest_wavelength",
                s,
                format!("must be below the last cut-off wavelength {last} m"),
            ));
        }
    }
    Ok(())
}

/// The bands `[short, long)` of the scales, coarsest first (`long = None` for the macro scale).
pub fn bands(cutoffs: &[f64], shortest: f64) -> Vec<(f64, Option<f64>)> {
    let mut out = Vec::with_capacity(cutoffs.len() + 1);
    let mut long = None;
    for &c in cutoffs {
        out.push((c, long));
        long = Some(c);
    }
    out.push((shortest, long));
    out
}

/// Splits `p` into `cutoffs.len() + 1` scales, coarsest first (see the module doc). `cutoffs`
/// (m) strictly decreasing; `shortest_wavelength = None` keeps every mode (no low-pass).
pub fn split_scales(
    p: &Profile,
    cutoffs: &[f64],
    shortest_wavelength: Option<f64>,
) -> Result<Vec<Profile>, SurfaceError> {
    check_cutoffs(cutoffs, shortest_wavelength)?;
    let n = p.z.len();
    if n < 2 {
        return Err(SurfaceError::parameter(
            "profile",
            &p.source,
            "needs at least 2 samples to split",
        ));
    }
    let l = p.len();
    let shortest = shortest_wavelength.unwrap_or(0.0);
    let spec = spectrum(&p.z);
    let mut out = Vec::with_capacity(cutoffs.len() + 1);
    for (index, (short, long)) in bands(cutoffs, shortest).into_iter().enumerate() {
        let masked: Vec<Complex<f64>> = spec
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let lambda = if k == 0 { f64::INFINITY } else { l / k as f64 };
                if in_band(lambda, short, long) {
                    c
                } else {
                    Complex::new(0.0, 0.0)
                }
            })
            .collect();
        out.push(Profile {
            dx: p.dx,
            z: inverse_spectrum(&masked, n),
            x0: p.x0,
            dropouts: p.dropouts,
            source: format!(
                "{} [scale {index}: {} m <= lambda < {}]",
                p.source,
                short,
                long.map_or("inf".to_string(), |v| format!("{v} m"))
            ),
        });
    }
    Ok(out)
}

/// A periodic finite-element window for one scale: the samples of `p` from `x_start` (m, in
/// `p`'s abscissa, wrapping periodically) over `length` (m, at most the period), their linear
/// trend removed by end matching, keeping only the Fourier modes of the sub-window with
/// `short <= lambda < long` (`long = None`: no upper bound; the mean is dropped), resampled
/// spectrally (trigonometric interpolation, exact for the kept band) to `points` samples of step
/// `length_w / points`, where `length_w = round(length / dx) dx` is the window actually taken.
///
/// The trend removed is the chord from the window's first sample to the sample just after its
/// end (the periodic continuation's next sample), not a least-squares line: a least-squares fit
/// leaves a jump between the window's ends, whose periodic sawtooth leaks into every band with
/// Fourier coefficients `~ 1/k`; end matching leaves only a kink (`~ 1/k^2`) and leaves a window
/// that already holds whole periods of its modes untouched. A ramp is removed exactly.
///
/// Errors when `points` cannot represent the band's shortest mode (it needs
/// `points > 2 length_w / lambda`), when the window has fewer than 4 samples, or on bad values.
/// The result carries the parent's `dropouts`.
pub fn band_window(
    p: &Profile,
    x_start: f64,
    length: f64,
    long: Option<f64>,
    short: f64,
    points: usize,
) -> Result<Profile, SurfaceError> {
    let n = p.z.len();
    if !(x_start.is_finite()) {
        return Err(SurfaceError::parameter(
            "x_start",
            x_start,
            "must be finite (m)",
        ));
    }
    if !(length.is_finite() && length > 0.0 && length <= p.len() * (1.0 + 1e-9)) {
        return Err(SurfaceError::parameter(
            "length",
            length,
            format!("must be > 0 and at most the profile's period {} m", p.len()),
        ));
    }
    if !(short.is_finite() && short > 0.0) {
        return Err(SurfaceError::parameter(
            "short",
            short,
            "must be a finite wavelength > 0 (m)",
        ));
    }
    if let Some(lg) = long
        && !(lg.is_finite() && lg > short)
    {
        return Err(SurfaceError::parameter(
            "long",
            lg,
            format!("must be a finite wavelength above short = {short} m"),
        ));
    }
    if points < 4 {
        return Err(SurfaceError::parameter(
            "points",
            points,
            "must be at least 4",
        ));
    }
    let m = ((length / p.dx).round() as usize).min(n);
    if m < 4 {
        return Err(SurfaceError::parameter(
            "length",
            length,
            format!("holds {m} sample(s) of step {} m; at least 4 needed", p.dx),
        ));
    }
    let i0 = ((x_start - p.x0) / p.dx).round().rem_euclid(n as f64) as usize % n;
    let mut sub: Vec<f64> = (0..m).map(|j| p.z[(i0 + j) % n]).collect();
    // End matching: remove the chord from the first sample to the sample that follows the
    // window, so that the periodic continuation of the window has no jump.
    let next = p.z[(i0 + m) % n];
    let (z0, slope) = (sub[0], (next - sub[0]) / m as f64);
    for (j, v) in sub.iter_mut().enumerate() {
        *v -= z0 + slope * j as f64;
    }
    let spec = spectrum(&sub);
    let lw = m as f64 * p.dx;
    let mut out = vec![Complex::new(0.0, 0.0); points / 2 + 1];
    let scale = points as f64 / m as f64;
    for (k, &c) in spec.iter().enumerate().skip(1) {
        let lambda = lw / k as f64;
        if !in_band(lambda, short, long) {
            continue;
        }
        let representable = 2 * k < points || (2 * k == points && 2 * k == m);
        if !representable {
            return Err(SurfaceError::parameter(
                "points",
                points,
                format!(
                    "too few to represent the wavelength {lambda} m of the band on a window of \
                     {lw} m: need more than {} points",
                    2 * k
                ),
            ));
        }
        out[k] = c * scale;
    }
    Ok(Profile {
        dx: lw / points as f64,
        z: inverse_spectrum(&out, points),
        x0: p.x0 + i0 as f64 * p.dx,
        dropouts: p.dropouts,
        source: format!(
            "{} [window {} m + {lw} m, {short} m <= lambda < {}, {points} points]",
            p.source,
            p.x0 + i0 as f64 * p.dx,
            long.map_or("inf".to_string(), |v| format!("{v} m"))
        ),
    })
}
