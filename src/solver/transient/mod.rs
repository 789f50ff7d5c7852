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
//! `W_diss` the bulk dissipation of the Maxwell branches (`int int D dV dt`; with finite strain
//! the branches' stress power, `observe::BulkState`), and the time mean of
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
//!
//! Files: this one holds the solver state and its set-up and the time loop ([`solve`]: the
//! compression, hold and sliding phases); [`homogenise`] the period means and the periodic
//! test; [`newton`] the Newton step with backtracking and cut-backs (assembly, linear solves,
//! the sliding predictor, the frictional commit); [`history`] the travelling-wave start of the
//! branch history and the state to fall back to; [`observe`] the observables of a converged
//! state (forces, contact area, dissipation, interface, the deformed mesh).

mod history;
mod homogenise;
mod newton;
mod observe;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::solver::constitutive::{MatStep, NC as NC_STATE};
use crate::solver::contact::{
    FrictionTerms, NodeTerms, contact_integral, contact_length, friction_terms, node_terms,
    node_terms_linear,
};
use crate::solver::element::{
    Geo, element_dissipation, mean_dilatation, residual, residual_tangent, residual_tangent_mixed,
};
use crate::solver::law::LocalLaw;
use crate::solver::limits;
use crate::solver::linsolve::LinearSolver;
use crate::solver::mesh::BlockMesh;
use crate::solver::problem::{
    DeformedMesh, MicroProblem, MicroResult, Phase, Progress, Sample, SolverError, Stats,
    block_mesh, next_run, quantiles, sliding_step,
};
use crate::solver::road::Road;

use homogenise::{PeriodMeans, PeriodicTest};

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

/// A sliding (sub)step's travelling-wave guess whose largest residual entry exceeds
/// `SUSPECT_START` times the load scale `p0 h` (or is not finite) is compared with the committed
/// state as the start, at Newton's first assembly (`Solver::newton`); the committed state is
/// taken where its residual is at least [`PLAIN_START_GAIN`] times smaller. The comparison costs
/// two more assemblies where it is made, and nothing where the first residual is below the
/// threshold; the CAPTIF station 1 fine window at 1 MPa never starts plain (its `mu_hys` the
/// same to 1e-10). Beside a steep flank, where a node column left the road and the next one did
/// not, the interpolated guess nearly inverts an element: on the 2 mm .. 0.225 mm band of CAPTIF
/// station 0 at 0.2 m (a 4.2 mm edge beside a laser drop-out, road slope 21.7), 1 MPa, 1 cm/s,
/// the guess of the first sliding step starts at `2.8e6 p0 h` (or with an inverted element) and
/// the committed state at `200 p0 h`; the sliding steps after it take 3 to 7 s each instead of
/// 22 to 40 s (eight sub-steps of 28 iterations each, walked down by the step limit from the
/// guess's residual).
const SUSPECT_START: f64 = 100.0;

/// How many times smaller the committed state's residual must be than the guess's for the
/// committed state to start the step ([`SUSPECT_START`]). Where the two are of one order the
/// guess is the far better start although its largest entry is the larger: on the CAPTIF
/// station 10 fine window at 0.32 MPa, 32 steps per wavelength (half-column shifts), the guess
/// starts at 120 to 200 `p0 h` and the committed state at 75 to 160, and taking the smaller
/// (session 25) made the run crawl at one step a second with thousands of cut-backs (over 600 s
/// against 34 s; that window's whole finite-strain chain took 68 min against 10). At the edge
/// above the committed state is 1e4 times smaller.
const PLAIN_START_GAIN: f64 = 100.0;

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
    /// Abscissa of the profile's first sample (m): positions in messages are in the profile's
    /// coordinates.
    x0: f64,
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
    /// The committed state (unknowns, `lu_shift`, element pressures) as the other start of the
    /// next sliding (sub)step's Newton, set by `advance` (see [`SUSPECT_START`]).
    plain_start: Option<(Vec<f64>, usize, Option<Vec<f64>>)>,
    r: Vec<f64>,
    vals: Vec<f64>,
    /// Small-strain model: the contact is linearised with it (vertical gap at the reference
    /// node position, vertical force, a local law's friction horizontal; [`node_terms_linear`]),
    /// so the whole model is the linear theory of the exact solutions and of the steady solver.
    /// Finite strain: the normal gap to the road at the current position ([`node_terms`]).
    ///
    /// Why also with friction (until session 28 a frictional scale took the normal gap at the
    /// current position with the small-strain bulk): that mix is neither model. On CAPTIF
    /// station 0's 25 mm coarse window at 0.5 m (4 mm cut-off, rms slope 0.68, 0.4 MPa, 1 cm/s)
    /// it gave `mu_hys` 0.178 with a constant law 0 where both models give 0.093 (the steady
    /// solver 0.0934, the finite strain 0.0929), and 0.357 with the fine table's law where the
    /// steady solver gives 0.198 and the time-stepped run now 0.188 (`ms_diag SCENE 0 4e5 1e-2
    /// full=1 law=0.0` or `lawcsv=TABLE`); on a steep sinusoid `tests/solver_steady.rs`
    /// (`local_law_on_a_steep_window_matches_time_stepping`: +2.7 % before, -0.6 % now).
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
    /// Sliding distance (m) over which the law's friction rises from 0 to `mu(p)`: the first
    /// period ([`Friction::onset`]).
    ramp: f64,
    /// The factor of `mu(p)` in the current (sub)step.
    scale: f64,
}

