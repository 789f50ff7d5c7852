//! Cleaning a measured profile: reference plates, window, drop-outs, resampling, spikes, sign
//! and trend. The loader ([`super::load::load_profile`]) runs the whole chain, in this order:
//!
//! 1. sort by `x` if the file was not ascending (duplicate `x` is an error);
//! 2. cut reference plates ([`detect_plates`]) when asked ([`PlateMode`]);
//! 3. keep the window `x_start <= x < x_start + length` if one is given;
//! 4. drop missing heights at the two ends of the kept range (they cannot be interpolated);
//! 5. refuse the window if more than `max_missing_fraction` (default 20 %) of its heights are
//!    missing, or if one run of missing heights spans more than `max_gap` (default
//!    [`default_max_gap`]: `min(10 mm, 5 % of the record)`) between its valid neighbours;
//! 6. fill the remaining drop-outs by linear interpolation in `x` ([`fill_gaps`]), counted in
//!    [`Profile::dropouts`];
//! 7. if the abscissa is uniform to within 10 % of the mean step (files print `x` rounded, e.g.
//!    CAPTIF's 37.5 um step written as 0.037/0.038 mm) keep the samples and take the mean step;
//!    otherwise resample by linear interpolation onto a uniform grid whose step is the median
//!    spacing ([`resample_linear`]);
//! 8. optional spike filter ([`remove_spikes`]);
//! 9. height = -depth for depth columns, then the optional `invert`;
//! 10. a closed record, whose last sample repeats the first ([`is_closed`]: `x` written from 0
//!     to the period inclusive, as `numpy.linspace` does), loses its last sample;
//! 11. periodicity ([`is_periodic`], or `periodic = true | false`): a periodic record is used as
//!     it is; a non-periodic one is end-matched ([`end_match`]: the line through its two end
//!     points is removed), so that its periodic continuation has no jump;
//! 12. the mean is removed when `detrend` is on (default: on for a non-periodic record, off for
//!     a periodic one).
//!
//! # Periodic and non-periodic records
//!
//! Every consumer of a [`Profile`] (PSD, scale split, FE windows) takes it as one period of a
//! periodic line. A record that was not made periodic ends at another height than it starts,
//! and that jump, seen periodically, is a sawtooth whose Fourier coefficients fall only like
//! `1/k`: it leaks into every band, and the band-limited resampling of the FE windows turns it
//! into ringing (Gibbs) at the window's ends. A least-squares detrend does not remove it (it
//! leaves a jump of its own on any record, and gives one to a periodic record: a one-period sine
//! `sin(2 pi x / L)` has a least-squares slope, and removing it took 37 % of its `Rq`).
//!
//! * The test ([`is_periodic`]): the junction step `|z_first - z_last|` against the rms step
//!   `s = rms(z_{i+1} - z_i)` of the record. In a periodic record the junction is one more step
//!   of the same line, as large as the others; a Gaussian step exceeds `3 s` with probability
//!   0.3 %, and no step of a sine exceeds `sqrt(2) s`. A non-periodic record's ends differ by
//!   about `sqrt(2) Rq`, many times `s` on any finely sampled record (on a 2 cm CAPTIF window 20
//!   to 100 times). Hence periodic when `|z_first - z_last| <= 3 s` ([`PERIODIC_STEPS`]). A
//!   record misjudged either way costs little: a periodic one taken as non-periodic loses a line
//!   rising by at most `3 s` over the record, and a non-periodic one taken as periodic keeps a
//!   jump no larger than its ordinary steps.
//! * End matching ([`end_match`]): the line through the first and the last sample is removed
//!   (`z_i -= (z_last - z_first) (i - (n-1)/2) / (n - 1)`), after which the two ends are at the
//!   same height and the periodic continuation has a kink (Fourier coefficients `~ 1/k^2`)
//!   instead of a jump. It removes a linear trend exactly, keeps every sample (no taper that
//!   flattens the texture near the ends) and changes the record by a line only, i.e. only its
//!   longest wavelengths. (The FE windows cut from inside a profile match their ends the same
//!   way, by the chord to the next sample: [`super::split::band_window`].)
//!
//! Thresholds and why: a linear bridge over a gap of span `g` replaces all texture of wavelength
//! below about `2 g` in that stretch by a straight line, so `g` must stay well below the
//! wavelengths that matter for hysteresis friction (macro-texture, ISO 13473-1: 0.5 mm to 50 mm);
//! 10 mm keeps the bridge inside the lower part of the macro range, and the 5 % bound keeps short
//! (micro-texture) records honest. More than a fifth of the heights invented by interpolation
//! makes the statistics those of the interpolant, hence 20 %. CAPTIF texture records have about
//! 5 % to 7 % drop-outs in gaps of up to about 6 mm and pass with the defaults.

