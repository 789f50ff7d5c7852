//! What `rfx surface` prints, and the PSD file it writes.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use super::split::{bands, default_shortest_wavelength, split_scales};
use super::stats::{SurfaceStats, rq, surface_stats};
use super::{Profile, Psd, SurfaceError};

/// One scale of the split.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaleInfo {
    /// 0 = macro (coarsest), last = micro.
    pub index: usize,
    /// Upper wavelength bound (m, exclusive); the period `L` for the macro scale.
    pub longest_wavelength: f64,
    /// Lower wavelength bound (m, inclusive).
    pub shortest_wavelength: f64,
    /// Rms height of the scale (m).
    pub rq: f64,
}

/// The `rfx surface` JSON: the statistics of the whole profile, the shortest kept wavelength and
/// one entry per scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceReport {
    #[serde(flatten)]
    pub stats: SurfaceStats,
    /// `lambda_min` used for the scales (m).
    pub shortest_wavelength: f64,
    /// Scales, coarsest first.
    pub scales: Vec<ScaleInfo>,
}

/// Statistics and per-scale `Rq` for the cut-offs (m, largest first). `shortest = None` uses the
/// default `lambda_min` ([`default_shortest_wavelength`], 6 dx), as a scene does; the statistics
/// of the whole profile are not low-passed.
pub fn surface_report(
    p: &Profile,
    cutoffs: &[f64],
    shortest: Option<f64>,
) -> Result<SurfaceReport, SurfaceError> {
    let lmin = shortest.unwrap_or_else(|| default_shortest_wavelength(p.dx));
    let scales = split_scales(p, cutoffs, Some(lmin))?;
    let infos = bands(cutoffs, lmin)
        .into_iter()
        .zip(&scales)
        .enumerate()
        .map(|(index, ((short, long), s))| ScaleInfo {
            index,
            longest_wavelength: long.unwrap_or(p.len()),
            shortest_wavelength: short,
            rq: rq(&s.z),
        })
        .collect();
    Ok(SurfaceReport {
        stats: surface_stats(p),
        shortest_wavelength: lmin,
        scales: infos,
    })
}

/// Writes the PSD as CSV (`q_rad_per_m,wavelength_m,c1_m3`, one row per wavenumber) atomically:
/// into a temporary file in the target's folder, renamed over the target when complete.
pub fn write_psd_csv(psd: &Psd, path: &Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    // A temporary file is private (0600); the result is an ordinary output file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        writeln!(w, "q_rad_per_m,wavelength_m,c1_m3")?;
        for (&q, &c) in psd.q.iter().zip(&psd.c1) {
            writeln!(w, "{q:e},{:e},{c:e}", 2.0 * std::f64::consts::PI / q)?;
        }
        w.flush()?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
