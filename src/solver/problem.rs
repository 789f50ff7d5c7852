//! The shared types of every micro solver: the problem ([`MicroProblem`]: one periodic window
//! of one scale under `p0` at `v`), its result ([`MicroResult`], with the [`DeformedMesh`] drawn
//! and the solver [`Stats`]), the progress reports ([`Progress`], [`Phase`], [`Sample`]) and the
//! errors ([`SolverError`]); the block mesh of a problem ([`block_mesh`]) and its sliding step
//! ([`sliding_step`]).
//!
//! The solvers (`super::transient`, `super::condensed`, `super::steady`) import these and
//! nothing of each other; `super::solve` dispatches a problem to one of them.

use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use super::law::LocalLaw;
use super::mesh::BlockMesh;
use super::numerics::Numerics;
use super::road::Road;
use crate::material::Material;
use crate::surface::Profile;

/// One micro-scale run: a periodic window of one scale under `p0` at velocity `v`.
#[derive(Debug, Clone)]
pub struct MicroProblem {
    /// One periodic scale window (its period is the block length `L`).
    pub profile: Profile,
    /// The rubber, at its reference temperature.
    pub material: Material,
    /// Temperature (degrees C); shifts the relaxation times by WLF.
    pub temperature: f64,
    /// Nominal pressure `p0` (Pa).
    pub pressure: f64,
    /// Sliding velocity `v` (m/s).
    pub velocity: f64,
    /// Shortest wavelength kept on this scale (m): sets the surface element size and time step.
    pub shortest_wavelength: f64,
    pub numerics: Numerics,
    /// Local friction law from the finer scale (PHYSICS.md section 5): `None` is frictionless
    /// contact (the finest scale); `Some` makes the contact frictional with
    /// `t_T = mu(p) p phi(v_slip)` (see [`super::contact::FrictionTerms`]), so that `mu_hys`
    /// holds the finer scales' hysteresis too, and fills
    /// [`MicroResult::fine_contact_area_ratio`].
    pub local_law: Option<Arc<LocalLaw>>,
}

impl MicroProblem {
    /// Checks the inputs; the message names the field and the problem.
    pub fn validate(&self) -> Result<(), String> {
        self.numerics.validate()?;
        if let Some(law) = &self.local_law {
            law.validate()?;
        }
        let p = &self.profile;
        if p.points() < 4 {
            return Err(format!("profile: {} points, need at least 4", p.points()));
        }
        if !(p.dx > 0.0 && p.dx.is_finite()) {
            return Err(format!("profile: sampling step {} m is not positive", p.dx));
        }
        if let Some(i) = p.z.iter().position(|z| !z.is_finite()) {
            return Err(format!("profile: height {i} is not finite"));
        }
        let m = &self.material;
        if !(m.shear_modulus > 0.0 && m.shear_modulus.is_finite()) {
            return Err(format!(
                "material.shear_modulus = {} must be positive",
                m.shear_modulus
            ));
        }
        if !(m.bulk_modulus > 0.0 && m.bulk_modulus.is_finite()) {
            return Err(format!(
                "material.bulk_modulus = {} must be positive",
                m.bulk_modulus
            ));
        }
        for (i, b) in m.branches.iter().enumerate() {
            if !(b.shear_modulus >= 0.0 && b.shear_modulus.is_finite()) {
                return Err(format!("material.branches[{i}].shear_modulus must be >= 0"));
            }
            if !(b.relaxation_time > 0.0 && b.relaxation_time.is_finite()) {
                return Err(format!(
                    "material.branches[{i}].relaxation_time must be positive"
                ));
            }
        }
        let a = m.shift_factor(self.temperature);
        if !(a > 0.0 && a.is_finite()) {
            return Err(format!(
                "conditions.temperature = {} C: WLF shift factor {a} is not finite",
                self.temperature
            ));
        }
        if !(self.pressure > 0.0 && self.pressure.is_finite()) {
            return Err(format!(
                "conditions.pressure = {} must be positive",
                self.pressure
            ));
        }
        if !(self.velocity > 0.0 && self.velocity.is_finite()) {
            return Err(format!(
                "conditions.velocity = {} must be positive",
                self.velocity
            ));
        }
        let l = p.len();
        if !(self.shortest_wavelength > 0.0 && self.shortest_wavelength <= l * (1.0 + 1e-9)) {
            return Err(format!(
                "scales.shortest_wavelength = {} m must be in (0, {l}] (the window length)",
                self.shortest_wavelength
            ));
        }
        Ok(())
    }
}