pub use super::options::{
    DEFAULT_MAX_GAP, DEFAULT_MAX_GAP_FRACTION, DEFAULT_MAX_MISSING_FRACTION, PlateCut,
};
use super::options::{
    FileFormat, LoadOptions, LoadReport, MIN_POINTS, Periodic, PlateMode, RawData,
};
use super::{Profile, SurfaceError};

/// The abscissa counts as uniform when every `x_i` is within this fraction of the mean step of
/// `x_0 + i dx`.
pub const UNIFORM_TOLERANCE: f64 = 0.1;

/// Plate detector: a sample is off the texture level when `|z - median| > PLATE_SIGMAS sigma`,
/// `sigma = 1.4826 MAD` of the central half of the record.
pub const PLATE_SIGMAS: f64 = 8.0;
/// Plates are looked for in this fraction of the record at each end.
pub const PLATE_ZONE: f64 = 0.25;
/// A plate is a run of off-level or missing samples spanning at least this fraction of the record.
pub const PLATE_MIN_SPAN_FRACTION: f64 = 0.005;
/// ... and holding at least this many off-level (finite) samples.
pub const PLATE_MIN_SAMPLES: usize = 10;
/// Margin cut beyond the plate edge (m), for the edge ramp (2 mm, as CAPTIF's own processing).
pub const PLATE_BUFFER: f64 = 2e-3;

/// A record is periodic when its junction step `|z_first - z_last|` is at most this many rms
/// sample-to-sample steps (see the module doc, "Periodic and non-periodic records").
pub const PERIODIC_STEPS: f64 = 3.0;

/// The last sample repeats the first when they differ by at most this fraction of the record's
/// height range (a closing sample computed at `x = L` equals the one at `x = 0` to rounding).
pub const CLOSED_TOLERANCE: f64 = 1e-9;

/// Rms of the sample-to-sample steps `z_{i+1} - z_i`, `i = 0 .. n-2` (the junction not
/// included); 0 below 2 samples.
pub fn rms_step(z: &[f64]) -> f64 {
    if z.len() < 2 {
        return 0.0;
    }
    let s: f64 = z.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    (s / (z.len() - 1) as f64).sqrt()
}

/// The periodicity test's figure: `|z_first - z_last| / rms_step(z)` (0 for a record whose
/// ends and steps are all zero, infinite for a flat record with a jump).
pub fn end_mismatch(z: &[f64]) -> f64 {
    let (Some(&a), Some(&b)) = (z.first(), z.last()) else {
        return 0.0;
    };
    let d = (b - a).abs();
    let s = rms_step(z);
    if d == 0.0 {
        0.0
    } else if s > 0.0 {
        d / s
    } else {
        f64::INFINITY
    }
}

/// Whether the record `z` joins periodically: [`end_mismatch`] at most [`PERIODIC_STEPS`].
pub fn is_periodic(z: &[f64]) -> bool {
    end_mismatch(z) <= PERIODIC_STEPS
}

/// Whether the last sample of `z` repeats the first (a closed record): equal to within
/// [`CLOSED_TOLERANCE`] of the height range, on a record that is not flat.
pub fn is_closed(z: &[f64]) -> bool {
    let (Some(&a), Some(&b)) = (z.first(), z.last()) else {
        return false;
    };
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let range = hi - lo;
    z.len() > MIN_POINTS && range > 0.0 && (b - a).abs() <= CLOSED_TOLERANCE * range
}

