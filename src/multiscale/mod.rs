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
//!    then the log-log interpolation error of each interval is estimated from the quadratic
//!    through neighbouring points (deviation from the chord at the interval's log-midpoint);
//!    intervals above [`TABLE_TOLERANCE`] (in `mu` or `a`) get their midpoint computed, up to
//!    [`MAX_TABLE_POINTS`]; a half of a split interval is split again only if its estimate is at
//!    most half its parent's (a smooth curve gives a quarter; on a rough window the runs' values
//!    scatter by several per cent between neighbouring pressures, as the contact configuration
//!    changes, and an estimate that does not fall with the interval is that scatter). The points of a round run in parallel (rayon). The true
//!    interpolation error at every computed midpoint is kept (`table_check_error`).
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

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::Serialize;

use crate::material::Material;
use crate::scene::{Scene, SurfaceSpec};
use crate::solver::{
    self, LocalLaw, MicroProblem, MicroResult, Numerics, Progress, Sample, SolverError,
};
use crate::surface::{self, Profile, split};

/// Longest wavelengths per finer-scale window.
pub const WAVELENGTHS_PER_FINE_WINDOW: f64 = 4.0;

/// Target relative log-log interpolation error of a finer scale's table.
pub const TABLE_TOLERANCE: f64 = 0.02;

/// Most points of one table.
pub const MAX_TABLE_POINTS: usize = 9;

/// Factor by which the estimated pressure range is widened at both ends.
pub const PRESSURE_RANGE_MARGIN: f64 = 1.25;

/// Lowest table pressure relative to the highest (below it `mu` is constant and `a` linear).
pub const MIN_PRESSURE_RATIO: f64 = 1e-3;

/// Surface elements per shortest wavelength on rough windows, unless the scene sets
/// `numerics.elements_per_wavelength`. A band-limited rough profile carries little amplitude at
/// its shortest wavelength (the PSD falls like `q^-(1+2H)`), so its contact needs fewer
/// elements there than a pure sinusoid; see `examples/bench_multiscale.rs` for the check
/// against a finer resolution.
pub const ROUGH_ELEMENTS_PER_WAVELENGTH: usize = 16;

/// Sliding time steps per shortest wavelength on rough windows, unless set in the scene: one
/// node column per step at [`ROUGH_ELEMENTS_PER_WAVELENGTH`], so that the factorisation of the
/// last step serves the shifted state. On the fine window of the default scene (0.2 MPa,
/// 1 cm/s, finite strain) `mu_hys` is 0.0324 at 8 steps, 0.0421 at 16, 0.0425 at 32 and 0.0440
/// at 64 (README, "Time step of rough windows"): 8 steps were 27 % low, 16 are within 5 % of
/// 64, at 1.6 times the cost of 8 through the whole two-scale chain.
pub const ROUGH_STEPS_PER_WAVELENGTH: usize = 16;

/// Newton tolerance on rough windows (relative to the largest nodal force of the step, see
/// `Solver::newton`), unless set in the scene. The default `1e-9` is chosen for the closed-form
/// sinusoid references; on the default scene's windows `1e-5` changes `mu_hys`, `mu_energy`
/// and `A/A0` of a table run by less than `1e-7` relatively (fine window at 1 MPa and 0.1 mm/s,
/// and at 0.2 MPa and 1 cm/s: `examples/ms_diag.rs ... ntol=1e-5`) and the two-scale point at
/// 0.1 mm/s not at all in its printed 5 digits, with a third fewer Newton iterations (the last,
/// quadratic iteration of most steps is saved).
pub const ROUGH_NEWTON_TOLERANCE: f64 = 1e-5;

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
    /// [`PointResult::fields`].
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
    /// The coarsest scale's full result (fields for the views).
    pub fields: Option<Box<solver::MicroResult>>,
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

/// One scale's FE window.
#[derive(Debug, Clone)]
pub struct ScaleWindow {
    pub profile: Profile,
    pub longest_wavelength: f64,
    pub shortest_wavelength: f64,
    /// Numerics of this window (the scene's, with the rough-window defaults filled in).
    pub numerics: Numerics,
}

/// The prepared chain of a scene: windows per scale, coarsest first.
#[derive(Debug, Clone)]
pub struct Chain<'a> {
    scene: &'a Scene,
    pub windows: Vec<ScaleWindow>,
}

/// Most surface elements a single FE window may need before rfx asks for cut-offs or a window.
pub const MAX_WAVELENGTHS_PER_WINDOW: f64 = 256.0;

/// The scene's numerics for a rough window: unset mesh and step keys take the rough defaults.
pub fn rough_numerics(n: &Numerics) -> Numerics {
    let mut n = n.clone();
    if crate::solver::steady::solves(&n) {
        // the steady solver has no time step, and its mesh costs little: the quality
        // preset's resolution (see `tests/solver_steady.rs`)
        return n;
    }
    n.elements_per_wavelength = n
        .elements_per_wavelength
        .or(Some(ROUGH_ELEMENTS_PER_WAVELENGTH));
    n.steps_per_wavelength = n.steps_per_wavelength.or(Some(ROUGH_STEPS_PER_WAVELENGTH));
    n.newton_tolerance = n.newton_tolerance.or(Some(ROUGH_NEWTON_TOLERANCE));
    n
}

/// A sum of cosines `sum a_i cos(2 pi x / lambda_i)` over `window`, sampled with
/// [`crate::scene::SINUSOID_POINTS`]-like density (1024 samples per shortest term).
fn sinusoid_sum(terms: &[(f64, f64)], window: f64) -> Profile {
    let shortest = terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let n = ((window / shortest).round() as usize).max(1) * 1024;
    let dx = window / n as f64;
    let z = (0..n)
        .map(|i| {
            let x = i as f64 * dx;
            terms
                .iter()
                .map(|(a, l)| a * (2.0 * std::f64::consts::PI * x / l).cos())
                .sum()
        })
        .collect();
    Profile {
        dx,
        z,
        x0: 0.0,
        dropouts: 0,
        source: format!("{} sinusoid(s) over {window} m", terms.len()),
    }
}