/// Loading phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Compression,
    Hold,
    Sliding,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Compression => "compression",
            Phase::Hold => "hold",
            Phase::Sliding => "sliding",
        })
    }
}

/// Reported after every converged step.
#[derive(Debug, Clone, Serialize)]
pub struct Progress {
    pub phase: Phase,
    /// Step number within the phase (from 1).
    pub step: usize,
    /// Fraction of the run done (0..1, an estimate while sliding).
    pub fraction: f64,
    /// The fraction at which the run can end at the earliest: the compression, the hold and
    /// the three sliding periods the periodic test needs, over the same planned total as
    /// [`Progress::fraction`] (whose denominator holds every allowed period); 1 where the run's
    /// length is fixed. With `fraction` and the run's own pace it bounds the run's time from
    /// below (`multiscale`'s table budget).
    pub least_fraction: f64,
    /// Time (s).
    pub time: f64,
    /// Sliding distance (m).
    pub sliding_distance: f64,
    /// Instantaneous `F_x / F_z`.
    pub mu: f64,
    /// Instantaneous `A / A0`.
    pub area: f64,
    /// Identifies the run (unique within the process): a multi-scale point runs several FE
    /// problems at once, and a live view follows one of them.
    pub run: u64,
    /// Nominal pressure of the run (Pa).
    pub pressure: f64,
    /// The run's last report (sent once, after its last step).
    pub finished: bool,
    /// A repetition of a time-stepped run by the energy-gap refinement: its steps per shortest
    /// wavelength (`None` for a first run).
    pub repeated_at: Option<usize>,
}

impl Progress {
    /// Seconds from `t` to the run's earliest end ([`Progress::least_fraction`]) at the pace it
    /// has kept since an earlier report at `(t0, f0)` (s, fraction); `None` without progress
    /// since then, or past the earliest end.
    pub fn to_earliest_end(&self, t0: f64, f0: f64, t: f64) -> Option<f64> {
        let df = self.fraction - f0;
        let left = self.least_fraction - self.fraction;
        (df > 0.0 && t > t0 && left > 0.0).then(|| left * (t - t0) / df)
    }
}

/// A run's recent pace: two of its earlier reports (s, fraction), at most `window` s apart, the
/// older of which starts the pace, so that the pace is that of the last `window` to `2 window`
/// seconds (a run that starts to crawl is seen as one within that time).
#[derive(Debug, Clone, Copy)]
pub struct RecentPace {
    anchors: [(f64, f64); 2],
    window: f64,
}

impl RecentPace {
    /// The pace of a run whose first report taken is `p`, at `t` s.
    pub fn new(window: f64, t: f64, p: &Progress) -> Self {
        RecentPace {
            anchors: [(t, p.fraction); 2],
            window,
        }
    }

    /// Takes report `p` at `t` s: the seconds from `t` to the run's earliest end at its recent
    /// pace ([`Progress::to_earliest_end`]).
    pub fn observe(&mut self, t: f64, p: &Progress) -> Option<f64> {
        if t - self.anchors[1].0 >= self.window {
            self.anchors = [self.anchors[1], (t, p.fraction)];
        }
        let (t0, f0) = self.anchors[0];
        p.to_earliest_end(t0, f0, t)
    }
}

/// Sets its flag when dropped (the end of a run watched by a timer thread, also when the run
/// panics, so that the thread's scope can end).
pub(crate) struct SetOnDrop<'a>(pub &'a std::sync::atomic::AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Source of [`Progress::run`].
static NEXT_RUN: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// A new [`Progress::run`] id.
pub(crate) fn next_run() -> u64 {
    NEXT_RUN.fetch_add(1, Ordering::Relaxed)
}

/// One time-series point (per converged step). Forces per metre of thickness.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Sample {
    /// Time (s).
    pub time: f64,
    /// Sliding distance `s = v t` (m, 0 before sliding).
    pub sliding_distance: f64,
    /// Horizontal force of the road on the rubber (N/m), positive along the road's motion.
    pub fx: f64,
    /// Vertical contact force (N/m).
    pub fz: f64,
    /// `fx / fz`.
    pub mu: f64,
    /// Real contact area ratio `A / A0`.
    pub area: f64,
}