/// End matching of a non-periodic record: removes the line through its first and last sample,
/// centred (`z_i -= b (i - (n-1)/2)`, `b = (z_last - z_first)/(n-1)`), so that the two ends are
/// at the same height and the mean is unchanged. Returns `b` (per sample).
pub fn end_match(z: &mut [f64]) -> f64 {
    let n = z.len();
    if n < 2 {
        return 0.0;
    }
    let b = (z[n - 1] - z[0]) / (n - 1) as f64;
    let c = 0.5 * (n as f64 - 1.0);
    for (i, v) in z.iter_mut().enumerate() {
        *v -= b * (i as f64 - c);
    }
    // the ends exactly level (the centred line leaves them equal up to rounding)
    z[n - 1] = z[0];
    b
}

/// Default longest bridged gap for a record of length `record` (m): `min(10 mm, 5 % record)`.
pub fn default_max_gap(record: f64) -> f64 {
    DEFAULT_MAX_GAP.min(DEFAULT_MAX_GAP_FRACTION * record)
}

/// Median of a slice (reorders it); `None` if empty.
fn median_in_place(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let m = v.len() / 2;
    let (_, mid, _) = v.select_nth_unstable_by(m, f64::total_cmp);
    Some(*mid)
}

/// Detects reference plates at the two ends of a scan; `x` ascending, `z` with NaN for missing.
///
/// The CAPTIF profiler scans from a reference plate over the road to a second plate. On the
/// plates the reading leaves the texture's height band altogether (about 45 mm away from the
/// texture's median in the CAPTIF files, about 20 robust standard deviations, while the texture
/// itself stays within 3) or drops out (the plate region holds runs of ~1000 NaN). The detector:
///
/// 1. texture level and spread from the central half of the record, which holds no plate: the
///    median `m` and `sigma = 1.4826 MAD` (robust to the plates and to spikes);
/// 2. a sample is *off-level* if `|z - m| > 8 sigma`;
/// 3. a *plate* is a maximal run of consecutive samples that are off-level or missing, that
///    spans at least 0.5 % of the record and holds at least 10 off-level samples (so a spike or
///    a plain drop-out gap is never a plate);
/// 4. start plates are those lying in the first quarter of the record, end plates in the last
///    quarter; the texture starts 2 mm after the end of the innermost start plate and ends 2 mm
///    before the start of the innermost end plate (the margin covers the edge ramp).
///
/// On the three CAPTIF station files the plates are found as runs of about 40 mm at both ends
/// (e.g. station 0: start plate 19.1-60.3 mm, end plate from 1872.4 mm), and the cut points lie
/// within 0.1 mm of those of CAPTIF's own processing (62.32 mm and 1870.35 mm for station 0).
pub fn detect_plates(x: &[f64], z: &[f64]) -> PlateCut {
    let none = PlateCut {
        start: None,
        end: None,
    };
    let n = x.len().min(z.len());
    if n < 8 {
        return none;
    }
    let mut mid: Vec<f64> = z[n / 4..3 * n / 4]
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let Some(m) = median_in_place(&mut mid) else {
        return none;
    };
    for v in mid.iter_mut() {
        *v = (*v - m).abs();
    }
    let Some(mad) = median_in_place(&mut mid) else {
        return none;
    };
    let sigma = 1.4826 * mad;
    if sigma <= 0.0 || !sigma.is_finite() {
        return none;
    }
    let limit = PLATE_SIGMAS * sigma;
    let (x_first, x_last) = (x[0], x[n - 1]);
    let record = x_last - x_first;
    let min_span = PLATE_MIN_SPAN_FRACTION * record;
    let zone = PLATE_ZONE * record;
    let mut start: Option<f64> = None;
    let mut end: Option<f64> = None;
    let mut i = 0;
    while i < n {
        let off = |k: usize| z[k].is_finite() && (z[k] - m).abs() > limit;
        if !(z[i].is_nan() || off(i)) {
            i += 1;
            continue;
        }
        let mut j = i;
        let mut offs = 0;
        while j < n && (z[j].is_nan() || off(j)) {
            offs += usize::from(off(j));
            j += 1;
        }
        let (xa, xb) = (x[i], x[j - 1]);
        if offs >= PLATE_MIN_SAMPLES && xb - xa >= min_span {
            let centre = 0.5 * (xa + xb);
            if centre <= x_first + zone {
                start = Some(start.map_or(xb, |s: f64| s.max(xb)));
            } else if centre >= x_last - zone && end.is_none() {
                end = Some(xa);
            }
        }
        i = j;
    }
    PlateCut {
        start: start.map(|s| s + PLATE_BUFFER),
        end: end.map(|e| e - PLATE_BUFFER),
    }
}

