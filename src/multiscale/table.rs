//! A finer scale's table `mu(p)`, `a(p)`: its points (one FE run each, in parallel), the
//! adaptive refinement by the log-log interpolation error, and the table as the coarser scale's
//! local friction law (see the module doc of [`super`], "One velocity point", step 2).

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::solver::{self, LocalLaw, MicroResult, Phase, Progress};

use super::{Chain, ChainError, ScaleResult, ScaleWindow, context};

/// Most FE runs (points) of one table: the run budget of its refinement. The initial points
/// (3 to 5) and one check per initial interval take at most 9; the rest go to the intervals
/// whose check failed, the worst first.
pub const MAX_TABLE_POINTS: usize = 17;

/// One point of a finer scale's table `mu(p)`, `a(p)`.
#[derive(Debug, Clone, Serialize)]
pub struct TablePoint {
    /// Local (nominal) pressure of the run (Pa).
    pub pressure: f64,
    /// Friction of this scale and all finer ones.
    pub mu_hys: f64,
    pub mu_energy: f64,
    /// A/A0 of this scale alone.
    pub contact_area_ratio: f64,
    /// A/A0 of this scale and all finer ones (what the coarser scale's law uses).
    pub fine_contact_area_ratio: f64,
    /// Local pressure quantiles of the run ([`solver::LOCAL_PRESSURE_FRACTIONS`]).
    pub local_pressure_quantiles: [f64; 5],
    /// Mean separation (m) of the deformed face from the road, the mean of the run's nodal
    /// gaps [`solver::MicroResult::gap`]: `-d u_mean / dp` is the normal compliance of this
    /// scale's contact layer (the effective-modulus coupling of
    /// `examples/coupling_corrected.rs`). Not written to the result files.
    #[serde(skip)]
    pub mean_gap: f64,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub wall_seconds: f64,
    /// The run's own error budget (merged into the velocity point's, see
    /// `multiscale::budget`).
    #[serde(skip)]
    pub diagnostics: crate::results::Diagnostics,
    /// The run's check level (`solver::Stats::check`): the table at the check resolution
    /// ([`Table::check_law`]).
    #[serde(skip)]
    pub check: Option<solver::CheckLevel>,
    /// The run's full result (fields for the views); only the table point nearest the scale's
    /// representative pressure keeps it in the velocity's result (see [`ScaleResult::fields`]).
    #[serde(skip)]
    pub fields: Option<Arc<solver::MicroResult>>,
}

impl TablePoint {
    fn with_fields(mut self, r: solver::MicroResult) -> TablePoint {
        self.fields = Some(Arc::new(r));
        self
    }
}