/// The deformed block for display.
#[derive(Debug, Clone, Serialize)]
pub struct DeformedMesh {
    /// Node columns `nx + 1` (the last duplicates the first, shifted by `L`).
    pub nx: usize,
    /// Element rows.
    pub ny: usize,
    /// Current node positions (m), reference + displacement, index `j (nx + 1) + i`.
    pub nodes: Vec<[f64; 2]>,
    /// Reference node positions (m).
    pub reference: Vec<[f64; 2]>,
    /// Counter-clockwise node indices of each quad, index `j nx + i`.
    pub quads: Vec<[usize; 4]>,
    /// Dissipation density per element (W/m^3), time mean over the homogenisation window (in
    /// periodic steady state nearly the same along each element row: every element sees the
    /// whole road pass in a period).
    pub dissipation: Vec<f64>,
    /// Dissipation density per element (W/m^3) at the end of the run, the state drawn with
    /// `road` and the contact pressure: where the asperities work the rubber at that instant.
    pub dissipation_now: Vec<f64>,
    /// The road surface at the end of the run, `(x, z)` (m).
    pub road: Vec<[f64; 2]>,
}

/// Solver statistics.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Stats {
    /// Surface elements per shortest wavelength of the run.
    pub elements_per_wavelength: usize,
    /// The resolution study of a run to `numerics.tolerance` (`solver::resolution`): per level,
    /// `[elements per shortest wavelength, mu_hys, A/A0, wall seconds]`, coarsest first; empty
    /// for a fixed resolution.
    pub levels: Vec<[f64; 4]>,
    /// Converged (macro) steps.
    pub steps: usize,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub wall_seconds: f64,
    /// Unknowns (displacements, plate, multipliers).
    pub dofs: usize,
    pub elements: usize,
    /// Numeric factorisations (LDLT or LU).
    pub factorisations: usize,
    /// The symmetric LDLT was in use at the end of the run (frictionless scales); false: the LU.
    pub symmetric_solver: bool,
    /// LDLT factorisations or solves that failed their check and were redone by the LU.
    pub solver_fallbacks: usize,
    /// Time spent in assembly (s).
    pub assembly_seconds: f64,
    /// Time spent in the sparse factorisations and solves (s).
    pub linear_seconds: f64,
    /// Of which in the numeric factorisations (s).
    pub factor_seconds: f64,
    /// Travelling-wave starts of the branch history while sliding (see `travelling_wave_history`).
    pub wave_restarts: usize,
    /// Travelling-wave starts abandoned because the next step did not converge (the run went on
    /// from the time-integrated history).
    pub wave_fallbacks: usize,
    /// Sliding (sub)steps started from the committed state instead of the travelling-wave
    /// guess, whose residual was the larger (see `transient::SUSPECT_START`).
    pub plain_starts: usize,
    /// The elastic scene was solved on the condensed contact face (`numerics.small_strain_solver =
    /// "condensed"`): `dofs` are those of the FE system it stands for, `newton_iterations` the
    /// contact iterations on the face, no sparse factorisation.
    pub condensed: bool,
    /// The periodic steady state of a small-strain sliding scene was solved directly
    /// (`solver::steady`): `steps` is 1, `newton_iterations` the contact iterations.
    pub steady_state: bool,
    /// Outer steps of the steady contact's projection method, summed over its solves (0 where
    /// the contact was solved by pivoting or Fourier division).
    pub projection_steps: usize,
    /// Relative residual sequence (`|R|_inf / (p0 h)`) of each compression ramp step.
    pub compression_residuals: Vec<Vec<f64>>,
    /// The coarse level of a fixed resolution's error estimate ([`super::resolution::solve_fixed`]);
    /// `None` where none was solved.
    #[serde(skip)]
    pub check: Option<CheckLevel>,
}

/// The coarse level that estimates a fixed resolution's error
/// ([`super::resolution::solve_fixed`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckLevel {
    /// At half the fixed surface elements per shortest wavelength.
    pub mu_hys: f64,
    /// `A/A0` of this scale and all finer ones (this scale's own on the finest).
    pub fine_contact_area_ratio: f64,
    /// The check used the finer scales' own check-level law (`numerics.check_law`), or there is
    /// no finer scale: its difference to the fixed level is the whole chain's below this scale.
    pub chained: bool,
}

