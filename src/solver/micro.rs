//! The micro problem (PHYSICS.md section 4): loading, time stepping, Newton, homogenisation.
//!
//! Loading, in three phases:
//! 1. compression ramp: the block starts with its flat bottom touching the highest road point at
//!    a node (so the block never floats: one active contact node and the rigid plate with
//!    `u_x = 0` on top make the system non-singular), the plate force rises linearly from 0 to
//!    `F_z = p0 L` in `ramp_steps` steps over `ramp_time`;
//! 2. hold at `p0` for `hold_time` (viscoelastic materials only), with time steps doubling from
//!    the sliding step, so the relaxation of slow branches costs a few dozen steps;
//! 3. sliding (viscoelastic only): the road moves by `s(t) = v t` in equal steps,
//!    `steps_per_wavelength` per shortest wavelength, over whole windows (periods). The branch
//!    history starts from the travelling wave of the hold's strain pattern
//!    (`Solver::travelling_wave_history`): branches with `tau_i >>` one period act as springs
//!    about the period mean of their driver, whose own relaxation would otherwise take
//!    thousands of periods; it is re-started from the current pattern after every period
//!    whose means still move by more than `10 periodic_tolerance`. After each period `k` the
//!    period means `mu_k = int F_x dt / int F_z dt` and `mu_E,k` (dissipation) are compared;
//!    sliding stops when the geometric (Aitken) estimate of the remaining change of both,
//!    `|q_k - q_(k-1)| / (1 - r)`, `r = |q_k - q_(k-1)| / |q_(k-1) - q_(k-2)|`, is below
//!    `periodic_tolerance max(|mu_k|, |mu_E,k|)`, or after `sliding_periods` periods. (Both:
//!    `mu_hys` alone can look periodic while slow branches still relax and dissipate; then
//!    `mu_energy` still moves.)
//!
//! Homogenisation over the last period (trapezoidal rule in time):
//! `mu_hys = int F_x dt / int F_z dt`, `mu_energy = W_diss / (int F_z dt * v)` with
//! `W_diss = int int D dV dt` the bulk dissipation of the Maxwell branches, and the time mean of
//! `A/A0`. An elastic material on a frictionless scale needs no sliding:
//! `mu_hys = mu_energy = 0` exactly, and `A/A0` is that of the compressed state. With a local
//! friction law (`MicroProblem::local_law`, the coarser scales) the block always slides, the
//! horizontal force includes the tangential nodal forces, and `mu_energy` adds the frictional
//! work to the bulk dissipation.
//!
//! Each step is solved by Newton on displacements, plate dof and contact multipliers together
//! (finite strain: with the element pressures of the Q1/P0 element as condensed unknowns of their
//! own, `element::residual_tangent_mixed`, so that the nearly incompressible Newton is not
//! steered by the `K (J - 1)` of a trial state),
//! with backtracking (halving along the last step when the residual grew, up to 4 times, or up
//! to 8 times when an element inverted: a NaN residual entry counts as an infinite residual) and
//! cut-back (halving the step, up to `max_cutbacks` times) when Newton fails.

use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;

use super::constitutive::{MatStep, NC as NC_STATE};
use super::contact::{
    NodeTerms, contact_integral, contact_length, friction_terms, node_terms, node_terms_linear,
};
use super::element::{
    Geo, element_dissipation, mean_dilatation, residual, residual_tangent, residual_tangent_mixed,
};
use super::law::LocalLaw;
use super::linsolve::LinearSolver;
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
    /// The elastic scene was solved on the condensed contact face (`numerics.small_strain_solver =
    /// "condensed"`): `dofs` are those of the FE system it stands for, `newton_iterations` the
    /// contact iterations on the face, no sparse factorisation.
    pub condensed: bool,
    /// The periodic steady state of a small-strain sliding scene was solved directly
    /// (`solver::steady`): `steps` is 1, `newton_iterations` the contact iterations.
    pub steady_state: bool,
    /// Relative residual sequence (`|R|_inf / (p0 h)`) of each compression ramp step.
    pub compression_residuals: Vec<Vec<f64>>,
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

/// Newton iterations after which a (sub)step whose residual has grown to
/// [`DIVERGENCE_FACTOR`] times the smallest one it reached is abandoned (cut back) instead of
/// spending the rest of its budget: a semi-smooth iteration that is finding its contact set may
/// grow its residual for a few iterations (seen up to 10 times), but one that sits 100 times
/// above its best after 10 iterations has lost the solution (elements close to inversion,
/// residuals of 1e3 `p0 h`) and never converged in the runs that were traced (the sliding start
/// at 1 m/s on the default scene: 27 such (sub)steps, each spending the whole 50 iterations).
const DIVERGENCE_ITERATIONS: usize = 10;

/// See [`DIVERGENCE_ITERATIONS`].
const DIVERGENCE_FACTOR: f64 = 100.0;

/// Step limit of Newton: an update whose largest nodal displacement component exceeds
/// `MAX_UPDATE` times the surface element width `h` is scaled down (displacements, plate dof and
/// multipliers together, so the direction is Newton's) to that size. Far from equilibrium the
/// full semi-smooth step moves the contact of many nodes at once and overshoots: the first
/// sliding step after a travelling-wave start of a compound much stiffer at the sliding frequency
/// than relaxed (residual of the order of the load) diverged at every sub-step down to 1/64 of
/// the step, at 1 m/s a quarter of a run's Newton iterations. Near the solution the updates are
/// orders of magnitude below `h`, so the converged state and the quadratic convergence are
/// untouched. With a quarter of an element the 1 MPa, 1 m/s run of the default scene needs no
/// cut-back (26 before) and 1262 instead of 1680 iterations; the 0.2 MPa, 1 cm/s run is unchanged
/// (591 iterations).
const MAX_UPDATE: f64 = 0.25;

enum NewtonFail {
    Cancelled,
    Failed(String),
}

/// Converged-state observables.
struct Obs {
    fx: f64,
    fz: f64,
    area: f64,
    /// `(1/L) int a(p(x)) dx` of the local law (0 without one).
    fine_area: f64,
    /// Local pressures `p = lambda t_x / h` (Pa) of the active nodes.
    pressures: Vec<f64>,
}

