//! Progress lines on stderr for `rfx run`.

use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use super::SweepEvent;
use crate::solver::Progress;

/// The progress line of one FE run: `scale` is the PHYSICS.md number the chain reports (1 =
/// finest), printed as it is (the scene's own numbering).
/// A repetition of the energy-gap refinement says so, with its steps per wavelength.
pub fn progress_line(t: f64, velocity: f64, scale: usize, p: &Progress) -> String {
    let repeated = p.repeated_at.map_or(String::new(), |n| {
        format!(", repeated at {n} steps per wavelength (energy gap)")
    });
    format!(
        "rfx: [{t:7.1} s] v = {velocity:.3e} m/s, scale {scale}{repeated}: {} {:.0} %",
        p.phase,
        100.0 * p.fraction
    )
}

/// Prints a line per finished point, and at most one progress line per second.
pub struct StderrProgress {
    quiet: bool,
    start: Instant,
    last: Mutex<(f64, usize, usize)>,
}

impl StderrProgress {
    pub fn new(quiet: bool) -> Self {
        StderrProgress {
            quiet,
            start: Instant::now(),
            last: Mutex::new((-1.0, 0, 0)),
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
                if t - last.0 >= 1.0 {
                    last.0 = t;
                    let _ = writeln!(
                        std::io::stderr(),
                        "{}",
                        progress_line(t, *velocity, *scale, progress)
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
