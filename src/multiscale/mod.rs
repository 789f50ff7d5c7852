//! The scale chain (PHYSICS.md section 5): each scale's periodic FE window, solved from the
//! micro scale up, and the per-scale results.
//!
//! # Windows
//!
//! The scene's cut-offs `lambda_1 > ... > lambda_m` and shortest wavelength `lambda_min` give the
//! bands `[short, long)` of [`crate::surface::split::bands`], coarsest first.
//! * The coarsest scale's window is the scene window (the loaded profile), band `[lambda_1, inf)`.
//! * A finer scale's window is a periodic [`surface::band_window`] of
//!   [`WAVELENGTHS_PER_FINE_WINDOW`] times its longest wavelength (capped at the profile length),
//!   starting at the scene window's start, band `[short, long)`.
//! * Sums of sinusoids: each scale holds the analytic terms inside its band and its window is the
//!   band's longest term (the terms divide it a whole number of times).
//! * Continued scales (`[scales] extend_to`): after the measured ones, generated windows of the
//!   PSD continued below the shortest measured wavelength ([`window`], "Continued scales").
//!   [`Chain::realisation`] builds the chain of another phase seed.
//!
//! # One velocity point
//!
//! 1. Top-down: the local pressures each scale visits. Scale `k` (coarsest first, at nominal
//!    pressure `p0`; a finer one at the ends of the range found above it) is compressed as an
//!    elastic block with the modulus `|G*(2 pi v / short_k)|` it has at the band's shortest
//!    wavelength (a cheap ramp without sliding; the sliding block is about this stiff where the
//!    pressure peaks form); the 2 % and 100 % quantiles of its local pressures, widened by
//!    [`PRESSURE_RANGE_MARGIN`] on both sides, are the range the next finer scale's table covers,
//!    but, where the coarser scale is in partial contact, never below its own nominal pressure:
//!    the contact's mean pressure is `p0 / (A/A0) > p0`, lower pressures occur only at the patch
//!    edges, where the law's extrapolation (constant `mu`, `a` on the first interval's power
//!    law: the low-pressure limit of rough contact) stands in, and a finer window at a pressure far below `p0` touches at a few nodes only,
//!    the hardest and least useful case for the solver.
//! 2. Bottom-up: the finest scale runs (frictionless) at table pressures over its range; the
//!    table `mu(p)`, `a(p)` becomes the local law ([`LocalLaw`]) of the next coarser scale, whose
//!    table points then run with it (frictional), and so on.
//!    The table is adaptive: a few log-spaced points (about one per factor 3 in `p`, 3 to 5),
//!    then every interval is checked: one run at its log-midpoint, whose relative difference
//!    from the log-log interpolation of the points around it (in `mu` or `a`) is the interval's
//!    checked error. An interval whose check fails `numerics.table_tolerance` is split at that
//!    point and its halves are checked in the next round, the worst first, until every check
//!    meets the tolerance or the table's run budget [`MAX_TABLE_POINTS`] is spent (on a rough
//!    window solved by time stepping the runs' values may scatter by several per cent between
//!    neighbouring pressures, as the contact configuration changes, and the budget ends the
//!    chase). Each interval of the final table stands with the check at its own or its
//!    parent's midpoint (an upper bound for a smooth curve); the largest is the table's error
//!    (`table_check_error`, and the point's `diagnostics.table_error`, with a warning where it
//!    is above the tolerance). The points of a round run in parallel (rayon). A time-stepped
//!    table runs under `numerics.table_time_budget`: past it the scale is solved by the
//!    small-strain steady solver instead, with a warning (`table::Watch`, `Chain::build_table`).
//! 3. The coarsest scale runs at `p0` with the law: its `mu_hys = int F_x dt / int F_z dt`
//!    holds the hysteresis of all scales, its `mu_energy` the bulk plus frictional
//!    dissipation, and its fine contact area `(1/L) int a(p(x)) dx` is `A/A0` at the finest
//!    resolution (the product through the scales).
//!
//! A single-scale scene is one frictionless run, as before.
//!
//! # Numerics of rough windows
//!
//! For windows cut from a measured or generated profile (not sinusoids) solved by time stepping
//! (finite strain, or `numerics.small_strain_solver = "full"`), keys the scene leaves unset
//! take [`ROUGH_ELEMENTS_PER_WAVELENGTH`], [`ROUGH_STEPS_PER_WAVELENGTH`] and
//! [`ROUGH_NEWTON_TOLERANCE`] instead of the sinusoid-grade `standard` defaults (see their docs
//! for the accuracy check). Windows solved for their steady state (`solver::steady`, the
//! small-strain default) keep the quality preset: they have no time step, and 64 elements per
//! shortest wavelength cost them a few milliseconds.

