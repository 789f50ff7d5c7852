//! A finer scale's table `mu(p)`, `a(p)`: its points (one FE run each, in parallel), the
//! adaptive refinement by the log-log interpolation error, and the table as the coarser scale's
//! local friction law (see the module doc of [`super`], "One velocity point", step 2).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::Serialize;

use crate::solver::{self, LocalLaw, MicroResult, Progress};

use super::{Chain, ChainError, ScaleResult, ScaleWindow, context};

/// Target relative log-log interpolation error of a finer scale's table.
pub const TABLE_TOLERANCE: f64 = 0.02;

/// Most points of one table.
pub const MAX_TABLE_POINTS: usize = 9;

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
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub wall_seconds: f64,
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
    /// One table point: window `index` at nominal pressure `p`.
    fn table_point(
        &self,
        index: usize,
        p: f64,
        velocity: f64,
        law: &Option<Arc<LocalLaw>>,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<TablePoint, ChainError> {
        let number = self.number(index);
        let problem = self.problem(index, p, velocity, law.clone());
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
            newton_iterations: r.stats.newton_iterations,
            cutbacks: r.stats.cutbacks,
            wall_seconds: r.stats.wall_seconds,
        }
        .with_fields(r))
    }

    /// The adaptive table of window `index` over the local pressures `range` (see the module
    /// doc).
    pub(super) fn build_table(
        &self,
        index: usize,
        velocity: f64,
        range: [f64; 2],
        law: Option<Arc<LocalLaw>>,
        on_progress: &(dyn Fn(usize, &Progress) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Table, ChainError> {
        let [lo, hi] = range;
        let ratio = (hi / lo).max(1.0);
        let n0 = ((ratio.ln() / 3f64.ln()).ceil() as usize + 1).clamp(3, 5);
        let first: Vec<f64> = (0..n0)
            .map(|i| lo * ratio.powf(i as f64 / (n0 - 1) as f64))
            .collect();
        let run = |ps: &[f64]| -> Result<Vec<TablePoint>, ChainError> {
            ps.par_iter()
                .map(|&p| self.table_point(index, p, velocity, &law, on_progress, cancel))
                .collect()
        };
        let mut points = run(&first)?;
        let mut check_error = 0.0f64;
        // (midpoint pressure, estimate of the interval it split) of the last round
        let mut parents: Vec<(f64, f64)> = Vec::new();
        while points.len() < MAX_TABLE_POINTS {
            let flagged: Vec<(usize, f64)> = flagged_intervals(&points)
                .into_iter()
                .filter(|&(i, e)| {
                    // a half of a split interval is split again only where the split reduced
                    // the estimate at least by half (a smooth curve: by 4); otherwise the
                    // table has reached the scatter of the runs' values (the window's contact
                    // configurations change with the pressure) and more points would chase it
                    let parent = parents
                        .iter()
                        .find(|(m, _)| *m == points[i].pressure || *m == points[i + 1].pressure);
                    parent.is_none_or(|(_, ep)| e <= 0.5 * ep)
                })
                .collect();
            if flagged.is_empty() {
                break;
            }
            let room = MAX_TABLE_POINTS - points.len();
            let mids: Vec<f64> = flagged
                .iter()
                .take(room)
                .map(|&(i, _)| (points[i].pressure * points[i + 1].pressure).sqrt())
                .collect();
            parents = flagged
                .iter()
                .take(room)
                .zip(&mids)
                .map(|(&(_, e), &m)| (m, e))
                .collect();
            let new = run(&mids)?;
            for q in &new {
                let (m, a) = interpolate(&points, q.pressure);
                check_error = check_error
                    .max(rel(m, q.mu_hys, &points, |t| t.mu_hys))
                    .max(rel(a, q.fine_contact_area_ratio, &points, |t| {
                        t.fine_contact_area_ratio
                    }));
            }
            points.extend(new);
            points.sort_by(|a, b| a.pressure.total_cmp(&b.pressure));
        }
        Ok(Table {
            points,
            check_error,
        })
    }
}
/// A finer scale's computed table.
#[derive(Debug, Clone)]
pub(super) struct Table {
    /// Sorted by pressure.
    points: Vec<TablePoint>,
    check_error: f64,
}

impl Table {
    pub(super) fn law(&self) -> Result<LocalLaw, ChainError> {
        LocalLaw::new(
            self.points.iter().map(|p| p.pressure).collect(),
            self.points.iter().map(|p| p.mu_hys.max(0.0)).collect(),
            self.points
                .iter()
                .map(|p| p.fine_contact_area_ratio.clamp(0.0, 1.0))
                .collect(),
        )
        .map_err(ChainError::Solver)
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
            pressure: p,
            mu_hys: at(&|t| t.mu_hys),
            mu_energy: at(&|t| t.mu_energy),
            contact_area_ratio: at(&|t| t.contact_area_ratio).clamp(0.0, 1.0),
            fine_contact_area_ratio: at(&|t| t.fine_contact_area_ratio).clamp(0.0, 1.0),
            table: self
                .points
                .iter()
                .map(|t| TablePoint {
                    fields: None,
                    ..t.clone()
                })
                .collect(),
            table_check_error: self.check_error,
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

/// Intervals `[i, i+1]` whose estimated log-log interpolation error exceeds
/// [`TABLE_TOLERANCE`] in `mu` or `a`: the quadratic (in `ln p`) through three neighbouring
/// points against the chord, at the interval's log-midpoint; the larger of the estimates from
/// the triples on either side. Sorted by decreasing estimate, with the estimate.
fn flagged_intervals(points: &[TablePoint]) -> Vec<(usize, f64)> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    let x: Vec<f64> = points.iter().map(|t| t.pressure.ln()).collect();
    let est = |ys: &[f64], i: usize, j: usize| -> f64 {
        // triple j..j+3, interval i..i+1 inside it
        let positive = ys[j..j + 3].iter().all(|y| *y > 0.0);
        let floor = 1e-3 * ys.iter().map(|y| y.abs()).fold(0.0, f64::max);
        let y: Vec<f64> = if positive {
            ys[j..j + 3].iter().map(|v| v.ln()).collect()
        } else {
            ys[j..j + 3].to_vec()
        };
        let xs = &x[j..j + 3];
        let xm = 0.5 * (x[i] + x[i + 1]);
        let lag = |k: usize| {
            let mut w = 1.0;
            for m in 0..3 {
                if m != k {
                    w *= (xm - xs[m]) / (xs[k] - xs[m]);
                }
            }
            w
        };
        let quad: f64 = (0..3).map(|k| lag(k) * y[k]).sum();
        let (yi, yj) = (y[i - j], y[i + 1 - j]);
        let chord = 0.5 * (yi + yj);
        if positive {
            (quad - chord).abs()
        } else {
            (quad - chord).abs() / chord.abs().max(floor).max(1e-300)
        }
    };
    let mu: Vec<f64> = points.iter().map(|t| t.mu_hys).collect();
    let a: Vec<f64> = points.iter().map(|t| t.fine_contact_area_ratio).collect();
    let mut out: Vec<(usize, f64)> = Vec::new();
    for i in 0..n - 1 {
        let mut e = 0.0f64;
        for j in [i.wrapping_sub(1), i] {
            if j <= n - 3 {
                e = e.max(est(&mu, i, j)).max(est(&a, i, j));
            }
        }
        if e > TABLE_TOLERANCE {
            out.push((i, e));
        }
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    out
}