struct Solver<'a> {
    mesh: BlockMesh,
    road: Road,
    geo: Vec<Geo>,
    edofs: Vec<[Option<usize>; 8]>,
    base: MatStep,
    e_ref: f64,
    y0: f64,
    fref: f64,
    /// Largest element internal nodal force of the last assembly (N/m).
    fint_max: f64,
    /// Round-off level of the residual (N/m), see [`Solver::newton`].
    floor: f64,
    lu: LinearSolver,
    /// Longest relaxation time of the unlumped spectrum at the scene temperature (s).
    tau_max: f64,
    x: Vec<f64>,
    hist: Vec<f64>,
    time: f64,
    s: f64,
    tol: f64,
    max_it: usize,
    max_cut: usize,
    stats: Stats,
    cancel: &'a AtomicBool,
    reuse: bool,
    /// Active set of the last converged state.
    committed_active: Option<Vec<bool>>,
    /// Last converged load increment of the compression ramp: (solution change, plate force
    /// change (N/m)), for the secant predictor of the next load step.
    load_increment: Option<(Vec<f64>, f64)>,
    /// Active set of the current factorisation (`None`: no valid factorisation).
    lu_active: Option<Vec<bool>>,
    /// Node columns (modulo `nx`) by which the sliding predictor has shifted the state since the
    /// current factorisation: its tangent is then applied in the shifted numbering (see
    /// [`Solver::stale_solve`]).
    lu_shift: usize,
    r: Vec<f64>,
    vals: Vec<f64>,
    /// Small-strain model on a frictionless scale: the contact is linearised with it (vertical
    /// gap at the reference node position, vertical force; [`node_terms_linear`]), so the whole
    /// model is the linear theory of the exact solutions. Otherwise the normal gap to the road at
    /// the current position ([`node_terms`]).
    linear_contact: bool,
    /// Finite strain: the element pressures (Pa) of the mixed Newton (`residual_tangent_mixed`),
    /// started from the committed state of each (sub)step and updated linearly by each Newton
    /// update; `None` in small strain (linear volumetric response: nothing to gain).
    p_el: Option<Vec<f64>>,
    /// The local friction law and its per-step state (coarser scales only).
    fric: Option<Friction>,
}

/// State of the frictional contact ([`super::contact::friction_terms`]).
struct Friction {
    law: Arc<LocalLaw>,
    /// `eps / dt` of the slip regularisation: `slip_regularisation * v` (m/s).
    eps_rate: f64,
    /// Bottom-node displacements `(u_x, u_y)` of the last committed state.
    committed: Vec<f64>,
    /// Road advance `s - s^n` of the current (sub)step (m).
    ds: f64,
    /// Regularisation slip `eps_rate * dt` of the current (sub)step (m).
    eps: f64,
    /// Tangential force `T` (N/m) of each bottom node at the last committed state.
    force: Vec<f64>,
    /// Frictional work `sum_i T_i w_i` (J/m) of the current macro step (over its sub-steps).
    step_work: f64,
}

/// The block mesh of `problem`: `nx = round(L / lambda_min * elements_per_wavelength)` (at
/// least 4) equal columns, height `depth_factor * L`, graded rows; an error past 4 million
/// unknowns.
pub(crate) fn block_mesh(problem: &MicroProblem) -> Result<BlockMesh, SolverError> {
    let num = &problem.numerics;
    let l = problem.profile.len();
    let ne = num.elements_per_wavelength() as f64;
    let nx = ((l / problem.shortest_wavelength * ne).round() as usize).max(4);
    let mesh = BlockMesh::new(l, num.depth_factor() * l, nx, num.grading());
    if mesh.unknowns() > 4_000_000 {
        return Err(SolverError::Invalid(format!(
            "mesh of {} x {} elements is too large (window {l} m against shortest wavelength {} m)",
            mesh.nx, mesh.ny, problem.shortest_wavelength
        )));
    }
    Ok(mesh)
}