/// Result of one micro run.
#[derive(Debug, Clone, Serialize)]
pub struct MicroResult {
    /// Hysteretic friction coefficient `int F_x dt / int F_z dt` over the last period.
    pub mu_hys: f64,
    /// Friction from the dissipated energy, `(W_bulk + W_fric) / (int F_z dt v)`, same window:
    /// `W_bulk` the bulk dissipation of the Maxwell branches, `W_fric = sum_steps sum_i T_i w_i`
    /// the work of the local friction law (tangential nodal force times slip; 0 on a
    /// frictionless scale). On a frictional scale the frictional work stands for the finer
    /// scales' hysteresis, so in periodic steady state `mu_energy = mu_hys` still holds (the
    /// road's work `int F_x v dt` is dissipated in the bulk or at the interface).
    pub mu_energy: f64,
    /// The frictional part `W_fric / (int F_z dt v)` of `mu_energy` (0 without a local law).
    pub mu_energy_friction: f64,
    /// Time mean of `A / A0` over the window (the compressed state for an elastic material).
    pub contact_area_ratio: f64,
    /// With a local law: time mean over the same window of
    /// `(1/L) int over the contact zone of a(p(x)) dx`, the real contact area ratio down to the
    /// finest scale (PHYSICS.md section 5); `p(x)` piecewise linear through the active nodes'
    /// local pressures, falling to 0 at the patch edges placed as for `contact_area_ratio`.
    pub fine_contact_area_ratio: Option<f64>,
    /// Quantiles of the local contact pressure `p = lambda t_x / h` (Pa) of the active nodes
    /// over every step of the homogenisation window (the compressed state for an elastic
    /// material), at the fractions [`LOCAL_PRESSURE_FRACTIONS`]: the pressures a finer scale's
    /// table must cover. Zeros when no node was in contact.
    pub local_pressure_quantiles: [f64; 5],
    /// `mu` of each sliding period.
    pub period_mu: Vec<f64>,
    /// Estimated remaining relative change of `mu_hys` and `mu_energy` with more periods.
    pub periodic_error: f64,
    /// Hold time used (s).
    pub hold_time: f64,
    /// Block height `H` (m).
    pub block_height: f64,
    pub timeseries: Vec<Sample>,
    /// Contact pressure `(x, p)` (m, Pa) at the bottom nodes at the end of the run, sorted by
    /// the current `x` (wrapped into the window); nodal force over the node spacing.
    pub pressure: Vec<(f64, f64)>,
    /// Normal gap (m) at the same nodes and in the same order as `pressure`.
    pub gap: Vec<f64>,
    pub mesh: DeformedMesh,
    pub stats: Stats,
    /// What this run knows of its own error: energy gap, periodic error, contact residuals,
    /// status and warnings (CONTRACT.md `diagnostics`; the chain adds its own parts).
    pub diagnostics: crate::results::Diagnostics,
    /// The part of `mu_hys` that the bulk dissipates at wavelengths shorter than the problem's
    /// `shortest_wavelength` (modal, the steady solver on a scale with a finer one, i.e. with a
    /// local law; `None` otherwise): what a coarser scale's own solution carries below its
    /// cut-off, which the finer scale's table counts again (PHYSICS.md section 5;
    /// docs/multiscale.md, "A corrected coupling").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sub_band_mu: Option<f64>,
    /// The drawn fields not drawn yet (`Numerics::defer_fields`): [`MicroResult::with_fields`]
    /// draws them into `mesh`.
    #[serde(skip)]
    pub pending_fields: Option<std::sync::Arc<super::steady::PendingFields>>,
}

impl MicroResult {
    /// The result with its drawn fields (`mesh`) where they were deferred
    /// (`Numerics::defer_fields`); unchanged otherwise.
    pub fn with_fields(mut self) -> MicroResult {
        if let Some(p) = self.pending_fields.take() {
            self.mesh = p.draw();
        }
        self
    }
}

/// Fractions of [`MicroResult::local_pressure_quantiles`]: minimum, 2 %, median, 98 %,
/// maximum (each active node at each step counts once: equal node spacing).
pub const LOCAL_PRESSURE_FRACTIONS: [f64; 5] = [0.0, 0.02, 0.5, 0.98, 1.0];