/// Fills runs of NaN in `z` by linear interpolation in `x` between the valid neighbours and
/// returns how many were filled. NaN at the two ends are left as they are.
pub fn fill_gaps(x: &[f64], z: &mut [f64]) -> usize {
    let n = z.len().min(x.len());
    let mut filled = 0;
    let mut i = 0;
    while i < n {
        if !z[i].is_nan() {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < n && z[j].is_nan() {
            j += 1;
        }
        if i > 0 && j < n {
            let (xa, za, xb, zb) = (x[i - 1], z[i - 1], x[j], z[j]);
            for k in i..j {
                z[k] = za + (zb - za) * (x[k] - xa) / (xb - xa);
            }
            filled += j - i;
        }
        i = j;
    }
    filled
}

/// Removes the least-squares line `a + b (i - (n-1)/2)` from uniformly sampled `z` and returns
/// `[a, b]` (mean, slope per sample). After it, `sum z = 0` and `sum i z = 0`. Not used by the
/// loader (see the module doc: it leaves a jump between the ends); kept for analyses of a
/// record that is not going to be taken as periodic.
pub fn remove_linear_trend(z: &mut [f64]) -> [f64; 2] {
    let n = z.len();
    if n == 0 {
        return [0.0, 0.0];
    }
    let c = 0.5 * (n as f64 - 1.0);
    let mean = z.iter().sum::<f64>() / n as f64;
    let (mut stz, mut stt) = (0.0, 0.0);
    for (i, &v) in z.iter().enumerate() {
        let t = i as f64 - c;
        stz += t * (v - mean);
        stt += t * t;
    }
    let slope = if stt > 0.0 { stz / stt } else { 0.0 };
    for (i, v) in z.iter_mut().enumerate() {
        *v -= mean + slope * (i as f64 - c);
    }
    [mean, slope]
}

/// Spike filter in the spirit of ISO 13473-1 (which flags height jumps between neighbours
/// steeper than a slope threshold): a sample is a spike when it jumps away from *both*
/// neighbours in the same direction by more than `slope * dx` each; it is replaced by the mean of
/// its neighbours. Returns the number replaced. Flags are found on the input before any
/// replacement. Off by default because real aggregate edges on finely sampled scans are steeper
/// than the standard's threshold of 3 (defined for 0.5 mm sampling).
pub fn remove_spikes(z: &mut [f64], dx: f64, slope: f64) -> usize {
    let n = z.len();
    if n < 3 {
        return 0;
    }
    let t = slope * dx;
    let flags: Vec<usize> = (1..n - 1)
        .filter(|&i| {
            let (d1, d2) = (z[i] - z[i - 1], z[i] - z[i + 1]);
            d1.abs() > t && d2.abs() > t && d1.signum() == d2.signum()
        })
        .collect();
    let mut count = 0;
    for &i in &flags {
        // Neighbours that are themselves flagged keep their original values: isolated spikes only.
        if flags.binary_search(&(i - 1)).is_err() && flags.binary_search(&(i + 1)).is_err() {
            z[i] = 0.5 * (z[i - 1] + z[i + 1]);
            count += 1;
        }
    }
    count
}

/// Linear interpolation of `(x, z)` (ascending `x`, finite `z`) at `x0 + i dx`, `i < n`.
/// Points beyond the data take the end values.
pub fn resample_linear(x: &[f64], z: &[f64], x0: f64, dx: f64, n: usize) -> Vec<f64> {
    let m = x.len().min(z.len());
    let mut out = Vec::with_capacity(n);
    if m == 0 {
        return out;
    }
    let mut k = 0;
    for i in 0..n {
        let xi = x0 + i as f64 * dx;
        while k + 1 < m && x[k + 1] < xi {
            k += 1;
        }
        let v = if xi <= x[0] {
            z[0]
        } else if k + 1 >= m {
            z[m - 1]
        } else {
            let f = (xi - x[k]) / (x[k + 1] - x[k]);
            z[k] + f * (z[k + 1] - z[k])
        };
        out.push(v);
    }
    out
}

/// The samples of `p` with `x_start <= x0 + i dx < x_start + length` as a new profile (no
/// detrending). Errors if fewer than 4 samples fall inside.
pub fn window(p: &Profile, x_start: f64, length: f64) -> Result<Profile, SurfaceError> {
    if !(x_start.is_finite() && length.is_finite() && length > 0.0) {
        return Err(SurfaceError::parameter(
            "window",
            format!("[{x_start}, {length}]"),
            "x_start and length (m) must be finite and length > 0",
        ));
    }
    let n = p.z.len();
    let eps = 1e-9;
    let ia = ((x_start - p.x0) / p.dx - eps).ceil().clamp(0.0, n as f64) as usize;
    let ib = ((x_start + length - p.x0) / p.dx - eps)
        .ceil()
        .clamp(0.0, n as f64) as usize;
    if ib <= ia || ib - ia < MIN_POINTS {
        return Err(SurfaceError::parameter(
            "window",
            format!("[{x_start}, {length}]"),
            format!(
                "holds {} sample(s); the profile spans x = {} m to {} m with step {} m",
                ib.saturating_sub(ia),
                p.x0,
                p.x0 + (n.max(1) - 1) as f64 * p.dx,
                p.dx
            ),
        ));
    }
    Ok(Profile {
        dx: p.dx,
        z: p.z[ia..ib].to_vec(),
        x0: p.x0 + ia as f64 * p.dx,
        dropouts: p.dropouts,
        source: format!("{} [window {x_start} m + {length} m]", p.source),
    })
}

fn check_options(opts: &LoadOptions) -> Result<(), SurfaceError> {
    let f = opts.max_missing_fraction;
    if !(0.0..=1.0).contains(&f) {
        return Err(SurfaceError::parameter(
            "max_missing_fraction",
            f,
            "must lie in [0, 1]",
        ));
    }
    if let Some(g) = opts.max_gap
        && !(g.is_finite() && g >= 0.0)
    {
        return Err(SurfaceError::parameter(
            "max_gap",
            g,
            "must be a finite length >= 0 (m)",
        ));
    }
    if let Some([a, l]) = opts.window
        && !(a.is_finite() && l.is_finite() && l > 0.0)
    {
        return Err(SurfaceError::parameter(
            "window",
            format!("[{a}, {l}]"),
            "x_start and length (m) must be finite and length > 0",
        ));
    }
    if let Some(s) = opts.spike_slope
        && !(s.is_finite() && s > 0.0)
    {
        return Err(SurfaceError::parameter(
            "spike_slope",
            s,
            "must be a finite slope > 0",
        ));
    }
    Ok(())
}

fn mm(v: f64) -> String {
    format!("{:.3} mm", v * 1e3)
}

/// The cleaning chain of the loader (see the module doc).
pub(crate) fn prepare(
    raw: RawData,
    name: &str,
    opts: &LoadOptions,
) -> Result<(Profile, LoadReport), SurfaceError> {
    check_options(opts)?;
    let RawData {
        mut x,
        mut z,
        mut line,
        format,
        units,
        depth,
        ascending,
    } = raw;
    let data_lines = x.len();
    let line_at =
        |line: &[u32], i: usize| line.get(i).or(line.last()).copied().unwrap_or(0) as usize;

    // 1. Sort.
    if !ascending {
        let mut idx: Vec<usize> = (0..x.len()).collect();
        idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        x = idx.iter().map(|&i| x[i]).collect();
        z = idx.iter().map(|&i| z[i]).collect();
        line = idx.iter().map(|&i| line[i]).collect();
        if let Some(i) = (1..x.len()).find(|&i| x[i] == x[i - 1]) {
            return Err(SurfaceError::parse(
                name,
                line[i] as usize,
                format!("duplicate x = {} m (also on line {})", x[i], line[i - 1]),
            ));
        }
    }

    // 2. Plates.
    let plates = match (opts.plates, format) {
        (PlateMode::Keep, _) | (PlateMode::Auto, FileFormat::Columns) => None,
        _ => Some(detect_plates(&x, &z)),
    };
    let n = x.len();
    let (mut a, mut b) = (0usize, n);
    if let Some(pc) = plates {
        if let Some(s) = pc.start {
            a = x.partition_point(|&v| v < s);
        }
        if let Some(e) = pc.end {
            b = x.partition_point(|&v| v <= e);
        }
    }

    // 3. Window.
    if let Some([xs, len]) = opts.window {
        a = a.max(x.partition_point(|&v| v < xs));
        b = b.min(x.partition_point(|&v| v < xs + len));
    }
    let describe_range = |a: usize, b: usize| {
        let plate_note = match plates {
            Some(PlateCut { start, end }) if start.is_some() || end.is_some() => format!(
                " (reference plates cut: texture from {} to {})",
                start.map_or("the start".into(), mm),
                end.map_or("the end".into(), mm)
            ),
            _ => String::new(),
        };
        format!(
            "the kept range holds {} point(s); the file spans x = {} m to {} m{plate_note}",
            b.saturating_sub(a),
            x[0],
            x[n - 1]
        )
    };
    if b <= a || b - a < MIN_POINTS {
        let what = match opts.window {
            Some([xs, len]) => format!("window [{xs}, {len}] m: "),
            None => String::new(),
        };
        return Err(SurfaceError::parse(
            name,
            line_at(&line, a.min(n - 1)),
            format!("{what}{}", describe_range(a, b)),
        ));
    }

    // 4. Missing values at the ends.
    let (a0, b0) = (a, b);
    while a < b && z[a].is_nan() {
        a += 1;
    }
    while b > a && z[b - 1].is_nan() {
        b -= 1;
    }
    let trimmed_missing = (a - a0) + (b0 - b);
    if b - a < MIN_POINTS {
        return Err(SurfaceError::parse(
            name,
            line_at(&line, a0),
            format!(
                "lines {}-{}: the heights are (nearly) all missing: fewer than {MIN_POINTS} \
                 valid points",
                line_at(&line, a0),
                line_at(&line, b0 - 1)
            ),
        ));
    }

    // 5. Refuse mostly-missing windows and over-long gaps.
    let missing = z[a..b].iter().filter(|v| v.is_nan()).count();
    if missing as f64 > opts.max_missing_fraction * (b - a) as f64 {
        return Err(SurfaceError::parse(
            name,
            line_at(&line, a),
            format!(
                "lines {}-{}: {missing} of {} heights ({:.1} %) are missing, more than \
                 max_missing_fraction = {} %",
                line_at(&line, a),
                line_at(&line, b - 1),
                b - a,
                100.0 * missing as f64 / (b - a) as f64,
                100.0 * opts.max_missing_fraction
            ),
        ));
    }
    let record = x[b - 1] - x[a];
    let max_gap = opts.max_gap.unwrap_or_else(|| default_max_gap(record));
    let mut longest_gap: f64 = 0.0;
    let mut i = a;
    while i < b {
        if !z[i].is_nan() {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b && z[j].is_nan() {
            j += 1;
        }
        let span = x[j] - x[i - 1];
        if span > max_gap {
            return Err(SurfaceError::parse(
                name,
                line_at(&line, i),
                format!(
                    "lines {}-{}: {} missing heights in a row, a gap of {} between x = {} m and \
                     {} m, longer than max_gap = {} (the longest gap bridged by linear \
                     interpolation); choose a window without it or raise max_gap (in a scene: \
                     surface.max_gap, m)",
                    line_at(&line, i),
                    line_at(&line, j - 1),
                    j - i,
                    mm(span),
                    x[i - 1],
                    x[j],
                    mm(max_gap)
                ),
            ));
        }
        longest_gap = longest_gap.max(span);
        i = j;
    }
    line.truncate(b);
    line.drain(..a);
    x.truncate(b);
    x.drain(..a);
    z.truncate(b);
    z.drain(..a);

    // 6. Fill drop-outs.
    let dropouts = fill_gaps(&x, &mut z);

    // 7. Uniform grid.
    let m = x.len();
    let dx_mean = (x[m - 1] - x[0]) / (m - 1) as f64;
    let uniform = x
        .iter()
        .enumerate()
        .all(|(i, &xi)| (xi - (x[0] + i as f64 * dx_mean)).abs() <= UNIFORM_TOLERANCE * dx_mean);
    let (dx, mut z) = if uniform {
        (dx_mean, z)
    } else {
        // A hole in the abscissa (rows absent rather than marked missing) is a gap too.
        if let Some(i) = (1..m).find(|&i| x[i] - x[i - 1] > max_gap) {
            return Err(SurfaceError::parse(
                name,
                line_at(&line, i),
                format!(
                    "no data between x = {} m (line {}) and x = {} m: a gap of {}, longer than max_gap = {} (the longest gap bridged by linear interpolation); choose a window without it or raise max_gap (in a scene: \
                     surface.max_gap, m)",
                    x[i - 1],
                    line_at(&line, i - 1),
                    x[i],
                    mm(x[i] - x[i - 1]),
                    mm(max_gap)
                ),
            ));
        }
        let mut steps: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let h = median_in_place(&mut steps).unwrap_or(dx_mean);
        drop(steps);
        let count = ((x[m - 1] - x[0]) / h + 1e-9).floor() + 1.0;
        if count > (4 * m + 16) as f64 {
            return Err(SurfaceError::parse(
                name,
                line_at(&line, 0),
                format!(
                    "the abscissa is too irregular to resample: its median step {h} m would turn {m} points into {count:.0}; resample the data before loading"
                ),
            ));
        }
        let count = count as usize;
        if count < MIN_POINTS {
            return Err(SurfaceError::parse(
                name,
                line_at(&line, 0),
                format!("resampling onto the median step {h} m leaves {count} points"),
            ));
        }
        (h, resample_linear(&x, &z, x[0], h, count))
    };
    let mut x_range = [x[0], x[m - 1]];
    drop(x);
    drop(line);

    // 8. Spikes.
    let spikes = opts.spike_slope.map_or(0, |s| remove_spikes(&mut z, dx, s));

    // 9. Sign.
    let sign = if depth != opts.invert { -1.0 } else { 1.0 };
    if sign < 0.0 {
        z.iter_mut().for_each(|v| *v = -*v);
    }

    // 10. A closing sample that repeats the first.
    let closed = opts.periodic != Periodic::No && is_closed(&z);
    if closed {
        z.pop();
        x_range[1] -= dx;
    }

    // 11. Periodicity and end matching.
    let mismatch = end_mismatch(&z);
    let periodic = match opts.periodic {
        Periodic::Auto => mismatch <= PERIODIC_STEPS,
        Periodic::Yes => true,
        Periodic::No => false,
    };
    let slope = if periodic { 0.0 } else { end_match(&mut z) };

    // 12. Mean.
    let mean = if opts.detrend.unwrap_or(!periodic) {
        let m = z.iter().sum::<f64>() / z.len() as f64;
        z.iter_mut().for_each(|v| *v -= m);
        m
    } else {
        0.0
    };
    let removed_trend = [mean, slope / dx];

    let report = LoadReport {
        format,
        data_lines,
        units,
        depth_column: depth,
        sorted: !ascending,
        plates,
        trimmed_missing,
        dropouts,
        longest_gap,
        spikes,
        resampled: !uniform,
        spacing: dx,
        x_range,
        removed_trend,
        periodic,
        end_mismatch: mismatch,
        closed,
    };
    let profile = Profile {
        dx,
        z,
        x0: x_range[0],
        dropouts,
        source: name.to_string(),
    };
    Ok((profile, report))
}