impl Friction {
    /// The friction terms of bottom node `i` (contact terms `nt`, current position `x`) in the
    /// current (sub)step: its committed position, the step's road advance, regularisation and
    /// onset factor (node spacing `h`, bottom row at `y0`).
    fn at_node(
        &self,
        i: usize,
        nt: &NodeTerms,
        x: [f64; 2],
        h: f64,
        y0: f64,
        e_ref: f64,
    ) -> FrictionTerms {
        let xn = [
            i as f64 * h + self.committed[2 * i],
            y0 + self.committed[2 * i + 1],
        ];
        friction_terms(
            &self.law, self.scale, nt, x, xn, self.ds, self.eps, h, e_ref,
        )
    }

    /// The factor of the law's `mu(p)` in a (sub)step of `phase` that ends at road shift `s`:
    /// none while the road stands still (compression and hold are frictionless), then rising
    /// linearly with the sliding distance to 1 over the first period (`s = ramp`).
    ///
    /// Why: switched on at once, the friction of a soft block at a pressure of a few `G` has to
    /// shear the whole block before the contact slips (the bottom moves with the road by
    /// `mu p H / G`, millimetres), and the front between sticking and slipping nodes crosses the
    /// contact with Newton iterations that never settle: on the default scene with the
    /// finite-strain model the frictional scale's table runs at 0.45, 1.0 and 2.2 MPa failed in
    /// their first sliding steps (25 to 50 iterations a step, cut back 8 to 14 times). Raised
    /// over a period the friction stays nearly saturated while the block shears: with a
    /// constant law 0.2 the three run to the end in 54 to 60 s each, still with 30 to 50
    /// cut-backs during the ramp, and two iterations a step after it. The periodic test
    /// compares the periods after it (it needs three), so the result is the same steady state.
    fn onset(&self, phase: Phase, s: f64) -> f64 {
        match phase {
            Phase::Sliding => (s / self.ramp).clamp(0.0, 1.0),
            _ => 0.0,
        }
    }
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
        let mesh = block_mesh(problem, false)?;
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
            x0: problem.profile.x0,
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
                elements_per_wavelength: num.elements_per_wavelength(),
                ..Stats::default()
            },
            cancel,
            reuse: num.jacobian_reuse(),
            lu_active: None,
            lu_shift: 0,
            committed_active: None,
            load_increment: None,
            plain_start: None,
            r: vec![0.0; n],
            vals: Vec::with_capacity(pairs.len()),
            p_el: None,
            linear_contact: num.model == crate::solver::numerics::Model::SmallStrain,
            fric: problem.local_law.as_ref().map(|law| Friction {
                law: law.clone(),
                eps_rate: law.slip_regularisation * problem.velocity,
                committed: vec![0.0; 2 * nx],
                ds: 0.0,
                eps: 1.0,
                force: vec![0.0; nx],
                step_work: 0.0,
                ramp: problem.profile.len(),
                scale: 0.0,
            }),
            edofs,
            mesh,
        })
    }
}