/// Quantiles at [`LOCAL_PRESSURE_FRACTIONS`] (nearest rank).
pub(crate) fn quantiles(mut v: Vec<f64>) -> [f64; 5] {
    if v.is_empty() {
        return [0.0; 5];
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    LOCAL_PRESSURE_FRACTIONS.map(|f| v[((f * (n - 1) as f64).round() as usize).min(n - 1)])
}

/// Why a run failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum SolverError {
    #[error("invalid micro problem: {0}")]
    Invalid(String),
    #[error(
        "Newton did not converge at {phase} step {step} (t = {time:.6e} s, s = {distance:.6e} m) after {cutbacks} cut-backs: {reason}"
    )]
    NotConverged {
        phase: Phase,
        step: usize,
        time: f64,
        distance: f64,
        cutbacks: usize,
        reason: String,
    },
    #[error("linear solver: {0}")]
    Linear(String),
    #[error("cancelled")]
    Cancelled,
}

/// A face solver's entry point (`super::condensed::solve`, `super::steady::solve`).
pub type FaceSolve =
    fn(&MicroProblem, &mut dyn FnMut(&Progress), &AtomicBool) -> Result<MicroResult, SolverError>;

/// Most unknowns of a time-stepped mesh (the full FE system is assembled and factorised).
pub const MAX_UNKNOWNS: usize = 4_000_000;

/// Most surface nodes of a face solver's mesh (condensed and steady solvers: only the face is
/// solved, `O(N log N)` per contact iteration; see `super::steady_contact::MAX_NODES`).
pub const MAX_FACE_NODES: usize = 1 << 20;

/// Largest relative change of the column count that [`face_columns`] makes to reach a
/// transform-friendly count.
const FRIENDLY_CHANGE: f64 = 0.03;

/// Whether `n` has no prime factor above 7 (a fast transform length).
fn seven_smooth(mut n: usize) -> bool {
    if n == 0 {
        return false;
    }
    for f in [2, 3, 5, 7] {
        while n.is_multiple_of(f) {
            n /= f;
        }
    }
    n == 1
}

/// Columns of a face solver's mesh for `ratio = L / lambda_min` at `e` elements per
/// wavelength: `round(ratio e)`, moved by at most [`FRIENDLY_CHANGE`] to a count with no prime
/// factor above 7. The face solvers transform the face at every contact iteration, and a
/// length with a large prime factor is transformed by Bluestein's algorithm, several times
/// slower (403 = 13 x 31 columns: 5 us, against 0.7 us for 400). Only for `e` a power of two
/// (the resolution study's levels 16, 32, ..., a fixed 16 and its check at 8): the count is
/// then `s e` with `s` the friendly count nearest `ratio`, the same relative change at every
/// such level, so that `e` and `e / 2` have exactly half the columns of each other; other `e`
/// (the convergence study's levels between the powers of two) keep `round(ratio e)`.
pub(crate) fn face_columns(ratio: f64, e: usize) -> usize {
    friendly_columns(ratio, e).unwrap_or(((ratio * e as f64).round() as usize).max(4))
}

/// The friendly count of [`face_columns`], where one lies within [`FRIENDLY_CHANGE`].
fn friendly_columns(ratio: f64, e: usize) -> Option<usize> {
    if !e.is_power_of_two() {
        return None;
    }
    // the friendly counts on either side of `ratio` (1 and the powers of two are friendly,
    // so both exist), the nearer taken
    let below = (1..=ratio.floor().max(1.0) as usize)
        .rev()
        .find(|n| seven_smooth(*n))
        .unwrap_or(1);
    let above = (ratio.ceil().max(1.0) as usize..)
        .find(|n| seven_smooth(*n))
        .unwrap_or(below);
    let nearest = if (above as f64 - ratio) < (ratio - below as f64) {
        above
    } else {
        below
    };
    let n = nearest * e;
    (n >= 4 && (n as f64 / (ratio * e as f64) - 1.0).abs() <= FRIENDLY_CHANGE).then_some(n)
}