impl Chain<'_> {
    /// One table point: window `w` (of scale `index`) at nominal pressure `p`, with the finer
    /// scales' `law`
    /// and their check-level `check_law`.
    #[allow(clippy::too_many_arguments)]
    fn table_point(
        &self,
        index: usize,
        w: &ScaleWindow,
        p: f64,
        velocity: f64,
        law: &Option<Arc<LocalLaw>>,
        check_law: &Option<Arc<LocalLaw>>,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<TablePoint, ChainError> {
        let number = self.number(index);
        let mut problem = self.window_problem(w, p, velocity, law.clone());
        problem.numerics.check_law = check_law.clone();
        let r: MicroResult = solver::solve(
            &problem,
            &mut |pr: &Progress| on_progress(number, pr),
            cancel,
        )
        .map_err(|e| context(e, number, p))?;
        Ok(TablePoint {
            fields: None,
            pressure: p,
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: r.contact_area_ratio,
            fine_contact_area_ratio: r.fine_contact_area_ratio.unwrap_or(r.contact_area_ratio),
            local_pressure_quantiles: r.local_pressure_quantiles,
            mean_gap: r.gap.iter().sum::<f64>() / r.gap.len().max(1) as f64,
            newton_iterations: r.stats.newton_iterations,
            cutbacks: r.stats.cutbacks,
            wall_seconds: r.stats.wall_seconds,
            diagnostics: r.diagnostics.clone(),
            check: r.stats.check,
        }
        .with_fields(r))
    }

    /// The adaptive table of window `index` over the local pressures `range`, refined until
    /// its checked interpolation error meets `tolerance` or [`MAX_TABLE_POINTS`] are spent
    /// (see the module doc). A time-stepped table runs under `numerics.table_time_budget`
    /// ([`Watch`]); past it the table is solved by the small-strain steady solver instead
    /// ([`ScaleWindow::small_strain`]) and says so ([`Table::fallback`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn build_table(
        &self,
        index: usize,
        velocity: f64,
        range: [f64; 2],
        law: Option<Arc<LocalLaw>>,
        check_law: Option<Arc<LocalLaw>>,
        tolerance: f64,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Table, ChainError> {
        let w = &self.windows[index];
        let table = |w: &ScaleWindow,
                     on_progress: &(dyn Fn(usize, &Progress) + Sync),
                     cancel: &AtomicBool| {
            self.refine_table(
                index,
                w,
                velocity,
                range,
                &law,
                &check_law,
                tolerance,
                on_progress,
                cancel,
            )
        };
        if solver::steady::solves(&w.numerics) {
            return table(w, on_progress, cancel);
        }
        let budget = self.scene.numerics.table_time_budget();
        let number = self.number(index);
        // what the scale was to be solved with (time-stepped: finite strain, or the full
        // small-strain system)
        let model = if w.numerics.model == solver::Model::FiniteStrain {
            "finite strain"
        } else {
            "the time-stepped full system"
        };
        let fallback = |reason: &str| -> Result<Table, ChainError> {
            let mut t = table(&w.small_strain(self.scene), on_progress, cancel)?;
            t.fallback = Some(format!(
                "scale {number}: solved with the small-strain model (its steady solver) instead \
                 of {model}{reason}"
            ));
            Ok(t)
        };
        if budget == 0.0 {
            return fallback(" (numerics.table_time_budget = 0)");
        }
        let watch = Watch::new(budget, cancel);
        let watched = |k: usize, p: &Progress| {
            watch.observe(p);
            on_progress(k, p);
        };
        // the deadline holds between reports too: a run's single step can take minutes (a
        // fine window of 1400 columns: 70 s a compression step), and Newton checks `stop` at
        // every iteration
        let done = AtomicBool::new(false);
        let result = std::thread::scope(|scope| {
            scope.spawn(|| {
                while !done.load(Ordering::Relaxed) && !watch.stop.load(Ordering::Relaxed) {
                    std::thread::sleep(std::time::Duration::from_millis(100));
                    watch.tick();
                }
            });
            // set on the way out, a panic's too (the scope joins the timer before it goes on)
            let _done = crate::solver::problem::SetOnDrop(&done);
            table(w, &watched, &watch.stop)
        });
        match result {
            Err(ChainError::Cancelled) if !cancel.load(Ordering::Relaxed) => {
                let Some(reason) = watch.reason() else {
                    return Err(ChainError::Cancelled);
                };
                fallback(&format!(
                    ", because its time-stepped table would exceed numerics.table_time_budget = \
                     {budget} s: {reason}; raise the budget to run it with {model}"
                ))
            }
            r => r,
        }
    }

    /// [`Chain::build_table`] on window `w`, its runs stopped by `cancel`.
    #[allow(clippy::too_many_arguments)]
    fn refine_table(
        &self,
        index: usize,
        w: &ScaleWindow,
        velocity: f64,
        range: [f64; 2],
        law: &Option<Arc<LocalLaw>>,
        check_law: &Option<Arc<LocalLaw>>,
        tolerance: f64,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Table, ChainError> {
        let [lo, hi] = range;
        let ratio = (hi / lo).max(1.0);
        let n0 = ((ratio.ln() / 3f64.ln()).ceil() as usize + 1).clamp(3, 5);
        let first: Vec<f64> = (0..n0)
            .map(|i| lo * ratio.powf(i as f64 / (n0 - 1) as f64))
            .collect();
        // the runs of one round; a run that fails is kept as (pressure, reason): the table goes
        // on without it, and the point's diagnostics say so (`not_converged`)
        let mut failures: Vec<(f64, String)> = Vec::new();
        let mut run = |ps: &[f64]| -> Result<Vec<Option<TablePoint>>, ChainError> {
            let out: Vec<Result<TablePoint, ChainError>> = ps
                .par_iter()
                .map(|&p| {
                    self.table_point(index, w, p, velocity, law, check_law, on_progress, cancel)
                })
                .collect();
            let mut kept = Vec::with_capacity(out.len());
            for (r, &p) in out.into_iter().zip(ps) {
                match r {
                    Ok(t) => kept.push(Some(t)),
                    Err(ChainError::Cancelled) => return Err(ChainError::Cancelled),
                    Err(ChainError::Solver(reason)) => {
                        failures.push((p, reason));
                        kept.push(None);
                    }
                }
            }
            Ok(kept)
        };
        let initial = run(&first)?;
        // intervals done, with the checked error that stands for them (infinite: unknown)
        let mut done: Vec<(f64, f64, f64)> = Vec::new();
        // intervals to check (pressures of their ends, the checked error of their parent);
        // one that spans a failed initial point is not checked (its midpoint is that point)
        let mut open: Vec<Interval> = Vec::new();
        for (k, w) in initial.windows(2).enumerate() {
            match (&w[0], &w[1]) {
                (Some(a), Some(b)) => open.push(Interval {
                    lo: a.pressure,
                    hi: b.pressure,
                    parent: None,
                }),
                _ => {
                    // the solved neighbours around a failed point bound an unknown interval
                    let lo = initial[..=k].iter().rev().flatten().next();
                    let hi = initial[k + 1..].iter().flatten().next();
                    if let (Some(a), Some(b)) = (lo, hi)
                        && !done.iter().any(|d| d.0 == a.pressure)
                    {
                        done.push((a.pressure, b.pressure, f64::INFINITY));
                    }
                }
            }
        }
        let mut points: Vec<TablePoint> = initial.into_iter().flatten().collect();
        if points.len() < 2 {
            let reasons: Vec<String> = failures.iter().map(|f| f.1.clone()).collect();
            return Err(ChainError::Solver(format!(
                "scale {}: fewer than two table points solved: {}",
                self.number(index),
                reasons.join(" | ")
            )));
        }
        let mut spent = false;
        while !open.is_empty() {
            let room = MAX_TABLE_POINTS.saturating_sub(points.len());
            if room == 0 {
                spent = true;
                break;
            }
            // the worst parents first where the budget does not reach every open interval
            open.sort_by(|a, b| {
                b.parent
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&a.parent.unwrap_or(f64::INFINITY))
            });
            let rest = open.split_off(room.min(open.len()));
            let mids: Vec<f64> = open.iter().map(|i| (i.lo * i.hi).sqrt()).collect();
            let new = run(&mids)?;
            let mut next = Vec::new();
            for (iv, q) in open.iter().zip(&new) {
                let Some(q) = q else {
                    done.push((iv.lo, iv.hi, iv.parent.unwrap_or(f64::INFINITY)));
                    continue;
                };
                let (m, a) = interpolate(&points, q.pressure);
                let e = rel(m, q.mu_hys, &points, |t| t.mu_hys).max(rel(
                    a,
                    q.fine_contact_area_ratio,
                    &points,
                    |t| t.fine_contact_area_ratio,
                ));
                if e <= tolerance {
                    done.push((iv.lo, q.pressure, e));
                    done.push((q.pressure, iv.hi, e));
                } else {
                    next.push(Interval {
                        lo: iv.lo,
                        hi: q.pressure,
                        parent: Some(e),
                    });
                    next.push(Interval {
                        lo: q.pressure,
                        hi: iv.hi,
                        parent: Some(e),
                    });
                }
            }
            points.extend(new.into_iter().flatten());
            points.sort_by(|a, b| a.pressure.total_cmp(&b.pressure));
            next.extend(rest);
            open = next;
        }
        // what the budget left unchecked keeps its parent's error (unknown without a parent:
        // infinite)
        for iv in &open {
            done.push((iv.lo, iv.hi, iv.parent.unwrap_or(f64::INFINITY)));
        }
        // (an interval of unknown error, next to a failed run, is reported by the failure)
        let error = done
            .iter()
            .map(|d| d.2)
            .filter(|e| e.is_finite())
            .fold(0.0, f64::max);
        Ok(Table {
            failures,
            points,
            error,
            tolerance,
            spent,
            fallback: None,
        })
    }
}