impl<'a> Solver<'a> {
    fn new(problem: &MicroProblem, cancel: &'a AtomicBool) -> Result<Solver<'a>, SolverError> {
        let num = &problem.numerics;
        let shifted = problem.material.at_temperature(problem.temperature);
        let tau_max = shifted
            .branches
            .iter()
            .filter(|b| b.shear_modulus > 0.0)
            .map(|b| b.relaxation_time)
            .fold(0.0, f64::max);
        let mesh = block_mesh(problem)?;
        let (l, nx) = (mesh.length, mesh.nx);
        let material = if num.lump_spectrum() {
            let v = problem.velocity;
            let omega_max = std::f64::consts::PI * v * nx as f64 / l;
            let omega_min = 2.0 * std::f64::consts::PI * v / l;
            shifted.lumped(0.01 / omega_max, 1000.0 / omega_min)
        } else {
            shifted
        };
        let road = Road::new(&problem.profile);
        let h = mesh.h();
        let y0 = road.max_at((0..nx).map(|i| i as f64 * h));
        let mut geo = Vec::with_capacity(mesh.ny);
        for j in 0..mesh.ny {
            geo.push(
                Geo::new(&mesh.row_corners(j))
                    .ok_or_else(|| SolverError::Invalid(format!("degenerate element row {j}")))?,
            );
        }
        let mut edofs = Vec::with_capacity(mesh.elements());
        for j in 0..mesh.ny {
            for i in 0..nx {
                edofs.push(mesh.element_dofs(i, j));
            }
        }
        let base = MatStep::new(num.model, &material, f64::INFINITY);
        let gg = material.glassy_shear_modulus();
        let k = material.bulk_modulus;
        let e_ref = 4.0 * gg * (3.0 * k + gg) / (3.0 * k + 4.0 * gg);
        let floor = 8.0 * f64::EPSILON * (k + e_ref) * (h + l * road.max_slope());
        let n = mesh.unknowns();
        let mut pairs = Vec::new();
        for d in &edofs {
            for a in d.iter().flatten() {
                for b in d.iter().flatten() {
                    pairs.push((*a, *b));
                }
            }
        }
        for i in 0..nx {
            let (dx, dy, cm) = (2 * i, 2 * i + 1, mesh.first_multiplier() + i);
            pairs.extend_from_slice(&[
                (dx, dx),
                (dx, dy),
                (dy, dx),
                (dy, dy),
                (dx, cm),
                (dy, cm),
                (cm, dx),
                (cm, dy),
                (cm, cm),
            ]);
        }
        // Frictionless: the tangent is symmetric (the element tangents are; the contact rows are
        // assembled in symmetric form), factorised by LDLT with the node-grouped ordering.
        let symmetric = problem.local_law.is_none();
        let mut group = vec![usize::MAX; n];
        for (k, g) in group.iter_mut().enumerate().take(mesh.plate_dof()) {
            *g = k / 2;
        }
        for i in 0..nx {
            group[mesh.first_multiplier() + i] = i;
        }
        let last = [mesh.plate_dof()];
        let lu = LinearSolver::new(n, &pairs, symmetric.then_some((&group[..], &last[..])))
            .map_err(SolverError::Linear)?;
        let nh = mesh.elements() * 4 * base.nstate();
        Ok(Solver {
            road,
            geo,
            tau_max,
            base,
            e_ref,
            y0,
            fref: problem.pressure * h,
            fint_max: 0.0,
            floor,
            lu,
            x: vec![0.0; n],
            hist: vec![0.0; nh],
            time: 0.0,
            s: 0.0,
            tol: num.newton_tolerance(),
            max_it: num.max_newton_iterations(),
            max_cut: num.max_cutbacks(),
            stats: Stats {
                dofs: n,
                elements: mesh.elements(),
                ..Stats::default()
            },
            cancel,
            reuse: num.jacobian_reuse(),
            lu_active: None,
            lu_shift: 0,
            committed_active: None,
            load_increment: None,
            r: vec![0.0; n],
            vals: Vec::with_capacity(pairs.len()),
            p_el: None,
            linear_contact: num.model == super::numerics::Model::SmallStrain
                && problem.local_law.is_none(),
            fric: problem.local_law.as_ref().map(|law| Friction {
                law: law.clone(),
                eps_rate: law.slip_regularisation * problem.velocity,
                committed: vec![0.0; 2 * nx],
                ds: 0.0,
                eps: 1.0,
                force: vec![0.0; nx],
                step_work: 0.0,
            }),
            edofs,
            mesh,
        })
    }

    fn elem_u(&self, x: &[f64], e: usize) -> [f64; 8] {
        let mut u = [0.0; 8];
        for (k, d) in self.edofs[e].iter().enumerate() {
            if let Some(d) = d {
                u[k] = x[*d];
            }
        }
        u
    }

    /// Current position of bottom node `i`.
    fn node_pos(&self, x: &[f64], i: usize) -> (f64, f64) {
        (i as f64 * self.mesh.h() + x[2 * i], self.y0 + x[2 * i + 1])
    }

    /// The contact terms of bottom node `i` at `x`, road shift `s`, and the abscissa the gap is
    /// measured at: the current position (normal gap to the road), or with
    /// [`Solver::linear_contact`] the reference position (vertical gap, [`node_terms_linear`]).
    fn contact_terms(&self, x: &[f64], i: usize, s: f64) -> (f64, NodeTerms) {
        let (px, py) = self.node_pos(x, i);
        let mu = x[self.mesh.first_multiplier() + i];
        if self.linear_contact {
            let xr = i as f64 * self.mesh.h();
            (xr, node_terms_linear(&self.road, xr, py, mu, s, self.e_ref))
        } else {
            (px, node_terms(&self.road, px, py, mu, s, self.e_ref))
        }
    }

    /// Residual (into `self.r`) and, with `tangent`, matrix values (into `self.vals`) at `x` for
    /// the step with factors `m`, road shift `s`, plate force `load` (N/m). Returns the active
    /// set.
    fn assemble(&mut self, x: &[f64], m: &MatStep, s: f64, load: f64, tangent: bool) -> Vec<bool> {
        let mut r = std::mem::take(&mut self.r);
        let mut vals = std::mem::take(&mut self.vals);
        r.iter_mut().for_each(|v| *v = 0.0);
        vals.clear();
        let mut fint = 0.0f64;
        let hn = 4 * m.nstate();
        let nx = self.mesh.nx;
        for e in 0..self.edofs.len() {
            let u = self.elem_u(x, e);
            let geo = &self.geo[e / nx];
            let hist = &self.hist[e * hn..(e + 1) * hn];
            let d = &self.edofs[e];
            if tangent {
                let (f, k) = match &self.p_el {
                    Some(p) => residual_tangent_mixed(geo, m, &u, hist, p[e]),
                    None => residual_tangent(geo, m, &u, hist),
                };
                fint = f.iter().fold(fint, |a, b| a.max(b.abs()));
                for a in 0..8 {
                    if let Some(da) = d[a] {
                        r[da] += f[a];
                        for b in 0..8 {
                            if d[b].is_some() {
                                vals.push(k[a][b]);
                            }
                        }
                    }
                }
            } else {
                let f = residual(geo, m, &u, hist, None);
                fint = f.iter().fold(fint, |a, b| a.max(b.abs()));
                for a in 0..8 {
                    if let Some(da) = d[a] {
                        r[da] += f[a];
                    }
                }
            }
        }
        r[self.mesh.plate_dof()] += load;
        let c0 = self.mesh.first_multiplier();
        let mut active = vec![false; nx];
        for (i, act) in active.iter_mut().enumerate() {
            let (px, py) = self.node_pos(x, i);
            let (_, mut t) = self.contact_terms(x, i, s);
            if let Some(fr) = &self.fric {
                let xn = [
                    i as f64 * self.mesh.h() + fr.committed[2 * i],
                    self.y0 + fr.committed[2 * i + 1],
                ];
                let f = friction_terms(
                    &fr.law,
                    &t,
                    [px, py],
                    xn,
                    fr.ds,
                    fr.eps,
                    self.mesh.h(),
                    self.e_ref,
                );
                for a in 0..2 {
                    t.r[a] += f.r[a];
                    t.k_um[a] += f.k_um[a];
                    for b in 0..2 {
                        t.k_uu[a][b] += f.k_uu[a][b];
                    }
                }
            }
            if self.fric.is_none() {
                // Symmetric form of the frictionless contact rows: the complementarity row
                // negated (then `d C / d x = d r / d mu`), and an inactive node's multiplier
                // row `-E_ref mu` decoupled: its Newton update is `mu -> 0` whatever `x` does,
                // so its force `-lambda n` (linear in `mu`) and that column are dropped from
                // the force rows, which gives the same Newton step.
                t.rc = -t.rc;
                t.k_mu = [-t.k_mu[0], -t.k_mu[1]];
                t.k_mm = -t.k_mm;
                if !t.active {
                    t.r = [0.0, 0.0];
                    t.k_um = [0.0, 0.0];
                }
            }
            r[2 * i] += t.r[0];
            r[2 * i + 1] += t.r[1];
            r[c0 + i] += t.rc;
            *act = t.active;
            if tangent {
                vals.extend_from_slice(&[
                    t.k_uu[0][0],
                    t.k_uu[0][1],
                    t.k_uu[1][0],
                    t.k_uu[1][1],
                    t.k_um[0],
                    t.k_um[1],
                    t.k_mu[0],
                    t.k_mu[1],
                    t.k_mm,
                ]);
            }
        }
        self.r = r;
        self.vals = vals;
        self.fint_max = fint;
        active
    }

    /// Newton for one (sub)step; on success `self.x` holds the solution. Returns the relative
    /// residual sequence (`|R|_inf / (p0 h)`).
    ///
    /// Convergence, with the active set unchanged over the last iteration, when
    /// * `|R|_inf <= max(tol * max(p0 h, f_int), R_floor)`: `f_int` is the largest internal
    ///   nodal force of an element (the force scale of the step: local pressures on a rough road
    ///   reach many times `p0`), `R_floor = 8 eps (K + E_ref) (h + L s_max)` the round-off level
    ///   of the residual (an `eps` relative error of a node position moves the contact row by
    ///   `E_ref eps L s_max`, the volumetric stress of an element by `K eps`), so that a tolerance
    ///   below what double precision resolves (low `p0`, stiff `K`) cannot stall the run; or
    /// * the residual stagnates at round-off: `|R|_inf <= 1000` times that tolerance while the
    ///   last update was below `1e-10` of the displacements.
    ///
    /// With Jacobian reuse the last factorisation is kept (across iterations and steps) while it
    /// contracts the residual by at least 10x per iteration and the active set is the one it was
    /// factorised with; otherwise (and always without reuse) the exact tangent is refactorised,
    /// which makes the iteration quadratic.
    ///
    /// Divergence: see [`DIVERGENCE_ITERATIONS`].
    ///
    /// Semi-smooth steps: an iteration that changes the contact active set is accepted as it is
    /// (no backtracking: the residual of the complementarity function is not smooth across the
    /// change, and the full step is the one that predicts the new active set). The iteration
    /// budget `max_newton_iterations` counts the iterations since the last active-set change, so
    /// that a contact zone that grows node by node over a load step is not cut back while each
    /// active set converges quadratically; at most `2 max_newton_iterations` in all.
    fn newton(&mut self, m: &MatStep, s: f64, load: f64) -> Result<Vec<f64>, NewtonFail> {
        let mut x = self.x.clone();
        let mut trace = Vec::new();
        // the active set of the last converged state: a start that is already converged with
        // the same contact set is accepted after one assembly
        let mut prev_active: Option<Vec<bool>> = self.committed_active.clone();
        let mut prev: Option<(Vec<f64>, Vec<f64>, f64, bool)> = None; // (x, dx, |r|_2, fresh)
        // mixed Newton (finite strain): (pressures used at the last point, displacement
        // pressures there, their linear change along dx)
        let mut p_prev: Option<(Vec<f64>, Vec<f64>, Vec<f64>)> = None;
        let mut backtracks = 0;
        let mut last = f64::NAN;
        // smallest relative residual of the iteration so far (divergence test)
        let mut best = f64::INFINITY;
        let mut stale = 0usize;
        let mut last_dx = f64::INFINITY;
        let mut force_fresh = !self.reuse;
        let mut settled = 0usize;
        let mut total = 0usize;
        loop {
            if settled >= self.max_it || total >= 2 * self.max_it {
                break;
            }
            total += 1;
            if self.cancel.load(Ordering::Relaxed) {
                return Err(NewtonFail::Cancelled);
            }
            let ta = Instant::now();
            let mut fresh = force_fresh || self.lu_active.is_none() || stale >= 6;
            let mut active = self.assemble(&x, m, s, load, fresh);
            if !fresh && !self.lu_matches(&active) {
                fresh = true;
                active = self.assemble(&x, m, s, load, true);
            }
            self.stats.assembly_seconds += ta.elapsed().as_secs_f64();
            // `f64::max` drops a NaN: an inverted element (`J <= 0`, a NaN stress in finite
            // strain) must count as an infinite residual, so that the backtracking below pulls
            // the iterate back towards `J > 0` instead of factorising a NaN tangent
            let ninf = self.r.iter().fold(0.0f64, |a, b| {
                if b.is_nan() {
                    f64::INFINITY
                } else {
                    a.max(b.abs())
                }
            });
            let n2 = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
            let same = prev_active.as_ref() == Some(&active);
            let grew = !ninf.is_finite() || prev.as_ref().is_some_and(|p| n2 > p.2);
            if grew && let Some((xp, dx, _, was_fresh)) = &prev {
                if !*was_fresh {
                    // a stale Jacobian overshot: redo the step from the last point, fresh
                    x = xp.clone();
                    if let (Some(p), Some((p0, _, _))) = (&mut self.p_el, &p_prev) {
                        p.copy_from_slice(p0);
                    }
                    prev = None;
                    force_fresh = true;
                    continue;
                }
                // a grown residual: up to 4 halvings; an inverted element: up to 8 (the
                // iterate is pulled back until every element has `J > 0` again)
                if (same && backtracks < 4) || (!ninf.is_finite() && backtracks < 8) {
                    backtracks += 1;
                    let a = 0.5f64.powi(backtracks);
                    x = xp.iter().zip(dx).map(|(p, d)| p + a * d).collect();
                    if let (Some(p), Some((_, b, sl))) = (&mut self.p_el, &p_prev) {
                        for ((p, b), sl) in p.iter_mut().zip(b).zip(sl) {
                            *p = b + a * sl;
                        }
                    }
                    continue;
                }
            }
            if !ninf.is_finite() {
                return Err(NewtonFail::Failed(
                    "non-finite residual (an inverted element, J <= 0)".into(),
                ));
            }
            let ratio = ninf / self.fref / last;
            last = ninf / self.fref;
            best = best.min(last);
            if total >= DIVERGENCE_ITERATIONS && last > DIVERGENCE_FACTOR * best {
                self.lu_active = None;
                return Err(NewtonFail::Failed(format!(
                    "diverging: relative residual {last:.3e} after {total} iterations, {:.0} times \
                     the smallest one seen ({best:.3e})",
                    last / best
                )));
            }
            trace.push(last);
            self.stats.newton_iterations += 1;
            settled = if same { settled + 1 } else { 0 };
            let tol_abs = (self.tol * self.fref.max(self.fint_max)).max(self.floor);
            let stagnated = ninf <= 1e3 * tol_abs && last_dx <= 1e-10;
            if (ninf <= tol_abs || stagnated) && same {
                self.x = x;
                self.committed_active = Some(active);
                return Ok(trace);
            }
            if !fresh && ratio > 0.1 && self.reuse {
                // slow contraction: refactorise here
                active = self.assemble(&x, m, s, load, true);
                fresh = true;
            }
            backtracks = 0;
            let mut dx: Vec<f64> = self.r.iter().map(|v| -v).collect();
            let tl = Instant::now();
            let solved = if fresh {
                let vals = std::mem::take(&mut self.vals);
                let tf = Instant::now();
                let f = self.lu.factor(&vals);
                self.stats.factor_seconds += tf.elapsed().as_secs_f64();
                self.vals = vals;
                self.lu_active = f.is_ok().then(|| active.clone());
                self.lu_shift = 0;
                f.and_then(|_| self.lu.solve(&mut dx))
            } else {
                self.stale_solve(&mut dx)
            };
            self.stats.linear_seconds += tl.elapsed().as_secs_f64();
            solved.map_err(NewtonFail::Failed)?;
            if fresh {
                self.stats.factorisations += 1;
                stale = 0;
            } else {
                stale += 1;
            }
            if dx.iter().any(|v| !v.is_finite()) {
                self.lu_active = None;
                return Err(NewtonFail::Failed(
                    "singular tangent (non-finite update)".into(),
                ));
            }
            let nu = self.mesh.first_multiplier();
            let umax = x[..nu].iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let dmax = dx[..nu].iter().fold(0.0f64, |a, b| a.max(b.abs()));
            last_dx = dmax / umax.max(1e-300);
            // step limit (see [`MAX_UPDATE`])
            let lim = MAX_UPDATE * self.mesh.h();
            if dmax > lim {
                let sc = lim / dmax;
                for d in dx.iter_mut() {
                    *d *= sc;
                }
            }
            let xn: Vec<f64> = x.iter().zip(&dx).map(|(a, b)| a + b).collect();
            if let Some(used) = self.p_el.take() {
                // the condensed pressure update p <- K (theta_bar - 1) + K D theta_bar dx
                let (b, sl) = self.element_pressures(&x, Some(&dx));
                self.p_el = Some(b.iter().zip(&sl).map(|(b, s)| b + s).collect());
                p_prev = Some((used, b, sl));
            }
            prev = Some((x, dx, n2, fresh));
            x = xn;
            prev_active = Some(active);
            force_fresh = !self.reuse;
        }
        self.lu_active = None;
        Err(NewtonFail::Failed(format!(
            "{total} iterations ({settled} with a settled contact set), relative residual {last:.3e}"
        )))
    }

    /// The dof a value of dof `d` moves to when the state is shifted by `k` node columns along
    /// `x` (periodic): displacements and multipliers of column `i` go to column `i + k`, the
    /// plate dof stays.
    fn shifted_dof(&self, d: usize, k: usize) -> usize {
        let nx = self.mesh.nx;
        let c0 = self.mesh.first_multiplier();
        if d < self.mesh.plate_dof() {
            let (node, c) = (d / 2, d % 2);
            let (j, i) = (node / nx, node % nx);
            2 * (j * nx + (i + k) % nx) + c
        } else if d >= c0 {
            c0 + (d - c0 + k) % nx
        } else {
            d
        }
    }

    /// Whether the current factorisation was made with the contact active set `active` (in the
    /// current, possibly shifted, numbering).
    fn lu_matches(&self, active: &[bool]) -> bool {
        let nx = self.mesh.nx;
        self.lu_active.as_ref().is_some_and(|a| {
            a.len() == active.len() && (0..nx).all(|i| a[i] == active[(i + self.lu_shift) % nx])
        })
    }

    /// Solves with the current (stale) factorisation. In steady sliding every field is a wave
    /// travelling with the road, so after the predictor has shifted the state by `k` whole node
    /// columns the tangent is the factorised one `A` with its unknowns renumbered by the shift
    /// `sigma`: `B[sigma a][sigma b] = A[a][b]`. `B y = r` is then `A z = q` with
    /// `q_a = r_(sigma a)` and `y_(sigma b) = z_b`, so the factorisation serves the shifted
    /// state as well as the state it was made at (the mesh is uniform and periodic along `x`,
    /// so the renumbering maps the sparsity pattern onto itself).
    fn stale_solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        let k = self.lu_shift;
        if k == 0 {
            return self.lu.solve(rhs);
        }
        let n = rhs.len();
        let map: Vec<usize> = (0..n).map(|d| self.shifted_dof(d, k)).collect();
        let mut q: Vec<f64> = map.iter().map(|&m| rhs[m]).collect();
        self.lu.solve(&mut q)?;
        for (z, &m) in q.iter().zip(&map) {
            rhs[m] = *z;
        }
        Ok(())
    }