/// The block mesh of `problem`: `nx = round(L / lambda_min * elements_per_wavelength)` (at
/// least 4) equal columns (for the face solvers moved by up to 3 % to a fast transform
/// length, [`face_columns`]), height `depth_factor * L`, graded rows; an error past
/// [`MAX_UNKNOWNS`] unknowns (time-stepped) or [`MAX_FACE_NODES`] surface nodes (`face`: the
/// condensed and steady solvers).
pub(crate) fn block_mesh(problem: &MicroProblem, face: bool) -> Result<BlockMesh, SolverError> {
    let num = &problem.numerics;
    let l = problem.profile.len();
    let ne = num.elements_per_wavelength() as f64;
    let nx = if face && !num.exact_columns {
        face_columns(
            l / problem.shortest_wavelength,
            num.elements_per_wavelength(),
        )
    } else {
        ((l / problem.shortest_wavelength * ne).round() as usize).max(4)
    };
    let too_large = |what: String| {
        SolverError::Invalid(format!(
            "{what}: the window {l} m against the shortest wavelength {} m at {} elements per \
             wavelength is too fine (shorten surface.window, add scales.cutoffs, lengthen \
             scales.shortest_wavelength or relax numerics.tolerance)",
            problem.shortest_wavelength,
            num.elements_per_wavelength()
        ))
    };
    if face && nx > MAX_FACE_NODES {
        return Err(too_large(format!(
            "{nx} surface nodes, more than the {MAX_FACE_NODES} the face solvers hold"
        )));
    }
    if !face && 2 * nx > MAX_UNKNOWNS {
        return Err(too_large(format!("{nx} surface nodes")));
    }
    let mesh = BlockMesh::new(l, num.depth_factor() * l, nx, num.grading());
    if !face && mesh.unknowns() > MAX_UNKNOWNS {
        return Err(too_large(format!(
            "mesh of {} x {} elements, more than {MAX_UNKNOWNS} unknowns for the time-stepped \
             solver",
            mesh.nx, mesh.ny
        )));
    }
    Ok(mesh)
}

impl DeformedMesh {
    /// No block: the result of a run whose fields nobody draws
    /// ([`super::Numerics::skip_fields`]).
    pub(crate) fn empty() -> DeformedMesh {
        DeformedMesh {
            nx: 0,
            ny: 0,
            nodes: Vec::new(),
            reference: Vec::new(),
            quads: Vec::new(),
            dissipation: Vec::new(),
            dissipation_now: Vec::new(),
            road: Vec::new(),
        }
    }

    /// The block `mesh` (bottom face at height `y0`) displaced by `displacement(i, j)` of node
    /// column `i = 0 ..= nx` (the last one the first's periodic copy), row `j`, with the road
    /// shifted by `s`, with the period-mean and the instantaneous dissipation densities.
    pub(crate) fn build(
        mesh: &BlockMesh,
        y0: f64,
        road: &Road,
        s: f64,
        displacement: impl Fn(usize, usize) -> [f64; 2],
        dissipation: Vec<f64>,
        dissipation_now: Vec<f64>,
    ) -> DeformedMesh {
        let (nx, ny) = (mesh.nx, mesh.ny);
        let h = mesh.h();
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
        let mut reference = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                let u = displacement(i, j);
                let xr = [i as f64 * h, y0 + mesh.ys[j]];
                reference.push(xr);
                nodes.push([xr[0] + u[0], xr[1] + u[1]]);
            }
        }
        let mut quads = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let n = |i: usize, j: usize| j * (nx + 1) + i;
                quads.push([n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)]);
            }
        }
        let l = mesh.length;
        let nr = 4 * nx;
        let road = (0..=nr)
            .map(|k| {
                let x = k as f64 * l / nr as f64;
                [x, road.eval(x - s).0]
            })
            .collect();
        DeformedMesh {
            nx,
            ny,
            nodes,
            reference,
            quads,
            dissipation,
            dissipation_now,
            road,
        }
    }
}

/// Sliding time steps per period (window) of `problem`, at least 4, and the step `dt` (s):
/// `steps_per_wavelength` per shortest wavelength. The compression ramp's default duration is
/// `ramp_steps` such steps.
pub(crate) fn sliding_step(problem: &MicroProblem, length: f64) -> (usize, f64) {
    let num = &problem.numerics;
    let per_period = ((length / problem.shortest_wavelength * num.steps_per_wavelength() as f64)
        .round() as usize)
        .max(4);
    (per_period, length / (problem.velocity * per_period as f64))
}