/// An interval of a table to check at its log-midpoint.
struct Interval {
    lo: f64,
    hi: f64,
    /// The checked error of the interval it was split from (`None` for an initial one).
    parent: Option<f64>,
}

/// A finer scale's computed table.
#[derive(Debug, Clone)]
pub(super) struct Table {
    /// Sorted by pressure.
    points: Vec<TablePoint>,
    /// Largest checked interpolation error over the table's intervals (each interval stands
    /// with the error checked at its own or its parent's midpoint).
    pub(super) error: f64,
    /// `numerics.table_tolerance` the table was refined for.
    pub(super) tolerance: f64,
    /// The refinement spent [`MAX_TABLE_POINTS`] with intervals still above the tolerance.
    pub(super) spent: bool,
    /// FE runs that failed (pressure, the solver's reason): the table has no point there.
    pub(super) failures: Vec<(f64, String)>,
    /// Why the table was solved with the small-strain steady solver instead of the scene's
    /// time-stepped model (its time budget; the point's warning).
    pub(super) fallback: Option<String>,
}

/// Steps of a run in one phase group (compression and hold; sliding) before their pace counts
/// for [`Watch`], and the margin over the budget at which that pace stops the table.
/// Compression steps, where the contact set forms, can be several times slower than sliding
/// ones (on two CAPTIF fine windows 0.7 and 8 times); the first sliding period of a frictional
/// scale, where its friction ramps up, is its slowest too.
const PACE: [(usize, f64); 2] = [(3, 4.0), (8, 2.0)];