mod budget;
mod table;
mod window;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::Serialize;

use crate::material::Material;
use crate::results::WholeBand;
use crate::scene::{Coupling, Scene};
use crate::solver::{self, LocalLaw, MicroProblem, Progress, Sample, SolverError};

use table::Table;
pub use table::{MAX_TABLE_POINTS, TablePoint};
pub use window::{
    MAX_WAVELENGTHS_PER_WINDOW, ROUGH_ELEMENTS_PER_WAVELENGTH, ROUGH_NEWTON_TOLERANCE,
    ROUGH_STEPS_PER_WAVELENGTH, ScaleWindow, WAVELENGTHS_PER_FINE_WINDOW, rough_numerics,
};

/// Factor by which the estimated pressure range is widened at both ends.
pub const PRESSURE_RANGE_MARGIN: f64 = 1.25;

/// Lowest table pressure relative to the highest (below it `mu` is constant and `a` linear).
pub const MIN_PRESSURE_RATIO: f64 = 1e-3;

/// Per-scale values of one velocity point.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleResult {
    /// 1 = micro (finest); the coarsest has the highest number (PHYSICS.md numbering).
    pub scale: usize,
    /// Longest wavelength of the scale's band (m); the FE window for the coarsest.
    pub longest_wavelength: f64,
    /// Shortest wavelength of the scale's band (m).
    pub shortest_wavelength: f64,
    /// FE window length (m).
    pub window_length: f64,
    /// A continued band (random phases of the fitted PSD below the measured range).
    pub continued: bool,
    /// The rubber model the scale was solved with: the window's, or `small_strain` where a
    /// finer scale's time-stepped table ran past `numerics.table_time_budget` (the point's
    /// warning says so).
    pub model: solver::Model,
    /// Nominal pressure the values below are for (Pa): `p0` on the coarsest scale; on a finer
    /// one the mean contact pressure of the next coarser scale, `p_(k+1) / (A/A0)_(k+1)`.
    pub pressure: f64,
    /// Friction of this scale, including the hysteresis of all finer scales.
    pub mu_hys: f64,
    pub mu_energy: f64,
    /// A/A0 of this scale alone.
    pub contact_area_ratio: f64,
    /// A/A0 of this scale and all finer ones (on the coarsest: the scene's `A/A0`).
    pub fine_contact_area_ratio: f64,
    /// Table points (finer scales; empty on the coarsest).
    pub table: Vec<TablePoint>,
    /// Largest relative log-log interpolation error seen at a refinement midpoint (0 when no
    /// midpoint was needed).
    pub table_check_error: f64,
    /// Local pressures this scale's own run(s) visited: `[2 %, max]` quantiles (Pa).
    pub visited_pressures: [f64; 2],
    /// Summed over all runs of the scale.
    pub newton_iterations: usize,
    pub cutbacks: usize,
    /// FE runs of the scale (table points; 1 on the coarsest).
    pub runs: usize,
    /// A finer scale's fields for the views (deformed block, dissipation, contact pressure):
    /// those of the table point nearest (in log pressure) to the scale's representative
    /// pressure [`ScaleResult::pressure`]. `None` on the coarsest scale, whose fields are
    /// [`PointResult::fields`]. A steady run's fields are not drawn yet: its
    /// `pending_fields` hold what [`solver::MicroResult::with_fields`] draws them from.
    #[serde(skip)]
    pub fields: Option<Arc<solver::MicroResult>>,
}

/// One velocity point through the whole chain.
#[derive(Debug, Clone)]
pub struct PointResult {
    pub mu_hys: f64,
    pub mu_energy: f64,
    /// A/A0 at the finest resolution (product through the scales).
    pub contact_area_ratio: f64,
    /// Coarsest first.
    pub scales: Vec<ScaleResult>,
    pub timeseries: Vec<Sample>,
    pub pressure_field: Vec<(f64, f64)>,
    /// The coarsest scale's full result (fields for the views, not drawn yet where steady: see
    /// [`ScaleResult::fields`]).
    pub fields: Option<Box<solver::MicroResult>>,
    /// The whole band's result on the coarsest window, where it was solved (fields for the
    /// views; its `mu_hys` and `A/A0` are `diagnostics.whole_band`).
    pub whole_band_fields: Option<Box<solver::MicroResult>>,
    /// The error budget of the point: every run's own parts and the chain's (table error,
    /// coupling error against the whole band).
    pub diagnostics: crate::results::Diagnostics,
}