/// What the face solvers ([`super::condensed`], [`super::steady`]) set up before their contact
/// solve: the validated problem's block mesh and its sizes, the material at the scene
/// temperature, the road, the reference abscissae of the bottom nodes and the total load.
pub(crate) struct FaceSetup {
    pub start: std::time::Instant,
    pub mesh: BlockMesh,
    /// Node columns, element rows, window length (m), node spacing (m).
    pub nx: usize,
    pub ny: usize,
    pub l: f64,
    pub h: f64,
    /// The material with its relaxation times shifted to the scene temperature.
    pub material: Material,
    pub road: Road,
    /// Reference abscissae `i h` of the bottom nodes (m).
    pub xs: Vec<f64>,
    /// `p0 L` (N/m).
    pub load: f64,
}

impl FaceSetup {
    /// Validates `problem` and builds its mesh (the clock starts here).
    pub fn new(problem: &MicroProblem) -> Result<FaceSetup, SolverError> {
        let start = std::time::Instant::now();
        problem.validate().map_err(SolverError::Invalid)?;
        let mesh = block_mesh(problem, true)?;
        let (nx, ny, l) = (mesh.nx, mesh.ny, mesh.length);
        let h = mesh.h();
        Ok(FaceSetup {
            start,
            nx,
            ny,
            l,
            h,
            material: problem.material.at_temperature(problem.temperature),
            road: Road::new(&problem.profile),
            xs: (0..nx).map(|i| i as f64 * h).collect(),
            load: problem.pressure * l,
            mesh,
        })
    }
}

impl SolverError {
    /// A contact iteration's failure in `phase` step `step` at time `time`: `Cancelled` when
    /// `cancel` is set (the iteration stopped for it), otherwise `NotConverged` with `reason`.
    pub(crate) fn face_failure(
        cancel: &AtomicBool,
        phase: Phase,
        step: usize,
        time: f64,
        reason: String,
    ) -> SolverError {
        if cancel.load(Ordering::Relaxed) {
            SolverError::Cancelled
        } else {
            SolverError::NotConverged {
                phase,
                step,
                time,
                distance: 0.0,
                cutbacks: 0,
                reason,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Friendly column counts: the default scene's continued windows (ratio 25.2) get 400 and
    /// 200 instead of 403 and 202; counts already friendly are kept, and so is every count of
    /// an `e` that is not a power of two; every count is within 3 % of the asked one, and
    /// halving the elements halves a friendly count exactly.
    #[test]
    fn face_columns_are_transform_friendly_and_halve_exactly() {
        assert_eq!(face_columns(25.2, 16), 400);
        assert_eq!(face_columns(25.2, 8), 200);
        assert_eq!(face_columns(4.0, 16), 64);
        assert_eq!(face_columns(2000.0, 16), 32000);
        assert_eq!(face_columns(8.0, 12), 96);
        assert_eq!(face_columns(25.2, 12), 302);
        for i in 0..2000 {
            let ratio = 1.0 + i as f64 * 0.137;
            for e in [4usize, 6, 8, 12, 16, 32, 64] {
                let n = face_columns(ratio, e);
                let asked = ratio * e as f64;
                let plain = (asked.round() as usize).max(4);
                assert!(
                    n == plain || (n as f64 / asked - 1.0).abs() <= FRIENDLY_CHANGE,
                    "{ratio} x {e}: {n}"
                );
                // a fixed resolution and its check take the same branch (the same `base`)
                if e.is_multiple_of(2) && e >= 8 {
                    let (f, h) = (friendly_columns(ratio, e), friendly_columns(ratio, e / 2));
                    if let (Some(f), Some(h)) = (f, h) {
                        assert_eq!(f, 2 * h, "{ratio} x {e}");
                    }
                    if ratio * e as f64 >= 16.0 {
                        assert_eq!(f.is_some(), h.is_some(), "{ratio} x {e}");
                    }
                }
                if friendly_columns(ratio, e).is_some() {
                    assert!(seven_smooth(n), "{ratio} x {e}: {n}");
                }
            }
        }
        assert!(seven_smooth(400) && seven_smooth(405) && !seven_smooth(403));
        assert!(!seven_smooth(202) && !seven_smooth(0));
    }
}