    /// Element pressures `K (theta_bar - 1)` at `x` (finite strain), and with `dx` the linear
    /// change `K D theta_bar dx` of each (the mixed Newton's pressure update).
    fn element_pressures(&self, x: &[f64], dx: Option<&[f64]>) -> (Vec<f64>, Vec<f64>) {
        let k = self.base.k;
        let nx = self.mesh.nx;
        let mut base = Vec::with_capacity(self.edofs.len());
        let mut slope = Vec::with_capacity(if dx.is_some() { self.edofs.len() } else { 0 });
        for e in 0..self.edofs.len() {
            let geo = &self.geo[e / nx];
            let u = self.elem_u(x, e);
            let (t, _) = mean_dilatation(geo, &u, None);
            base.push(k * (t - 1.0));
            if let Some(dx) = dx {
                let du = self.elem_u(dx, e);
                let un: [f64; 8] = std::array::from_fn(|i| u[i] + du[i]);
                let (tn, quad) = mean_dilatation(geo, &un, Some(&du));
                slope.push(k * ((tn - t) - quad));
            }
        }
        (base, slope)
    }

    /// Travelling-wave start of the branch history (`v` the sliding velocity).
    ///
    /// In periodic steady sliding every field is a wave travelling with the road:
    /// `f(X, t) = F(X - v t)` in reference coordinates (the mesh is uniform along `x` and the
    /// top is held), so the past of a material point is the present of the points downstream:
    /// `f(X, t - m dt) = f(X + m h, t)` with `dt = h / v`. The overstress of branch `i` at
    /// element `e` of a row (same Gauss point in every element) is then the periodic solution of
    /// the exponential recursion along the row,
    ///
    /// `Q_e = a Q_(e+1) + c (D_e - D_(e+1))`, `a = exp(-dt/tau_i)`, `c = f G_i g_i`
    ///
    /// (indices modulo `nx`; `D` the driver `Siso` or `e`), i.e. the discrete form of
    /// `Q = G_i (i k v tau_i) / (1 + i k v tau_i) D` per Fourier mode. With the general solution
    /// `Q_e = Y_e + a^(nx - e) X` (`Y` from `Y_nx = 0`), periodicity is equivalent to a zero row
    /// mean (`(1 - a) sum Q = a (X - Q_0)`, summing the recursion), which fixes
    /// `X = -sum Y / sum a^(nx - e)`: well conditioned also for `tau_i >> nx dt`, where the
    /// branch is a spring about the period mean of its driver.
    ///
    /// Applied to the state at the end of the hold, it replaces the slow transient of the
    /// branches with `tau_i >>` one period (which otherwise decays only like `exp(-t/tau_i)`:
    /// thousands of periods for the long branches of a filled compound) by the steady state of
    /// the current driver pattern. In full contact the surface displacement is the road's, the
    /// pattern is nearly material-independent and the start is nearly the steady state; in partial
    /// contact the remaining transient is the change of the pattern itself.
    fn travelling_wave_history(&mut self, v: f64) {
        let nx = self.mesh.nx;
        let ns = self.base.nstate();
        let hn = 4 * ns;
        let f = match self.base.model {
            super::numerics::Model::SmallStrain => 2.0,
            super::numerics::Model::FiniteStrain => 1.0,
        };
        let m = self.base.with_dt(self.mesh.h() / v);
        let mut d = vec![0.0; nx];
        let mut y = vec![0.0; nx];
        for j in 0..self.mesh.ny {
            for g in 0..4 {
                for (bi, b) in m.branches.iter().enumerate() {
                    let c = f * b.g * b.gamma;
                    // sum_{e} a^(nx - e), e = 0..nx-1
                    let mut wsum = 0.0;
                    let mut p = 1.0;
                    for _ in 0..nx {
                        p *= b.a;
                        wsum += p;
                    }
                    for k in 0..NC_STATE {
                        let idx = |e: usize| (j * nx + e) * hn + g * ns;
                        for (e, de) in d.iter_mut().enumerate() {
                            *de = self.hist[idx(e) + k];
                        }
                        let mut q = 0.0;
                        let mut ysum = 0.0;
                        for e in (0..nx).rev() {
                            let dn = d[(e + 1) % nx];
                            q = b.a * q + c * (d[e] - dn);
                            y[e] = q;
                            ysum += q;
                        }
                        let x = if wsum > 0.0 { -ysum / wsum } else { 0.0 };
                        let mut w = 1.0;
                        for e in (0..nx).rev() {
                            w *= b.a;
                            self.hist[idx(e) + NC_STATE * (1 + bi) + k] = y[e] + w * x;
                        }
                    }
                }
            }
        }
    }