/// The wall-time budget of a time-stepped table (`numerics.table_time_budget`), fed by its runs'
/// progress reports: it stops the runs (`stop`, their cancel flag, also set by the caller's
/// `cancel`) once the table has run past the budget, or once a run, at the pace of its steps
/// so far, cannot reach its earliest end ([`Progress::least_fraction`]) within a margin over the
/// budget ([`PACE`]: four times at the pace of its compression and hold, twice at that of its
/// sliding steps).
struct Watch<'c> {
    start: Instant,
    budget: f64,
    cancel: &'c AtomicBool,
    stop: AtomicBool,
    reason: Mutex<Option<String>>,
    /// Per run: its first report of the current phase group (sliding or not; seconds after
    /// the start, fraction) and the reports since.
    paces: Mutex<HashMap<u64, Pace>>,
}

/// See [`Watch::paces`].
#[derive(Clone, Copy)]
struct Pace {
    sliding: bool,
    t0: f64,
    f0: f64,
    steps: usize,
}

impl<'c> Watch<'c> {
    fn new(budget: f64, cancel: &'c AtomicBool) -> Self {
        Watch {
            start: Instant::now(),
            budget,
            cancel,
            stop: AtomicBool::new(false),
            reason: Mutex::new(None),
            paces: Mutex::new(HashMap::new()),
        }
    }

    /// Why the runs were stopped (`None`: not by the budget).
    fn reason(&self) -> Option<String> {
        self.reason.lock().ok().and_then(|r| r.clone())
    }

    fn trip(&self, why: String) {
        if let Ok(mut r) = self.reason.lock()
            && r.is_none()
        {
            *r = Some(why);
        }
        self.stop.store(true, Ordering::Relaxed);
    }

    /// The caller's cancel and the deadline at `t` s (`why`: the reason past it); whether
    /// either stopped the table.
    fn stopped_at(&self, t: f64, why: impl FnOnce() -> String) -> bool {
        if self.cancel.load(Ordering::Relaxed) {
            self.stop.store(true, Ordering::Relaxed);
            return true;
        }
        if t > self.budget {
            self.trip(why());
            return true;
        }
        false
    }

    /// The cancel and the deadline without a report.
    fn tick(&self) {
        let t = self.start.elapsed().as_secs_f64();
        self.stopped_at(t, || {
            format!("the table had run {t:.0} s without finishing")
        });
    }

    fn observe(&self, p: &Progress) {
        self.observe_at(p, self.start.elapsed().as_secs_f64());
    }