#[derive(Debug, thiserror::Error)]
pub enum ChainError {
    #[error("{0}")]
    Solver(String),
    #[error("cancelled")]
    Cancelled,
}

impl From<SolverError> for ChainError {
    fn from(e: SolverError) -> Self {
        match e {
            SolverError::Cancelled => ChainError::Cancelled,
            other => ChainError::Solver(other.to_string()),
        }
    }
}

/// The prepared chain of a scene: windows per scale, coarsest first.
#[derive(Debug, Clone)]
pub struct Chain<'a> {
    scene: &'a Scene,
    pub windows: Vec<ScaleWindow>,
    /// The whole band of a multi-scale scene on the coarsest window (solved beside the chain
    /// for the coupling error, or as the result with `scales.coupling = "whole_band"`).
    pub whole_band: Option<ScaleWindow>,
    /// Why a multi-scale scene has no whole-band window (the warning of its results).
    pub whole_band_note: Option<String>,
}

impl<'a> Chain<'a> {
    /// PHYSICS.md number of the window at `index` (coarsest first): 1 = finest.
    fn number(&self, index: usize) -> usize {
        self.windows.len() - index
    }

    fn problem(
        &self,
        index: usize,
        pressure: f64,
        velocity: f64,
        law: Option<Arc<LocalLaw>>,
    ) -> MicroProblem {
        self.window_problem(&self.windows[index], pressure, velocity, law)
    }

    /// The micro problem of window `w` at nominal `pressure` and `velocity`.
    fn window_problem(
        &self,
        w: &ScaleWindow,
        pressure: f64,
        velocity: f64,
        law: Option<Arc<LocalLaw>>,
    ) -> MicroProblem {
        // the drawn fields are drawn by whoever shows them (the explorer's views), not here:
        // a run from the command line draws none
        let mut numerics = w.numerics.clone();
        numerics.defer_fields = true;
        MicroProblem {
            profile: w.profile.clone(),
            material: self.scene.material.clone(),
            temperature: self.scene.conditions.temperature,
            pressure,
            velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics,
            local_law: law,
        }
    }

    /// The local pressures `[lo, hi]` (Pa) window `index` visits at nominal pressure `pressure`:
    /// the 2 % and 100 % quantiles of an elastic compression with `|G*(2 pi v / short)|`.
    fn pressure_estimate(
        &self,
        index: usize,
        pressure: f64,
        velocity: f64,
        cancel: &AtomicBool,
    ) -> Result<([f64; 2], f64), ChainError> {
        let w = &self.windows[index];
        let t = self.scene.conditions.temperature;
        let m = &self.scene.material;
        let omega = 2.0 * std::f64::consts::PI * velocity / w.shortest_wavelength;
        let g = m.complex_shear_modulus(omega, t).norm();
        let mut problem = self.problem(index, pressure, velocity, None);
        problem.numerics.skip_fields = true;
        problem.material = Material {
            name: format!("{} (elastic at {omega:.3e} rad/s)", m.name),
            shear_modulus: g,
            bulk_modulus: m.bulk_modulus,
            branches: Vec::new(),
            wlf: m.wlf,
            adhesion: None,
        };
        let r = solver::solve(&problem, &mut |_| {}, cancel)
            .map_err(|e| context(e, self.number(index), pressure))?;
        let q = r.local_pressure_quantiles;
        Ok(([q[1], q[4]], r.contact_area_ratio))
    }