    /// Sliding predictor: the steady sliding state is a wave travelling with the road, so the
    /// nodal displacements and multipliers are shifted by `ds` along `x` (periodic, linear
    /// interpolation between node columns) as the Newton start of the next step. Only the
    /// initial guess changes; the history stays at the material points.
    fn shift_guess(&mut self, ds: f64) {
        let nx = self.mesh.nx;
        let d = ds / self.mesh.h();
        let k = d.floor();
        let f = d - k;
        // a shift by whole columns maps the factorised tangent onto the shifted state
        // (`Solver::stale_solve`); after a fractional one the factorisation is used as it is
        // (an approximate tangent: the contraction test of `newton` decides)
        if f.abs() < 1e-9 || (1.0 - f).abs() < 1e-9 {
            let whole = d.round() as isize;
            self.lu_shift = (self.lu_shift as isize + whole).rem_euclid(nx as isize) as usize;
        }
        let k = k as isize;
        let src = |i: usize, m: isize| (i as isize - m).rem_euclid(nx as isize) as usize;
        let shift = |v: &[f64]| -> Vec<f64> {
            (0..nx)
                .map(|i| (1.0 - f) * v[src(i, k)] + f * v[src(i, k + 1)])
                .collect()
        };
        for j in 0..self.mesh.ny {
            for c in 0..2 {
                let col: Vec<f64> = (0..nx).map(|i| self.x[2 * (j * nx + i) + c]).collect();
                for (i, v) in shift(&col).into_iter().enumerate() {
                    self.x[2 * (j * nx + i) + c] = v;
                }
            }
        }
        let c0 = self.mesh.first_multiplier();
        let mu = shift(&self.x[c0..c0 + nx]);
        self.x[c0..c0 + nx].copy_from_slice(&mu);
    }