    /// [`Watch::observe`] of report `p` at `t` seconds after the table started.
    fn observe_at(&self, p: &Progress, t: f64) {
        let past = || {
            format!(
                "the table ran {t:.0} s (its run at p = {:.3e} Pa was {:.0} % through its \
                 planned steps)",
                p.pressure,
                100.0 * p.fraction
            )
        };
        if self.stopped_at(t, past) || p.least_fraction >= 1.0 || p.finished {
            return;
        }
        let sliding = p.phase == Phase::Sliding;
        let Ok(mut paces) = self.paces.lock() else {
            return;
        };
        let fresh = Pace {
            sliding,
            t0: t,
            f0: p.fraction,
            steps: 0,
        };
        let pace = paces.entry(p.run).or_insert(fresh);
        if pace.sliding != sliding {
            *pace = fresh;
            return;
        }
        if t > pace.t0 {
            pace.steps += 1;
        }
        let Pace { t0, f0, steps, .. } = *pace;
        drop(paces);
        let (need, margin) = PACE[usize::from(sliding)];
        let df = p.fraction - f0;
        if steps < need || df <= 0.0 {
            return;
        }
        let least = t + (p.least_fraction - p.fraction).max(0.0) * (t - t0) / df;
        if least > margin * self.budget {
            self.trip(format!(
                "its run at p = {:.3e} Pa took {:.1} s per {} step ({steps} steps), so at that \
                 pace it would end {least:.0} s after the table started at the earliest \
                 (compression, hold and three sliding periods)",
                p.pressure,
                (t - t0) / steps as f64,
                if sliding { "sliding" } else { "compression" },
            ));
        }
    }
}

impl Table {
    pub(super) fn law(&self, number: usize) -> Result<LocalLaw, ChainError> {
        // a table value is handed on as computed: a negative friction (a passive block cannot
        // push the road) or an area outside [0, 1] is an error of the run, named here; values
        // within round-off of zero (`|mu| <= limits::MU_FLOOR`) are zero
        for t in &self.points {
            if !law_friction(t.mu_hys) {
                return Err(ChainError::Solver(format!(
                    "scale {number} at p = {:.4e} Pa: mu_hys = {:.4e} is negative: the run is \
                     not resolved (status {}{}); refine its mesh and time step",
                    t.pressure,
                    t.mu_hys,
                    t.diagnostics.status.as_str(),
                    t.diagnostics
                        .warnings
                        .first()
                        .map_or(String::new(), |w| format!(": {w}"))
                )));
            }
            if !law_area(t.fine_contact_area_ratio) {
                return Err(ChainError::Solver(format!(
                    "scale {number} at p = {:.4e} Pa: A/A0 = {:.6e} outside [0, 1]",
                    t.pressure, t.fine_contact_area_ratio
                )));
            }
        }
        LocalLaw::new(
            self.points.iter().map(|p| p.pressure).collect(),
            // (only round-off is left below zero here, see above)
            self.points.iter().map(|p| p.mu_hys.max(0.0)).collect(),
            self.points
                .iter()
                .map(|p| p.fine_contact_area_ratio)
                .collect(),
        )
        .map_err(|e| ChainError::Solver(format!("scale {number}: {e}")))
    }

    /// The table of the runs' check levels (`solver::Stats::check`) at the same pressures: the
    /// coarser scale's law at its own check level, so that its error estimate is the chain's
    /// (`solver::resolution::solve_fixed`). `None` unless every point has a check level that
    /// was itself chained and whose values a law can hold (the coarser scale's estimate is
    /// then its own run's alone).
    pub(super) fn check_law(&self) -> Option<LocalLaw> {
        let checks: Vec<solver::CheckLevel> = self
            .points
            .iter()
            .map(|t| t.check.filter(|c| c.chained))
            .collect::<Option<_>>()?;
        if !checks
            .iter()
            .all(|c| law_friction(c.mu_hys) && law_area(c.fine_contact_area_ratio))
        {
            return None;
        }
        LocalLaw::new(
            self.points.iter().map(|p| p.pressure).collect(),
            // (only round-off below zero, as in `law`)
            checks.iter().map(|c| c.mu_hys.max(0.0)).collect(),
            checks.iter().map(|c| c.fine_contact_area_ratio).collect(),
        )
        .ok()
    }

    /// The rubber model the table of window `w` was solved with: the window's, or small strain
    /// after its time budget ([`Table::fallback`]).
    pub(super) fn model(&self, w: &ScaleWindow) -> solver::Model {
        if self.fallback.is_some() {
            solver::Model::SmallStrain
        } else {
            w.numerics.model
        }
    }