/// Runs the micro problem by time stepping. `observer` is called after every converged step; `cancel` is checked
/// between steps and in every Newton iteration.
pub(crate) fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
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
    // the periodic test needs three periods (`homogenise::PeriodicTest::push`)
    let least_fraction = (comp_steps + max_periods.min(3) * per_period) as f64 / total_steps as f64;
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
                least_fraction,
                time: sv.time,
                sliding_distance: sv.s,
                mu,
                area: o.area,
                run,
                pressure: problem.pressure,
                finished: false,
                repeated_at: None,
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
    let mut periods = PeriodicTest::default();
    let mut periodic_error = 0.0;
    let mut diss_density = vec![0.0; sv.mesh.elements()];
    // 3. sliding over whole periods
    if slides {
        // the state before the last travelling-wave start, kept until the next step converges:
        // where the travelling wave of the current pattern is far from equilibrium (partial
        // contact of a compound much stiffer at the sliding frequency than relaxed) the first
        // step may fail; then the run goes on from the time-integrated history instead
        let mut wave_start = viscous.then(|| sv.wave_snapshot());
        let mut wave_ok = true;
        if viscous {
            sv.travelling_wave_history(v);
            sv.stats.wave_restarts += 1;
        }
        periodic_error = f64::INFINITY;
        let tol = num.periodic_tolerance();
        let mut bulk_prev = sv.bulk_state();
        let mut step = 0usize;
        let mut last = o;
        for period in 0..max_periods {
            let mut means = PeriodMeans::new(sv.mesh.elements());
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
                        if let Some(snapshot) = wave_start.take() {
                            sv.restore(snapshot);
                            // the step's bulk dissipation starts from the restored state
                            bulk_prev = sv.bulk_state();
                        }
                        wave_ok = false;
                        sv.stats.wave_fallbacks += 1;
                        sv.advance(Phase::Sliding, step, dt_slide, s1, fz_target, fz_target)?;
                    }
                    Err(e) => return Err(e),
                }
                wave_start = None;
                done_steps += 1;
                let o = record(&sv, Phase::Sliding, step, done_steps, &mut timeseries);
                let bulk_now = sv.bulk_state();
                let work = sv.fric.as_ref().map_or(0.0, |f| f.step_work);
                let bulk = bulk_prev.step_energy(&bulk_now, dt_slide);
                means.add_step(dt_slide, &last, &o, bulk, work);
                last = o;
                bulk_prev = bulk_now;
            }
            let tp = dt_slide * per_period as f64;
            let nx = sv.mesh.nx;
            let means = means.finish_period(tp, v, |e| sv.geo[e / nx].vol);
            mu_hys = means.mu_hys;
            mu_energy = means.mu_energy;
            mu_energy_friction = means.mu_energy_friction;
            area = means.area;
            fine_area = means.fine_area;
            visited = means.pressures;
            diss_density = means.diss_density;
            if let Some(e) = periods.push(mu_hys, mu_energy) {
                periodic_error = e;
                if periodic_error <= tol {
                    break;
                }
            }
            // re-start the branches from the travelling wave of the current pattern while the
            // period means still move (the contact zone of the first sliding periods differs
            // from the hold's, and the long branches would keep the old pattern's mean)
            if periods.moving(10.0 * tol) && wave_ok && period + 1 < max_periods {
                wave_start = Some(sv.wave_snapshot());
                sv.travelling_wave_history(v);
                sv.stats.wave_restarts += 1;
                bulk_prev = sv.bulk_state();
            }
        }
        periodic_error = periods.final_error(periodic_error);
    }
    let mut diagnostics = limits::time_stepped(
        mu_hys,
        mu_energy,
        slides,
        periodic_error,
        periods.mu.len(),
        num.periodic_tolerance(),
    );
    for (name, a) in [
        ("A/A0", Some(area)),
        ("fine A/A0", problem.local_law.as_ref().map(|_| fine_area)),
    ] {
        if let Some(a) = a
            && !(0.0..=1.0).contains(&a)
        {
            diagnostics.not_converged(format!("{name} = {a:.6e} outside [0, 1]"));
        }
    }
    let iface = sv.interface();
    if slides {
        let active: Vec<bool> = iface.iter().map(|q| q.1 > 0.0).collect();
        limits::contact_patch(&mut diagnostics, &active);
    }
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
        sub_band_mu: None,
        pending_fields: None,
        mu_hys,
        mu_energy,
        mu_energy_friction,
        contact_area_ratio: area,
        fine_contact_area_ratio: problem.local_law.as_ref().map(|_| fine_area),
        local_pressure_quantiles: quantiles(visited),
        period_mu: periods.mu,
        periodic_error,
        hold_time,
        block_height: sv.mesh.ys[sv.mesh.ny],
        timeseries,
        pressure,
        gap,
        mesh,
        stats,
        diagnostics,
    })
}