    /// Advances from the current state by `dt` to road shift `s1` and plate force `load1`
    /// (linear in time within the step), cutting back on failure. Commits the history.
    ///
    /// Adaptive sub-stepping: a failed (sub)step is halved (at most `max_cutbacks` halvings
    /// below the full step, the first load step at most `max_cutbacks` below 1/64); after two
    /// successive converged sub-steps the sub-step doubles again,
    /// so one hard stretch (the first contact of the ramp) does not make the rest of the step
    /// crawl. Compression steps start from the secant predictor: the last converged load
    /// increment of the solution, scaled to the new load increment (the contact zone and the
    /// displacements grow smoothly with the load).
    fn advance(
        &mut self,
        phase: Phase,
        step: usize,
        dt: f64,
        s1: f64,
        load0: f64,
        load1: f64,
    ) -> Result<Vec<f64>, SolverError> {
        let (t0, s0) = (self.time, self.s);
        let mut done = 0.0f64;
        // the first load step starts from a block touching the road at one node: it is taken
        // in sub-steps that start at 1/64 and double after each success (the contact zone grows
        // by about sqrt(2) per sub-step), instead of failing at the full step first
        let first = phase == Phase::Compression && self.committed_active.is_none();
        let mut frac = if first { 1.0 / 64.0 } else { 1.0f64 };
        let mut level = if first { 6 } else { 0 };
        let mut successes = 0;
        let mut trace = Vec::new();
        if let Some(fr) = &mut self.fric {
            fr.step_work = 0.0;
        }
        while done < 1.0 - 1e-12 {
            let f = frac.min(1.0 - done);
            let b = (done + f).min(1.0);
            let m = self.base.with_dt(dt * f);
            let sb = s0 + (s1 - s0) * b;
            let la = load0 + (load1 - load0) * done;
            let lb = load0 + (load1 - load0) * b;
            let s_start = self.s;
            if let Some(fr) = &mut self.fric {
                fr.ds = sb - s_start;
                fr.eps = fr.eps_rate * dt * f;
            }
            let x_start = self.x.clone();
            if self.base.model == super::numerics::Model::FiniteStrain {
                self.p_el = Some(self.element_pressures(&x_start, None).0);
            }
            if phase == Phase::Sliding {
                // travelling-wave predictor for this (sub)step's own road advance, from the
                // committed state (a cut-back restarts from the committed state, not from a
                // guess shifted by the whole step)
                self.shift_guess(sb - self.s);
            }
            if phase == Phase::Compression
                && let Some((dxl, dl)) = &self.load_increment
                && *dl != 0.0
            {
                let c = (lb - la) / dl;
                for (x, d) in self.x.iter_mut().zip(dxl) {
                    *x += c * d;
                }
            }
            match self.newton(&m, sb, lb) {
                Ok(tr) => {
                    // commit the history at the converged state
                    let hn = 4 * m.nstate();
                    let mut new = vec![0.0; self.hist.len()];
                    let nx = self.mesh.nx;
                    for e in 0..self.edofs.len() {
                        let u = self.elem_u(&self.x, e);
                        residual(
                            &self.geo[e / nx],
                            &m,
                            &u,
                            &self.hist[e * hn..(e + 1) * hn],
                            Some(&mut new[e * hn..(e + 1) * hn]),
                        );
                    }
                    self.hist = new;
                    self.commit_friction(sb);
                    if phase == Phase::Compression {
                        let dxl = self.x.iter().zip(&x_start).map(|(a, b)| a - b).collect();
                        self.load_increment = Some((dxl, lb - la));
                    }
                    self.time = t0 + dt * b;
                    self.s = sb;
                    done = b;
                    trace = tr;
                    successes += 1;
                    if level > 0 && (first || successes >= 2) {
                        frac *= 2.0;
                        level -= 1;
                        successes = 0;
                    }
                }
                Err(NewtonFail::Cancelled) => return Err(SolverError::Cancelled),
                Err(NewtonFail::Failed(reason)) => {
                    self.x = x_start;
                    // the factorisation may belong to the abandoned (shifted) iterate
                    self.lu_active = None;
                    level += 1;
                    successes = 0;
                    self.stats.cutbacks += 1;
                    if level > self.max_cut + if first { 6 } else { 0 } {
                        return Err(SolverError::NotConverged {
                            phase,
                            step,
                            time: t0 + dt * b,
                            distance: sb,
                            cutbacks: self.stats.cutbacks,
                            reason,
                        });
                    }
                    frac = f / 2.0;
                }
            }
        }
        self.stats.steps += 1;
        Ok(trace)
    }

    /// At a converged (sub)step with road shift `s`: the tangential forces, the frictional work
    /// `sum_i T_i w_i` of the (sub)step, and the committed node positions.
    fn commit_friction(&mut self, s: f64) {
        let Some(mut fr) = self.fric.take() else {
            return;
        };
        let c0 = self.mesh.first_multiplier();
        let h = self.mesh.h();
        for i in 0..self.mesh.nx {
            let (px, py) = self.node_pos(&self.x, i);
            let t = node_terms(&self.road, px, py, self.x[c0 + i], s, self.e_ref);
            let xn = [
                i as f64 * h + fr.committed[2 * i],
                self.y0 + fr.committed[2 * i + 1],
            ];
            let f = friction_terms(&fr.law, &t, [px, py], xn, fr.ds, fr.eps, h, self.e_ref);
            fr.force[i] = f.force;
            fr.step_work += f.force * f.slip;
        }
        fr.committed.copy_from_slice(&self.x[..2 * self.mesh.nx]);
        self.fric = Some(fr);
    }