    /// The table's points, sorted by pressure.
    pub(super) fn points(&self) -> &[TablePoint] {
        &self.points
    }

    /// The scale's values interpolated at the nominal pressure `p`.
    pub(super) fn result(&self, number: usize, w: &ScaleWindow, p: f64) -> ScaleResult {
        let ps: Vec<f64> = self.points.iter().map(|t| t.pressure).collect();
        let at = |f: &dyn Fn(&TablePoint) -> f64| {
            let ys: Vec<f64> = self.points.iter().map(f).collect();
            loglog(&ps, &ys, p)
        };
        let lo = self
            .points
            .iter()
            .map(|t| t.local_pressure_quantiles[1])
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .points
            .iter()
            .map(|t| t.local_pressure_quantiles[4])
            .fold(0.0, f64::max);
        ScaleResult {
            scale: number,
            longest_wavelength: w.longest_wavelength,
            shortest_wavelength: w.shortest_wavelength,
            window_length: w.profile.len(),
            continued: w.continued,
            model: self.model(w),
            pressure: p,
            mu_hys: at(&|t| t.mu_hys),
            mu_energy: at(&|t| t.mu_energy),
            contact_area_ratio: at(&|t| t.contact_area_ratio),
            fine_contact_area_ratio: at(&|t| t.fine_contact_area_ratio),
            table: self
                .points
                .iter()
                .map(|t| TablePoint {
                    fields: None,
                    ..t.clone()
                })
                .collect(),
            table_check_error: self.error,
            visited_pressures: [lo, hi],
            newton_iterations: self.points.iter().map(|t| t.newton_iterations).sum(),
            cutbacks: self.points.iter().map(|t| t.cutbacks).sum(),
            runs: self.points.len(),
            fields: self
                .points
                .iter()
                .filter(|t| t.fields.is_some())
                .min_by(|a, b| {
                    let d = |t: &TablePoint| (t.pressure / p).ln().abs();
                    d(a).total_cmp(&d(b))
                })
                .and_then(|t| t.fields.clone()),
        }
    }
}

/// A friction a local law takes as computed: finite and not negative beyond round-off
/// (`limits::MU_FLOOR`, handed on as zero).
fn law_friction(mu: f64) -> bool {
    mu >= -crate::solver::limits::MU_FLOOR && mu.is_finite()
}

/// A contact area ratio a local law takes: within `[0, 1]`.
fn law_area(a: f64) -> bool {
    (0.0..=1.0).contains(&a)
}

/// Log-log interpolation (lin-log where a value is `<= 0`), constant outside the table.
fn loglog(ps: &[f64], ys: &[f64], p: f64) -> f64 {
    let n = ps.len();
    if p <= ps[0] {
        return ys[0];
    }
    if p >= ps[n - 1] {
        return ys[n - 1];
    }
    let k = ps.partition_point(|&q| q <= p).clamp(1, n - 1) - 1;
    let t = (p / ps[k]).ln() / (ps[k + 1] / ps[k]).ln();
    let (y0, y1) = (ys[k], ys[k + 1]);
    if y0 > 0.0 && y1 > 0.0 {
        y0 * (y1 / y0).powf(t)
    } else {
        y0 + (y1 - y0) * t
    }
}

/// `(mu, a)` interpolated from the table points at `p`.
fn interpolate(points: &[TablePoint], p: f64) -> (f64, f64) {
    let ps: Vec<f64> = points.iter().map(|t| t.pressure).collect();
    let mu: Vec<f64> = points.iter().map(|t| t.mu_hys).collect();
    let a: Vec<f64> = points.iter().map(|t| t.fine_contact_area_ratio).collect();
    (loglog(&ps, &mu, p), loglog(&ps, &a, p))
}

