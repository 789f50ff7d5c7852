//! Progress lines on stderr for `rfx run`.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use super::SweepEvent;
use crate::solver::Progress;
use crate::solver::problem::RecentPace;

/// The progress line of one FE run: `scale` is the PHYSICS.md number the chain reports (1 =
/// finest), printed as it is (the scene's own numbering).
/// A repetition of the energy-gap refinement says so, with its steps per wavelength;
/// `earliest_end` (s from now, [`earliest_end`]) is printed where known.
pub fn progress_line(
    t: f64,
    velocity: f64,
    scale: usize,
    p: &Progress,
    earliest_end: Option<f64>,
) -> String {
    let repeated = p.repeated_at.map_or(String::new(), |n| {
        format!(", repeated at {n} steps per wavelength (energy gap)")
    });
    let end = earliest_end.map_or(String::new(), |s| {
        format!(" (at this pace its earliest end is {} away)", duration(s))
    });
    format!(
        "rfx: [{t:7.1} s] v = {velocity:.3e} m/s, scale {scale}{repeated}: {} {:.0} %{end}",
        p.phase,
        100.0 * p.fraction
    )
}

/// Seconds from now to a run's earliest end ([`Progress::least_fraction`]: compression, hold
/// and the three sliding periods the periodic test needs) at the pace it has kept since an
/// earlier report, at `(t0, f0)` (s, fraction), to the report `p` at `t`; `None` before any
/// progress, past the earliest end, or for a run shorter than a minute at this pace (not worth
/// a word).
pub fn earliest_end(t0: f64, f0: f64, t: f64, p: &Progress) -> Option<f64> {
    worth_a_word(p, p.to_earliest_end(t0, f0, t))
}

/// A projection `s` (s) to print for report `p`: none for a finished run or within a minute.
fn worth_a_word(p: &Progress, s: Option<f64>) -> Option<f64> {
    s.filter(|s| !p.finished && *s >= 60.0)
}

/// `s` seconds as minutes or hours.
fn duration(s: f64) -> String {
    if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// Seconds over which a progress line's pace is taken (between one and two of them).
const PACE_WINDOW: f64 = 60.0;

/// Prints a line per finished point, and at most one progress line per second.
pub struct StderrProgress {
    quiet: bool,
    start: Instant,
    last: Mutex<(f64, usize, usize)>,
    /// Per run: its pace over the last [`PACE_WINDOW`] to twice that, for the projection of
    /// [`earliest_end`].
    first: Mutex<HashMap<u64, RecentPace>>,
}

impl StderrProgress {
    pub fn new(quiet: bool) -> Self {
        StderrProgress {
            quiet,
            start: Instant::now(),
            last: Mutex::new((-1.0, 0, 0)),
            first: Mutex::new(HashMap::new()),
        }
    }

    pub fn event(&self, e: &SweepEvent) {
        if self.quiet {
            return;
        }
        let t = self.start.elapsed().as_secs_f64();
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        match e {
            SweepEvent::Started { points } => {
                last.2 = *points;
                let _ = writeln!(std::io::stderr(), "rfx: {points} velocity point(s)");
            }
            SweepEvent::Progress {
                velocity,
                scale,
                progress,
                ..
            } => {
                let end = self.first.lock().ok().and_then(|mut first| {
                    if progress.finished {
                        first.remove(&progress.run);
                        return None;
                    }
                    let pace = first
                        .entry(progress.run)
                        .or_insert_with(|| RecentPace::new(PACE_WINDOW, t, progress));
                    worth_a_word(progress, pace.observe(t, progress))
                });
                if t - last.0 >= 1.0 {
                    last.0 = t;
                    let _ = writeln!(
                        std::io::stderr(),
                        "{}",
                        progress_line(t, *velocity, *scale, progress, end)
                    );
                }
            }
            SweepEvent::PointDone(r) => {
                last.1 += 1;
                let status = match r.diagnostics.status {
                    crate::results::Status::Ok => String::new(),
                    s => format!(", {}: {}", s.as_str(), r.diagnostics.warnings.join(" | ")),
                };
                let _ = writeln!(
                    std::io::stderr(),
                    "rfx: [{t:7.1} s] point {}/{} v = {:.3e} m/s: mu_hys = {:.4}, mu_adh = {:.4}, mu_total = {:.4}, A/A0 = {:.4} ({:.1} s){status}",
                    last.1,
                    last.2,
                    r.velocity,
                    r.mu_hys,
                    r.mu_adh,
                    r.mu_total,
                    r.contact_area_ratio,
                    r.wall_seconds
                );
            }
        }
    }

    pub fn done(&self, out: &Path) {
        if !self.quiet {
            let _ = writeln!(
                std::io::stderr(),
                "rfx: done in {:.1} s, results in {}",
                self.start.elapsed().as_secs_f64(),
                out.display()
            );
        }
    }
}