impl<'a> Chain<'a> {
    pub fn new(scene: &'a Scene) -> Result<Chain<'a>, String> {
        let cut = &scene.scales.cutoffs;
        let windows = match &scene.surface {
            SurfaceSpec::Sinusoid { terms } if cut.is_empty() => vec![ScaleWindow {
                profile: scene.profile.clone(),
                longest_wavelength: terms[0].1,
                shortest_wavelength: terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min),
                numerics: scene.numerics.clone(),
            }],
            SurfaceSpec::Sinusoid { terms } => {
                let shortest = scene
                    .scales
                    .shortest_wavelength
                    .unwrap_or_else(|| terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min));
                let bands = split::bands(cut, shortest);
                let mut out = Vec::new();
                for (k, (short, long)) in bands.iter().enumerate() {
                    let inside: Vec<(f64, f64)> = terms
                        .iter()
                        .copied()
                        .filter(|t| split::in_band(t.1, *short, *long))
                        .collect();
                    if inside.is_empty() {
                        return Err(format!(
                            "scale {} (wavelengths {short} m to {}) holds no sinusoid term: move \
                             scales.cutoffs between the terms' wavelengths",
                            bands.len() - k,
                            long.map_or("inf".into(), |l| format!("{l} m"))
                        ));
                    }
                    let window = inside.iter().map(|t| t.1).fold(0.0, f64::max);
                    if let Some(t) = inside.iter().find(|t| {
                        let r = window / t.1;
                        (r - r.round()).abs() > 1e-6 * r
                    }) {
                        return Err(format!(
                            "scale {}: the wavelength {} m does not divide the band's longest {window} m \
                             a whole number of times: its window would not be periodic",
                            bands.len() - k,
                            t.1
                        ));
                    }
                    let short_term = inside.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
                    out.push(ScaleWindow {
                        profile: sinusoid_sum(&inside, window),
                        longest_wavelength: window,
                        shortest_wavelength: short_term,
                        numerics: scene.numerics.clone(),
                    });
                }
                out
            }
            _ => {
                let p = &scene.profile;
                let short = scene
                    .scales
                    .shortest_wavelength
                    .unwrap_or_else(|| surface::default_shortest_wavelength(p.dx));
                let bands = split::bands(cut, short);
                let mut out = Vec::new();
                for (k, (short, long)) in bands.iter().enumerate() {
                    let number = bands.len() - k;
                    let length = match long {
                        None => p.len(),
                        Some(l) => (WAVELENGTHS_PER_FINE_WINDOW * l).min(p.len()),
                    };
                    if long.is_none() && *short >= p.len() {
                        return Err(format!(
                            "the cut-off {short} m is not shorter than the window {} m: the coarsest \
                             scale would be flat; lower scales.cutoffs[0] or lengthen surface.window",
                            p.len()
                        ));
                    }
                    let waves = length / short;
                    if waves > MAX_WAVELENGTHS_PER_WINDOW {
                        return Err(format!(
                            "scale {number}: the window ({length:.3e} m) holds {waves:.0} shortest \
                             wavelengths ({short:.3e} m): more than {MAX_WAVELENGTHS_PER_WINDOW} for \
                             one FE scale; add or move scales.cutoffs, shorten surface.window or \
                             lengthen scales.shortest_wavelength"
                        ));
                    }
                    let points = (waves * 16.0).ceil().max(64.0) as usize;
                    let profile = surface::band_window(p, p.x0, length, *long, *short, points)
                        .map_err(|e| format!("scale {number}: {e}"))?;
                    out.push(ScaleWindow {
                        profile,
                        longest_wavelength: long.unwrap_or(length),
                        shortest_wavelength: *short,
                        numerics: rough_numerics(&scene.numerics),
                    });
                }
                out
            }
        };
        Ok(Chain { scene, windows })
    }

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
        let w = &self.windows[index];
        MicroProblem {
            profile: w.profile.clone(),
            material: self.scene.material.clone(),
            temperature: self.scene.conditions.temperature,
            pressure,
            velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics: w.numerics.clone(),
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
    /// in parallel.
    pub fn solve_velocity_sync(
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
        let mut tables: Vec<Option<Table>> = vec![None; n];
        for index in (1..n).rev() {
            let range = ranges[index].unwrap_or([p0, p0]);
            let table =
                self.build_table(index, velocity, range, law.clone(), on_progress, cancel)?;
            law = Some(Arc::new(table.law()?));
            tables[index] = Some(table);
        }
        // 3. the coarsest scale
        let number = self.number(0);
        let problem = self.problem(0, p0, velocity, law);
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
            fields: Some(Box::new(r)),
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
            fields: Some(Box::new(r)),
        })
    }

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
    fn build_table(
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

/// A solver error with the scale and the nominal pressure of the run.
fn context(e: SolverError, scale: usize, pressure: f64) -> ChainError {
    match e {
        SolverError::Cancelled => ChainError::Cancelled,
        other => ChainError::Solver(format!("scale {scale} at p = {pressure:.4e} Pa: {other}")),
    }
}

/// A finer scale's computed table.
#[derive(Debug, Clone)]
struct Table {
    /// Sorted by pressure.
    points: Vec<TablePoint>,
    check_error: f64,
}

impl Table {
    fn law(&self) -> Result<LocalLaw, ChainError> {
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
    fn result(&self, number: usize, w: &ScaleWindow, p: f64) -> ScaleResult {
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