/// Relative difference of an interpolated value against the computed one, with a floor of
/// `1e-3` of the table's largest value (so that a quantity that vanishes is not refined
/// forever).
fn rel(interp: f64, actual: f64, points: &[TablePoint], f: impl Fn(&TablePoint) -> f64) -> f64 {
    let floor = 1e-3 * points.iter().map(|t| f(t).abs()).fold(0.0, f64::max);
    (interp - actual).abs() / actual.abs().max(floor).max(1e-300)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sliding report of run `run` at `step`, `fraction` of its planned steps, its earliest
    /// end at `least`.
    fn sliding(run: u64, step: usize, fraction: f64, least: f64) -> Progress {
        Progress {
            phase: Phase::Sliding,
            step,
            fraction,
            least_fraction: least,
            time: 0.0,
            sliding_distance: 0.0,
            mu: 0.0,
            area: 0.0,
            run,
            pressure: 2.0e5,
            finished: false,
            repeated_at: None,
        }
    }

    /// The budget's lower bound: a run whose sliding pace would end it past twice the budget
    /// stops the table, with its figures; one that ends within it does not; nor does a pace
    /// from fewer than 8 sliding steps; a compression pace stops it past four times the budget.
    #[test]
    fn watch_stops_a_run_that_cannot_end_within_a_margin_of_the_budget() {
        let cancel = AtomicBool::new(false);
        // 1 % of the planned steps per 10 s, earliest end at 30 %: 300 s
        let w = Watch::new(600.0, &cancel);
        for k in 0..=8 {
            let f = 0.10 + 0.0025 * k as f64;
            w.observe_at(&sliding(1, 1 + k, f, 0.30), 100.0 + 2.5 * k as f64);
        }
        assert!(!w.stop.load(Ordering::Relaxed), "ends at 300 s");
        // another run at 1 % per 100 s: its earliest end is 2100 s > 1200 s, after 8 steps
        for k in 0..8 {
            let f = 0.10 + 0.01 * k as f64 / 8.0;
            w.observe_at(&sliding(2, 1 + k, f, 0.30), 100.0 + 100.0 * k as f64 / 8.0);
        }
        assert!(!w.stop.load(Ordering::Relaxed), "7 steps are not a pace");
        w.observe_at(&sliding(2, 9, 0.11, 0.30), 200.0);
        assert!(w.stop.load(Ordering::Relaxed));
        let why = w.reason().unwrap();
        assert!(
            why.contains("p = 2.000e5 Pa") && why.contains("2100 s") && why.contains("sliding"),
            "{why}"
        );
        // compression at the same pace: 2100 s < 4 x 600 s goes on; at half of it, 4100 s stops
        let compressing = |run: u64, f: f64| Progress {
            phase: Phase::Compression,
            ..sliding(run, 1, f, 0.30)
        };
        let w = Watch::new(600.0, &cancel);
        for k in 0..=3 {
            w.observe_at(
                &compressing(3, 0.10 + 0.0025 * k as f64),
                100.0 + 25.0 * k as f64,
            );
        }
        assert!(!w.stop.load(Ordering::Relaxed), "2100 s within 2400 s");
        for k in 0..=3 {
            w.observe_at(
                &compressing(4, 0.10 + 0.00125 * k as f64),
                100.0 + 25.0 * k as f64,
            );
        }
        let why = w.reason().unwrap();
        assert!(
            why.contains("compression step") && why.contains("4100 s"),
            "{why}"
        );
    }

    /// Past the budget the table stops whatever its pace; the caller's cancel stops it without
    /// a reason (a cancellation, not a fallback).
    #[test]
    fn watch_stops_past_the_budget_and_passes_a_cancel_on() {
        let cancel = AtomicBool::new(false);
        let w = Watch::new(600.0, &cancel);
        w.observe_at(&sliding(1, 1, 0.5, 0.3), 599.0);
        assert!(!w.stop.load(Ordering::Relaxed));
        w.observe_at(&sliding(1, 2, 0.5, 0.3), 601.0);
        assert!(w.reason().unwrap().starts_with("the table ran 601 s"));
        // the deadline between reports (the timer's tick)
        let w = Watch::new(0.05, &cancel);
        w.tick();
        assert!(!w.stop.load(Ordering::Relaxed));
        std::thread::sleep(std::time::Duration::from_millis(60));
        w.tick();
        assert!(
            w.reason()
                .unwrap()
                .starts_with("the table had run 0 s without finishing")
        );
        let cancel = AtomicBool::new(true);
        let w = Watch::new(600.0, &cancel);
        w.observe_at(&sliding(1, 1, 0.1, 0.3), 1.0);
        assert!(w.stop.load(Ordering::Relaxed) && w.reason().is_none());
    }
}
