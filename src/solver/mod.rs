//! The micro-scale finite-element solver (PHYSICS.md section 4): a viscoelastic block in plane
//! strain sliding over a rigid periodic profile.
//!
//! One room per part:
//! * [`problem`]: the shared types of every solver: [`MicroProblem`], [`MicroResult`],
//!   [`Progress`], [`Phase`], [`Sample`], [`DeformedMesh`], [`Stats`], [`SolverError`], the
//!   block mesh of a problem;
//! * the FE discretisation: [`mesh`] (graded periodic block, dof map), [`element`] (Q1/P0 with
//!   the [`constitutive`] update, tangent by [`dual`] numbers), [`contact`] (normal gap to the
//!   road, Lagrange multipliers, a local friction law's terms, contact length), [`law`] (the
//!   finer scale's table as a friction law);
//! * `transient`: the time-stepped solver (compression, hold, sliding over periods,
//!   homogenisation in time), its Newton step with cut-backs in `transient/newton.rs`, and
//!   `linsolve` (faer sparse LDLT / LU, symbolic analysis once);
//! * the small-strain face solvers: [`face_compliance`] (the block condensed onto its contact
//!   face per Fourier mode), [`polonsky_keer`] (the elastic face contact), [`condensed`]
//!   (elastic, frictionless: quasi-static), [`steady_contact`] (the steady sliding contact
//!   problem) and [`steady`] (sliding: the periodic steady state directly, per Fourier mode with
//!   the complex modulus).
//!
//! * [`resolution`]: the face solvers' mesh chosen from `numerics.tolerance`;
//! * [`limits`]: the thresholds of a run's diagnostics (periodic error, energy gap, the
//!   small-strain model's limits).
//!
//! Entry point: [`solve`] on a [`MicroProblem`], which hands it to the solver that applies;
//! every result carries its [`crate::results::Diagnostics`] (at least the energy gap).

pub mod condensed;
pub mod constitutive;
pub mod contact;
pub mod dual;
pub mod element;
pub mod face_compliance;
pub mod law;
pub mod limits;
mod linsolve;
pub mod mesh;
pub mod numerics;
pub mod polonsky_keer;
pub mod problem;
pub mod resolution;
mod road;
pub mod steady;
pub mod steady_contact;
mod steady_fields;
mod steady_krylov;
mod transient;

use std::sync::atomic::AtomicBool;

pub use constitutive::MaterialPoint;
pub use element::element_force_tangent;
pub use law::{LocalLaw, slip_factor};
pub use numerics::{ElasticSolver, Model, Numerics, Quality};
pub use problem::{
    CheckLevel, DeformedMesh, LOCAL_PRESSURE_FRACTIONS, MicroProblem, MicroResult, Phase, Progress,
    Sample, SolverError, Stats,
};

/// Runs the micro problem with the solver that applies to it: the condensed face for an
/// elastic small-strain frictionless scene ([`condensed::applies`]), the steady state for a
/// small-strain sliding one ([`steady::applies`]), otherwise the time-stepped full FE system.
/// A face solve without `numerics.elements_per_wavelength` runs to `numerics.tolerance`
/// ([`resolution`]); one with it is estimated from one coarser level.
/// `observer` is called after every converged step; `cancel` is checked between steps and in
/// every iteration.
pub fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    let face: Option<problem::FaceSolve> = if condensed::applies(problem) {
        Some(condensed::solve)
    } else if steady::applies(problem) {
        Some(steady::solve)
    } else {
        None
    };
    let mut r = if let Some(face_solve) = face {
        if resolution::applies(problem) {
            resolution::solve_to_tolerance(problem, observer, cancel, face_solve)
        } else {
            resolution::solve_fixed(problem, observer, cancel, face_solve)
        }
    } else {
        refined_in_time(problem, observer, cancel)
    }?;
    // every solver's energy gap, where it did not state one itself
    if r.diagnostics.energy_gap.is_none() {
        r.diagnostics.energy_gap = limits::energy_gap(r.mu_hys, r.mu_energy);
    }
    Ok(r)
}