    fn observe(&self) -> Obs {
        let nx = self.mesh.nx;
        let (mut fx, mut fz) = (0.0, 0.0);
        let mut xs = Vec::with_capacity(nx);
        let mut active = Vec::with_capacity(nx);
        let mut gaps = Vec::with_capacity(nx);
        let h = self.mesh.h();
        let mut local = Vec::with_capacity(nx);
        for i in 0..nx {
            let (px, t) = self.contact_terms(&self.x, i, self.s);
            fx += t.lambda * t.proj.n[0];
            fz += t.lambda * t.proj.n[1];
            if let Some(fr) = &self.fric {
                fx += fr.force[i] * t.proj.t[0];
                fz += fr.force[i] * t.proj.t[1];
            }
            xs.push(px);
            active.push(t.active);
            gaps.push(t.proj.g);
            local.push(if t.active {
                (t.lambda * t.proj.t[0] / h).max(0.0)
            } else {
                0.0
            });
        }
        let l = self.mesh.length;
        let area = contact_length(&xs, l, &active, &gaps) / l;
        let fine_area = match &self.fric {
            Some(fr) => contact_integral(&xs, l, &active, &gaps, &local, |p| fr.law.area(p).0) / l,
            None => 0.0,
        };
        let pressures = local
            .iter()
            .zip(&active)
            .filter(|(_, a)| **a)
            .map(|(p, _)| *p)
            .collect();
        Obs {
            fx,
            fz,
            area,
            fine_area,
            pressures,
        }
    }

    /// Total dissipation rate (W/m) and per-element rates (W/m).
    fn dissipation(&self) -> (f64, Vec<f64>) {
        let hn = 4 * self.base.nstate();
        let nx = self.mesh.nx;
        let per: Vec<f64> = (0..self.edofs.len())
            .map(|e| {
                let u = self.elem_u(&self.x, e);
                element_dissipation(
                    &self.geo[e / nx],
                    &self.base,
                    &u,
                    &self.hist[e * hn..(e + 1) * hn],
                )
            })
            .collect();
        (per.iter().sum(), per)
    }

    /// `(x, p, g)` of the bottom nodes, sorted by `x`.
    fn interface(&self) -> Vec<(f64, f64, f64)> {
        let nx = self.mesh.nx;
        let h = self.mesh.h();
        let l = self.mesh.length;
        let mut p: Vec<(f64, f64, f64)> = (0..nx)
            .map(|i| {
                let (px, t) = self.contact_terms(&self.x, i, self.s);
                (px.rem_euclid(l), t.lambda / h, t.proj.g)
            })
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    }

    fn deformed_mesh(&self, dissipation: Vec<f64>) -> DeformedMesh {
        let nx = self.mesh.nx;
        let now = self
            .dissipation()
            .1
            .iter()
            .enumerate()
            .map(|(e, d)| d / self.geo[e / nx].vol)
            .collect();
        DeformedMesh::build(
            &self.mesh,
            self.y0,
            &self.road,
            self.s,
            |i, j| {
                let d = self.mesh.node_dofs(i, j);
                [
                    d[0].map_or(0.0, |k| self.x[k]),
                    d[1].map_or(0.0, |k| self.x[k]),
                ]
            },
            dissipation,
            now,
        )
    }
}

impl DeformedMesh {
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

/// Runs the micro problem. `observer` is called after every converged step; `cancel` is checked
/// between steps and in every Newton iteration.
pub fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    if super::condensed::applies(problem) {
        return super::condensed::solve(problem, observer, cancel);
    }
    if super::steady::applies(problem) {
        return super::steady::solve(problem, observer, cancel);
    }
    let start = Instant::now();
    problem.validate().map_err(SolverError::Invalid)?;
    let num = &problem.numerics;
    let mut sv = Solver::new(problem, cancel)?;
    let l = sv.mesh.length;
    let v = problem.velocity;
    let viscous = !sv.base.branches.is_empty();
    // an elastic block slides too when the contact is frictional (the law dissipates)
    let slides = viscous || problem.local_law.is_some();
    let (per_period, dt_slide) = sliding_step(problem, l);
    let n_ramp = num.ramp_steps();
    let ramp_time = num.ramp_time.unwrap_or(n_ramp as f64 * dt_slide);
    // the hold relaxes the unlumped spectrum (its duration does not depend on the lumping)
    let tau_max = sv.tau_max;
    let hold_time = if viscous {
        num.hold_time.unwrap_or(5.0 * tau_max)
    } else {
        0.0
    };
    let mut hold_steps = Vec::new();
    let mut acc = 0.0;
    let mut dth = dt_slide;
    while acc < hold_time * (1.0 - 1e-12) {
        let d = dth.min(hold_time - acc);
        hold_steps.push(d);
        acc += d;
        dth *= 2.0;
    }
    let max_periods = if slides { num.sliding_periods() } else { 0 };
    let comp_steps = n_ramp + hold_steps.len();
    let total_steps = comp_steps + max_periods * per_period;
    let fz_target = problem.pressure * l;
    let run = next_run();
    let mut last_report: Option<Progress> = None;
    let mut timeseries = Vec::new();
    let mut done_steps = 0usize;
    let mut record =
        |sv: &Solver, phase: Phase, step: usize, done_steps: usize, ts: &mut Vec<Sample>| {
            let o = sv.observe();
            let mu = if o.fz != 0.0 { o.fx / o.fz } else { 0.0 };
            ts.push(Sample {
                time: sv.time,
                sliding_distance: sv.s,
                fx: o.fx,
                fz: o.fz,
                mu,
                area: o.area,
            });
            let report = Progress {
                phase,
                step,
                fraction: (done_steps as f64 / total_steps as f64).min(1.0),
                time: sv.time,
                sliding_distance: sv.s,
                mu,
                area: o.area,
                run,
                pressure: problem.pressure,
                finished: false,
            };
            observer(&report);
            last_report = Some(report);
            o
        };