    /// Solve one velocity through all scales. `on_progress(scale, progress)` (PHYSICS.md scale
    /// number, 1 = finest) is called from whichever thread runs an FE point; table points run
    /// in parallel. A multi-scale scene's whole band is solved beside the chain where it can be
    /// ([`Chain::whole_band`]): `diagnostics.whole_band` and `coupling_error`; with
    /// `scales.coupling = "whole_band"` it is the result.
    pub fn solve_velocity_sync(
        &self,
        velocity: f64,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<PointResult, ChainError> {
        let Some(wb) = &self.whole_band else {
            let mut r = self.solve_chain(velocity, on_progress, cancel)?;
            if let Some(why) = &self.whole_band_note {
                r.diagnostics.warn(why.clone());
            }
            return Ok(r);
        };
        let p0 = self.scene.conditions.pressure;
        let (chain, whole) = rayon::join(
            || traced("chain", || self.solve_chain(velocity, on_progress, cancel)),
            || {
                traced("whole band", || {
                    let problem = self.window_problem(wb, p0, velocity, None);
                    solver::solve(&problem, &mut |_| {}, cancel)
                })
            },
        );
        let mut r = chain?;
        match whole {
            Ok(w) => {
                let band = WholeBand {
                    mu_hys: w.mu_hys,
                    contact_area_ratio: w.contact_area_ratio,
                };
                let chain_mu = r.mu_hys;
                r.diagnostics.whole_band = Some(band);
                r.diagnostics.coupling_error = Some(chain_mu / w.mu_hys - 1.0);
                // the whole band's own error budget (resolution, contact, energy)
                let mut own = w.diagnostics.clone();
                own.coupling_error = None;
                own.whole_band = None;
                if self.scene.scales.coupling == Coupling::WholeBand {
                    r.mu_hys = w.mu_hys;
                    r.mu_energy = w.mu_energy;
                    r.contact_area_ratio = w.contact_area_ratio;
                    r.timeseries = w.timeseries.clone();
                    r.pressure_field = w.pressure.clone();
                    r.diagnostics.merge(&own);
                } else {
                    for warning in own.warnings {
                        r.diagnostics.warn(format!("whole band: {warning}"));
                    }
                }
                r.whole_band_fields = Some(Box::new(w));
            }
            Err(SolverError::Cancelled) => return Err(ChainError::Cancelled),
            Err(e) if self.scene.scales.coupling == Coupling::WholeBand => {
                return Err(ChainError::Solver(format!("the whole band: {e}")));
            }
            Err(e) => r.diagnostics.warn(format!(
                "the whole band was not solved ({e}): coupling_error not computed"
            )),
        }
        Ok(r)
    }

    /// One velocity through the scale chain alone (see [`Chain::solve_velocity_sync`]).
    fn solve_chain(
        &self,
        velocity: f64,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<PointResult, ChainError> {
        let p0 = self.scene.conditions.pressure;
        let n = self.windows.len();
        // 1. top-down: pressure ranges of the finer scales
        let mut ranges: Vec<Option<[f64; 2]>> = vec![None; n];
        let mut nominal = vec![p0];
        for index in 0..n - 1 {
            let est: Vec<([f64; 2], f64)> = nominal
                .par_iter()
                .map(|&p| self.pressure_estimate(index, p, velocity, cancel))
                .collect::<Result<_, _>>()?;
            // in full contact every pressure of the coarser scale is a contact pressure (none
            // is an edge value): the table covers them all, below `p0` too
            let full = est.iter().all(|e| e.1 > 0.999);
            let est: Vec<[f64; 2]> = est.into_iter().map(|e| e.0).collect();
            let hi = est.iter().map(|e| e[1]).fold(0.0, f64::max) * PRESSURE_RANGE_MARGIN;
            if !(hi > 0.0 && hi.is_finite()) {
                return Err(ChainError::Solver(format!(
                    "scale {}: no contact in the pressure estimate",
                    self.number(index)
                )));
            }
            let nominal_lo = if full {
                0.0
            } else {
                nominal.iter().copied().fold(f64::INFINITY, f64::min)
            };
            let lo = (est.iter().map(|e| e[0]).fold(f64::INFINITY, f64::min)
                / PRESSURE_RANGE_MARGIN)
                .max(hi * MIN_PRESSURE_RATIO)
                .max(nominal_lo)
                .min(hi / PRESSURE_RANGE_MARGIN);
            ranges[index + 1] = Some([lo, hi]);
            nominal = vec![lo, hi];
        }
        // 2. bottom-up tables
        let mut law: Option<Arc<LocalLaw>> = None;
        // the same tables of the runs' check levels (the chain's error estimate)
        let mut check_law: Option<Arc<LocalLaw>> = None;
        let mut tables: Vec<Option<Table>> = vec![None; n];
        for index in (1..n).rev() {
            let range = ranges[index].unwrap_or([p0, p0]);
            let tolerance = self.scene.numerics.table_tolerance();
            let table = self.build_table(
                index,
                velocity,
                range,
                law.clone(),
                check_law.clone(),
                tolerance,
                on_progress,
                cancel,
            )?;
            law = Some(Arc::new(table.law(self.number(index))?));
            check_law = table.check_law().map(Arc::new);
            tables[index] = Some(table);
        }
        // 3. the coarsest scale
        let number = self.number(0);
        let mut problem = self.problem(0, p0, velocity, law);
        problem.numerics.check_law = check_law;
        let r = solver::solve(&problem, &mut |p: &Progress| on_progress(number, p), cancel)
            .map_err(|e| context(e, number, p0))?;
        let q = r.local_pressure_quantiles;
        let total_area = r.fine_contact_area_ratio.unwrap_or(r.contact_area_ratio);
        let w = &self.windows[0];
        let mut scales = vec![ScaleResult {
            scale: number,
            longest_wavelength: w.longest_wavelength,
            shortest_wavelength: w.shortest_wavelength,
            window_length: w.profile.len(),
            continued: w.continued,
            model: w.numerics.model,
            pressure: p0,
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: r.contact_area_ratio,
            fine_contact_area_ratio: total_area,
            table: Vec::new(),
            table_check_error: 0.0,
            visited_pressures: [q[1], q[4]],
            newton_iterations: r.stats.newton_iterations,
            cutbacks: r.stats.cutbacks,
            runs: 1,
            fields: None,
        }];
        // representative pressures of the finer scales: the coarser one's mean contact pressure
        let mut p_rep = p0 / r.contact_area_ratio.max(1e-12);
        for (index, table) in tables.iter().enumerate().skip(1) {
            let Some(t) = table else { continue };
            let w = &self.windows[index];
            let s = t.result(self.number(index), w, p_rep);
            p_rep = s.pressure / s.contact_area_ratio.max(1e-12);
            scales.push(s);
        }
        Ok(PointResult {
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: total_area,
            scales,
            timeseries: r.timeseries.clone(),
            pressure_field: r.pressure.clone(),
            diagnostics: self.point_diagnostics(velocity, &r, &tables),
            fields: Some(Box::new(r)),
            whole_band_fields: None,
        })
    }

    /// [`Chain::solve_velocity_sync`] for a caller whose progress callback is not `Sync`: the
    /// chain runs on a helper thread and the progress messages are forwarded to `on_progress`
    /// on the calling thread as they arrive. (Called from inside a rayon task, prefer the sync
    /// form: this one parks the calling thread while the chain runs.)
    pub fn solve_velocity(
        &self,
        velocity: f64,
        on_progress: &mut dyn FnMut(usize, &Progress),
        cancel: &AtomicBool,
    ) -> Result<PointResult, ChainError> {
        if self.windows.len() == 1 {
            let number = self.number(0);
            return self.solve_single(velocity, &mut |p| on_progress(number, p), cancel);
        }
        let (tx, rx) = crossbeam_channel::unbounded::<(usize, Progress)>();
        std::thread::scope(|s| {
            let worker = s.spawn(move || {
                let send = |k: usize, p: &Progress| {
                    // the receiver lives until the worker ends: a send cannot fail
                    let _ = tx.send((k, p.clone()));
                };
                self.solve_velocity_sync(velocity, &send, cancel)
            });
            for (k, p) in rx.iter() {
                on_progress(k, &p);
            }
            worker
                .join()
                .unwrap_or_else(|_| Err(ChainError::Solver("the chain's thread panicked".into())))
        })
    }

    /// A single-scale chain: one frictionless run.
    fn solve_single(
        &self,
        velocity: f64,
        on_progress: &mut dyn FnMut(&Progress),
        cancel: &AtomicBool,
    ) -> Result<PointResult, ChainError> {
        let p0 = self.scene.conditions.pressure;
        let problem = self.problem(0, p0, velocity, None);
        let r = solver::solve(&problem, on_progress, cancel)?;
        let w = &self.windows[0];
        let q = r.local_pressure_quantiles;
        let scale = ScaleResult {
            scale: 1,
            longest_wavelength: w.longest_wavelength,
            shortest_wavelength: w.shortest_wavelength,
            window_length: w.profile.len(),
            continued: w.continued,
            model: w.numerics.model,
            pressure: p0,
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: r.contact_area_ratio,
            fine_contact_area_ratio: r.contact_area_ratio,
            table: Vec::new(),
            table_check_error: 0.0,
            visited_pressures: [q[1], q[4]],
            newton_iterations: r.stats.newton_iterations,
            cutbacks: r.stats.cutbacks,
            runs: 1,
            fields: None,
        };
        Ok(PointResult {
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: r.contact_area_ratio,
            scales: vec![scale],
            timeseries: r.timeseries.clone(),
            pressure_field: r.pressure.clone(),
            diagnostics: self.point_diagnostics(velocity, &r, &[None]),
            fields: Some(Box::new(r)),
            whole_band_fields: None,
        })
    }
}

/// `f()`, its wall time printed as `what: ... s` with `RFX_TRACE` set.
fn traced<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = std::time::Instant::now();
    let r = f();
    if std::env::var_os("RFX_TRACE").is_some() {
        eprintln!("{what}: {:.3} s", start.elapsed().as_secs_f64());
    }
    r
}

/// A solver error with the scale and the nominal pressure of the run.
fn context(e: SolverError, scale: usize, pressure: f64) -> ChainError {
    match e {
        SolverError::Cancelled => ChainError::Cancelled,
        other => ChainError::Solver(format!("scale {scale} at p = {pressure:.4e} Pa: {other}")),
    }
}