/// A time-stepped run; on the rough-window default step (`Numerics::refine_steps`) repeated
/// with twice the steps while its energy gap exceeds `limits::ENERGY_GAP_WARNING`, at most
/// `limits::STEP_REFINEMENTS` times. The gap of a time-stepped run closes with the step and is
/// of the order of `mu_hys`'s own change (`tests/finite_strain_energy.rs`); on rough windows at
/// low speed 16 steps per shortest wavelength can leave `mu_hys` 35 % off (the fine asphalt's
/// fine window at 0.27 MPa and 1e-4 m/s: 0.00945 against 0.00701 at 32 steps, gaps -34 % and
/// -0.4 %). The finest run is the result, its wall time the sum of all; a refinement that fails
/// leaves the last result with a warning naming the failure.
///
/// A repetition may take at most `limits::REPETITION_TIME` (`Numerics::repetition_time`)
/// times the wall time of the run it repeats, and at least `limits::REPETITION_FLOOR`; one
/// that runs past that, or whose recent pace says it would, is stopped ([`repeat_within`]) and
/// the last result stands, with a warning naming the figures. Its progress reports carry
/// [`Progress::repeated_at`].
fn refined_in_time(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    let mut r = transient::solve(problem, observer, cancel)?;
    if !problem.numerics.refine_steps {
        return Ok(r);
    }
    let mut finer = problem.clone();
    let mut last_wall = r.stats.wall_seconds;
    for _ in 0..limits::STEP_REFINEMENTS {
        if !limits::gap_asks_for_steps(r.mu_hys, r.mu_energy) {
            break;
        }
        let coarse = finer.numerics.steps_per_wavelength();
        let steps = 2 * coarse;
        finer.numerics.steps_per_wavelength = Some(steps);
        let (factor, floor) = match problem.numerics.repetition_time {
            Some(f) => (f, 0.0),
            None => (limits::REPETITION_TIME, limits::REPETITION_FLOOR),
        };
        let limit = (factor * last_wall).max(floor);
        let mut tagged = |p: &Progress| {
            let mut p = p.clone();
            p.repeated_at = Some(steps);
            observer(&p);
        };
        let gap = || {
            limits::energy_gap(r.mu_hys, r.mu_energy)
                .map_or("not finite".to_string(), |g| format!("{g:+.3e}"))
        };
        match repeat_within(&finer, &mut tagged, cancel, limit) {
            Ok(Repeat::Done(next)) => {
                let mut next = *next;
                last_wall = next.stats.wall_seconds;
                next.stats.wall_seconds += r.stats.wall_seconds;
                r = next;
            }
            Ok(Repeat::OverTime {
                fraction,
                elapsed,
                projected,
            }) => {
                let why = match projected {
                    Some(end) => format!(
                        "at its recent pace it would have ended {end:.0} s after its start at \
                         the earliest, past {} times",
                        limits::REPETITION_PACE_MARGIN
                    ),
                    None => "it ran past".to_string(),
                };
                r.diagnostics.warn(format!(
                    "the run at {coarse} steps per wavelength has an energy gap of {}, beyond \
                     +-{}; its repetition at {steps} steps was stopped after {elapsed:.0} s, \
                     {:.0} % through its planned steps, because {why} its limit of {limit:.0} s \
                     ({factor} times the {last_wall:.1} s of the run it repeats, at least \
                     {floor} s): the result is the run at {coarse} steps (set \
                     numerics.steps_per_wavelength = {steps} to run it anyway)",
                    gap(),
                    limits::ENERGY_GAP_WARNING,
                    100.0 * fraction,
                ));
                r.stats.wall_seconds += elapsed;
                break;
            }
            Err(SolverError::Cancelled) => return Err(SolverError::Cancelled),
            Err(e) => {
                r.diagnostics.warn(format!(
                    "the run at {coarse} steps per wavelength has an energy gap of {}, beyond \
                     +-{}; its repetition at {steps} steps failed: {e}",
                    gap(),
                    limits::ENERGY_GAP_WARNING
                ));
                break;
            }
        }
    }
    Ok(r)
}

/// How a repetition of [`refined_in_time`] ended.
enum Repeat {
    Done(Box<MicroResult>),
    /// Stopped at its time limit, or once its pace projected its earliest end past it
    /// (`projected`, s after its start), `fraction` of its planned steps done after `elapsed` s.
    OverTime {
        fraction: f64,
        elapsed: f64,
        projected: Option<f64>,
    },
}

/// `transient::solve` of `problem` stopped once it has run `limit` seconds, or once the recent
/// pace of its sliding steps (after `limits::REPETITION_PACE_STEPS` of them) puts its earliest
/// end ([`Progress::least_fraction`]) past `limits::REPETITION_PACE_MARGIN` times that. A
/// timer thread sets the run's own stop flag at the limit or when `cancel` is set (Newton
/// checks the flag at every iteration, so a step that crawls is stopped within it).
fn repeat_within(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
    limit: f64,
) -> Result<Repeat, SolverError> {
    use std::sync::atomic::Ordering;
    let start = std::time::Instant::now();
    let stop = AtomicBool::new(false);
    let done = AtomicBool::new(false);
    let over = AtomicBool::new(false);
    let mut fraction = 0.0;
    let mut projected = None;
    let result = std::thread::scope(|s| {
        s.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                if cancel.load(Ordering::Relaxed) {
                    stop.store(true, Ordering::Relaxed);
                    break;
                }
                if start.elapsed().as_secs_f64() > limit {
                    over.store(true, Ordering::Relaxed);
                    stop.store(true, Ordering::Relaxed);
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
        });
        // the timer ends with the run, also when the run panics
        let _end = problem::SetOnDrop(&done);
        // the recent pace of the sliding steps, and the count of sliding reports
        let mut pace: Option<(problem::RecentPace, usize)> = None;
        let mut watched = |p: &Progress| {
            fraction = p.fraction;
            observer(p);
            if p.phase != Phase::Sliding || p.finished {
                return;
            }
            let t = start.elapsed().as_secs_f64();
            let (pace, n) = pace.get_or_insert_with(|| {
                (
                    problem::RecentPace::new(limits::REPETITION_PACE_WINDOW, t, p),
                    0,
                )
            });
            *n += 1;
            let left = pace.observe(t, p);
            if let Some(left) = left
                && *n > limits::REPETITION_PACE_STEPS
                && t + left > limits::REPETITION_PACE_MARGIN * limit
            {
                projected = Some(t + left);
                over.store(true, Ordering::Relaxed);
                stop.store(true, Ordering::Relaxed);
            }
        };
        transient::solve(problem, &mut watched, &stop)
    });
    match result {
        Err(SolverError::Cancelled)
            if over.load(Ordering::Relaxed) && !cancel.load(Ordering::Relaxed) =>
        {
            Ok(Repeat::OverTime {
                fraction,
                elapsed: start.elapsed().as_secs_f64(),
                projected,
            })
        }
        Ok(r) => Ok(Repeat::Done(Box::new(r))),
        Err(e) => Err(e),
    }
}