    // 1. compression ramp
    for k in 1..=n_ramp {
        if cancel.load(Ordering::Relaxed) {
            return Err(SolverError::Cancelled);
        }
        let l0 = fz_target * (k - 1) as f64 / n_ramp as f64;
        let l1 = fz_target * k as f64 / n_ramp as f64;
        let tr = sv.advance(
            Phase::Compression,
            k,
            ramp_time / n_ramp as f64,
            0.0,
            l0,
            l1,
        )?;
        sv.stats.compression_residuals.push(tr);
        done_steps += 1;
        record(&sv, Phase::Compression, k, done_steps, &mut timeseries);
    }
    // 2. hold
    for (k, d) in hold_steps.iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return Err(SolverError::Cancelled);
        }
        sv.advance(Phase::Hold, k + 1, *d, 0.0, fz_target, fz_target)?;
        done_steps += 1;
        record(&sv, Phase::Hold, k + 1, done_steps, &mut timeseries);
    }
    let o = sv.observe();
    let mut area = o.area;
    let mut fine_area = o.fine_area;
    let mut visited = o.pressures.clone();
    let mut mu_hys = 0.0;
    let mut mu_energy = 0.0;
    let mut mu_energy_friction = 0.0;
    let mut period_mu = Vec::new();
    let mut period_energy = Vec::new();
    let mut periodic_error = 0.0;
    let mut diss_density = vec![0.0; sv.mesh.elements()];
    // 3. sliding over whole periods
    if slides {
        // the state before the last travelling-wave start, kept until the next step converges:
        // where the travelling wave of the current pattern is far from equilibrium (partial
        // contact of a compound much stiffer at the sliding frequency than relaxed) the first
        // step may fail; then the run goes on from the time-integrated history instead
        let mut wave_start = viscous.then(|| {
            (
                sv.hist.clone(),
                sv.x.clone(),
                sv.committed_active.clone(),
                sv.time,
                sv.s,
            )
        });
        let mut wave_ok = true;
        if viscous {
            sv.travelling_wave_history(v);
            sv.stats.wave_restarts += 1;
        }
        periodic_error = f64::INFINITY;
        let tol = num.periodic_tolerance();
        let (mut d_prev, mut diss_prev) = sv.dissipation();
        let mut step = 0usize;
        let mut last = o;
        for period in 0..max_periods {
            let (mut ifx, mut ifz, mut ia, mut iw) = (0.0, 0.0, 0.0, 0.0);
            let (mut ifa, mut wf) = (0.0, 0.0);
            let mut period_pressures = Vec::new();
            let mut ie = vec![0.0; diss_prev.len()];
            for k in 1..=per_period {
                if cancel.load(Ordering::Relaxed) {
                    return Err(SolverError::Cancelled);
                }
                step += 1;
                let s1 = l * (period as f64 + k as f64 / per_period as f64);
                // (the travelling-wave predictor is applied inside `advance`)
                match sv.advance(Phase::Sliding, step, dt_slide, s1, fz_target, fz_target) {
                    Ok(_) => {}
                    Err(SolverError::NotConverged { .. }) if wave_start.is_some() => {
                        if let Some((h, x, a, t, sd)) = wave_start.take() {
                            sv.hist = h;
                            sv.x = x;
                            sv.committed_active = a;
                            sv.time = t;
                            sv.s = sd;
                        }
                        let nb = 2 * sv.mesh.nx;
                        if let Some(fr) = &mut sv.fric {
                            fr.committed.copy_from_slice(&sv.x[..nb]);
                        }
                        wave_ok = false;
                        sv.lu_active = None;
                        sv.stats.wave_fallbacks += 1;
                        sv.advance(Phase::Sliding, step, dt_slide, s1, fz_target, fz_target)?;
                    }
                    Err(e) => return Err(e),
                }
                wave_start = None;
                done_steps += 1;
                let o = record(&sv, Phase::Sliding, step, done_steps, &mut timeseries);
                let (d_now, diss_now) = sv.dissipation();
                let h = 0.5 * dt_slide;
                ifx += h * (last.fx + o.fx);
                ifz += h * (last.fz + o.fz);
                ia += h * (last.area + o.area);
                ifa += h * (last.fine_area + o.fine_area);
                iw += h * (d_prev + d_now);
                wf += sv.fric.as_ref().map_or(0.0, |f| f.step_work);
                period_pressures.extend_from_slice(&o.pressures);
                for ((a, p), q) in ie.iter_mut().zip(&diss_prev).zip(&diss_now) {
                    *a += h * (p + q);
                }
                last = o;
                d_prev = d_now;
                diss_prev = diss_now;
            }
            let tp = dt_slide * per_period as f64;
            mu_hys = ifx / ifz;
            mu_energy = (iw + wf) / (ifz * v);
            mu_energy_friction = wf / (ifz * v);
            area = (ia / tp).clamp(0.0, 1.0);
            fine_area = (ifa / tp).clamp(0.0, 1.0);
            visited = period_pressures;
            for (e, d) in ie.iter().enumerate() {
                diss_density[e] = d / (tp * sv.geo[e / sv.mesh.nx].vol);
            }
            period_mu.push(mu_hys);
            period_energy.push(mu_energy);
            let scale = mu_hys.abs().max(mu_energy.abs()).max(1e-12);
            let k = period_mu.len();
            if k >= 3 {
                // geometric (Aitken) estimate of the remaining change of a period sequence
                let remaining = |q: &[f64]| {
                    let d1 = (q[k - 1] - q[k - 2]).abs();
                    let d0 = (q[k - 2] - q[k - 3]).abs();
                    if d1 <= 1e-14 * scale {
                        0.0
                    } else if d1 < d0 {
                        d1 / (1.0 - d1 / d0) / scale
                    } else {
                        f64::INFINITY
                    }
                };
                periodic_error = remaining(&period_mu).max(remaining(&period_energy));
                if periodic_error <= tol {
                    break;
                }
            }
            // re-start the branches from the travelling wave of the current pattern while the
            // period means still move (the contact zone of the first sliding periods differs
            // from the hold's, and the long branches would keep the old pattern's mean)
            let moving = k == 1
                || (period_mu[k - 1] - period_mu[k - 2]).abs() > 10.0 * tol * scale
                || (period_energy[k - 1] - period_energy[k - 2]).abs() > 10.0 * tol * scale;
            if moving && wave_ok && period + 1 < max_periods {
                wave_start = Some((
                    sv.hist.clone(),
                    sv.x.clone(),
                    sv.committed_active.clone(),
                    sv.time,
                    sv.s,
                ));
                sv.travelling_wave_history(v);
                sv.stats.wave_restarts += 1;
                (d_prev, diss_prev) = sv.dissipation();
            }
        }
        if !periodic_error.is_finite() && period_mu.len() >= 2 {
            let k = period_mu.len();
            let scale = mu_hys.abs().max(mu_energy.abs()).max(1e-12);
            periodic_error = ((period_mu[k - 1] - period_mu[k - 2]).abs())
                .max((period_energy[k - 1] - period_energy[k - 2]).abs())
                / scale;
        }
    }
    let iface = sv.interface();
    let pressure = iface.iter().map(|q| (q.0, q.1)).collect();
    let gap = iface.iter().map(|q| q.2).collect();
    let mesh = sv.deformed_mesh(diss_density);
    let mut stats = std::mem::take(&mut sv.stats);
    stats.wall_seconds = start.elapsed().as_secs_f64();
    stats.symmetric_solver = sv.lu.symmetric();
    stats.solver_fallbacks = sv.lu.fallbacks;
    if let Some(mut p) = last_report.take() {
        p.finished = true;
        p.fraction = 1.0;
        observer(&p);
    }
    Ok(MicroResult {
        mu_hys,
        mu_energy,
        mu_energy_friction,
        contact_area_ratio: area,
        fine_contact_area_ratio: problem.local_law.as_ref().map(|_| fine_area),
        local_pressure_quantiles: quantiles(visited),
        period_mu,
        periodic_error,
        hold_time,
        block_height: sv.mesh.ys[sv.mesh.ny],
        timeseries,
        pressure,
        gap,
        mesh,
        stats,
    })
}
