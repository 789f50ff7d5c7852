//! Where a run's model or its own convergence stops being trustworthy: the thresholds behind
//! the `warning` and `not_converged` statuses of `results::Diagnostics` that a single run
//! decides (CONTRACT.md `diagnostics`).
//!
//! # Convergence of a time-stepped run
//!
//! Two checks of the time-stepped solver's result, neither of which the solver's own stopping
//! test guarantees:
//!
//! * the periodic error (the Aitken estimate of the remaining change of the period means, see
//!   `transient::homogenise`): above `numerics.periodic_tolerance` the run stopped at its
//!   `sliding_periods` cap before it was periodic: a warning; above [`PERIODIC_ERROR_LIMIT`]
//!   `not_converged` (also after a single period, which has no estimate; after two periods the
//!   estimate is the last change, with a warning);
//! * the energy gap `mu_energy / mu_hys - 1`: in periodic steady state the road's work equals
//!   the dissipation (PHYSICS.md section 4), so the gap measures what the time and mesh
//!   discretisation of the run miss (the two converge from different sides). On the references
//!   the resolved runs meet it to 0.3 % (full contact) and 1 to 2.5 % (rough windows at the
//!   rough defaults, README "Time step of finite-strain rough windows"); above
//!   [`ENERGY_GAP_WARNING`] a warning, above [`ENERGY_GAP_LIMIT`] `not_converged` (a run whose
//!   two measures of the same friction differ by more than that has no trustworthy value);
//!   neither where the two differ by less than [`MU_FLOOR`] in absolute terms;
//! * `mu_hys < -MU_FLOOR`: a passive block cannot push the road forward: `not_converged`.
//!
//! # The small-strain model on steep or heavily loaded windows
//!
//! Two measures of a window's strain: its rms slope, and the spread of its local contact
//! pressures over the shear modulus, `(p_98 - p_2) / |G*|` (the 98 % and 2 % quantiles over the
//! scale's runs; `|G*|` at the sliding frequency of the band's shortest wavelength). The spread,
//! not the pressure itself: a uniform pressure compresses the nearly incompressible block
//! without shearing it (full contact at 50 `p*` is linear to round-off).
//!
//! Measured (`cargo run --release --no-default-features --example strain_limits`): a standard
//! linear solid at `k v tau = 0.63` over a sinusoid at `p0 = p*`, finite strain against its own
//! linear limit (the finite-strain run at slope 0.02 scaled, so that the mesh and time-step
//! errors cancel): `mu_hys` -0.2 % at rms slope 0.21 (pressure spread 0.62 `|G*|`), -0.8 % at
//! 0.32 (0.94), -2.0 % at 0.42 (1.25), -7.6 % at 0.64 (1.87); at `p0 = 0.3 p*` within 1 % up
//! to rms slope 0.64 (spread 0.99). On rough windows the pressure spread overstates it: the default
//! scene's micro band (rms slope 0.39, spread 2.0 to 2.5 `|G*|`) differs from the finite-strain
//! model by 2 to 3 % (README, "The finite-strain model on the same scene"). Above
//! [`RMS_SLOPE_LIMIT`] (about 5 % expected) or [`LOCAL_STRAIN_LIMIT`] (beyond the default
//! scene's spread) the small-strain model gets a warning naming the figure and the remedy
//! (`numerics.model = "finite_strain"`).

use crate::results::{Diagnostics, Status};
use crate::surface::Profile;

use super::{MicroResult, Model};

/// Periodic error above which a time-stepped run is `not_converged` (relative).
pub const PERIODIC_ERROR_LIMIT: f64 = 1.0e-2;

/// `|mu_energy / mu_hys - 1|` above which a time-stepped run gets a warning.
pub const ENERGY_GAP_WARNING: f64 = 0.05;

/// `|mu_energy / mu_hys - 1|` above which a time-stepped run is `not_converged`.
pub const ENERGY_GAP_LIMIT: f64 = 0.2;

/// Doublings of the time step's count that a time-stepped run on the rough-window default step
/// may take while its energy gap exceeds [`ENERGY_GAP_WARNING`] (`Numerics::refine_steps`):
/// 16 steps per shortest wavelength to 32 and 64.
pub const STEP_REFINEMENTS: usize = 2;

/// Wall time a repetition of the energy-gap refinement may take, in units of the run it
/// repeats ([`STEP_REFINEMENTS`]), and at least [`REPETITION_FLOOR`]; a repetition whose recent
/// pace of sliding steps puts its earliest end past [`REPETITION_PACE_MARGIN`] times that is
/// stopped then. Beyond it the coarser run stands, with a warning. Twice the steps take about
/// twice the time, and far more where the finer step shifts the mesh by half a node column: the
/// travelling-wave predictor then cannot reuse the factorisation, and every step factorises
/// afresh (CAPTIF station 0's coarse window at 0.5 m, small strain time-stepped: 27
/// factorisations at 16 steps, 624 at 32). On the fine asphalt's fine window with finite strain
/// (`bench_multiscale assets/scenes/fine_asphalt_two_scale.toml finite=1 v=1e-2`) the 32-step
/// repetitions of 9 s runs take about 70 s: 8 times, which a limit of 8 cut. Measured (README,
/// "The default shortest wavelength with finite strain"): CAPTIF station 10 at 0.6 m, cut-off
/// 3 mm, 0.1 MPa, whose coarse scale slides under a local friction of 2.2 (its fine table's):
/// the run at 16 steps took 70 to 85 s with an energy gap of -6.2 %, its repetition at 32 steps
/// was 7 % through after 300 s (a contact node on a flank of slope 0.75 flipping its status for
/// 100 Newton iterations a step) and would have taken over an hour.
pub const REPETITION_TIME: f64 = 16.0;

/// The least time limit of a repetition (s), so that a repetition of a short run is never cut
/// by the overhead of its set-up or by the machine's load ([`REPETITION_TIME`]).
pub const REPETITION_FLOOR: f64 = 60.0;

/// Sliding steps of a repetition before its pace is judged ([`REPETITION_TIME`]).
pub const REPETITION_PACE_STEPS: usize = 8;

/// How far past its time limit a repetition's projected earliest end must be, at its recent
/// pace, to stop it before the limit ([`REPETITION_TIME`]): a pace that crawls, not one that
/// fluctuates.
pub const REPETITION_PACE_MARGIN: f64 = 2.0;

/// The window (s) of a repetition's recent pace (between one and two of them).
pub const REPETITION_PACE_WINDOW: f64 = 30.0;

/// Whether a time-stepped run's energy gap asks for a finer time step: beyond
/// [`ENERGY_GAP_WARNING`] (or not finite) where the two friction values differ by more than
/// [`MU_FLOOR`].
pub fn gap_asks_for_steps(mu_hys: f64, mu_energy: f64) -> bool {
    (mu_energy - mu_hys).abs() > MU_FLOOR
        && energy_gap(mu_hys, mu_energy)
            .is_some_and(|g| !g.is_finite() || g.abs() > ENERGY_GAP_WARNING)
}

/// Absolute difference of friction coefficients below which the energy check and the sign of
/// `mu_hys` are not judged: a nearly elastic or nearly flat run whose friction is zero to
/// within round-off (`+-1e-13`) has an energy gap of any size.
pub const MU_FLOOR: f64 = 1.0e-9;

/// Elements of the largest contact patch below which a time-stepped sliding run gets a
/// warning ([`contact_patch`]).
pub const CONTACT_PATCH_ELEMENTS: usize = 4;

/// The warning of a time-stepped sliding run whose largest contact patch, at the end of the run
/// (`active`: the interface nodes in contact, one per surface element, periodic), spans fewer
/// than [`CONTACT_PATCH_ELEMENTS`] elements. Its steps sample few positions of the patch
/// between the nodes (none but one where the road moves by whole elements per step, as at the
/// rough-window default of 16 elements and 16 steps): `mu_hys` then carries an error that the
/// energy check does not see, because the road's work and the branches' stress power are
/// sampled alike (measured on a sinusoid of slope 1.3 whose patch spans 1.7 of 16 elements:
/// `mu_hys` 22 % below its value at 64 steps, energy gap 6e-4; `docs/stability.md`).
pub fn contact_patch(d: &mut Diagnostics, active: &[bool]) {
    let n = active.len();
    if n == 0 || active.iter().all(|a| *a) || !active.iter().any(|a| *a) {
        return;
    }
    // longest run of active nodes on the periodic interface, from an inactive node on
    let start = active.iter().position(|a| !a).unwrap_or(0);
    let (mut best, mut run) = (0usize, 0usize);
    for k in 1..=n {
        if active[(start + k) % n] {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    // a patch of k nodes spans about k elements (half an element beyond each end node)
    if best < CONTACT_PATCH_ELEMENTS {
        d.warn(format!(
            "the largest contact patch spans {best} of the window's {n} surface elements (fewer \
             than {CONTACT_PATCH_ELEMENTS}): the sliding steps sample few of its positions \
             between nodes, an error of mu_hys that the energy check does not see; raise \
             numerics.elements_per_wavelength"
        ));
    }
}

/// RMS slope of a window above which the small-strain model gets a warning.
pub const RMS_SLOPE_LIMIT: f64 = 0.5;

/// Spread of the local contact pressures `(p_98 - p_2) / |G*|` (at the sliding frequency of
/// the window's shortest wavelength) above which the small-strain model gets a warning.
pub const LOCAL_STRAIN_LIMIT: f64 = 3.0;

/// The rms slope of a periodic window (central differences, periodic).
pub fn rms_slope(profile: &Profile) -> f64 {
    let n = profile.z.len();
    if n < 2 {
        return 0.0;
    }
    let s: f64 = (0..n)
        .map(|i| {
            let d = (profile.z[(i + 1) % n] - profile.z[(i + n - 1) % n]) / (2.0 * profile.dx);
            d * d
        })
        .sum();
    (s / n as f64).sqrt()
}

/// The convergence checks of a time-stepped run (see the module doc): the run's diagnostics
/// with `periodic_error`, `energy_gap` and the status. `slides`: the run had a sliding phase;
/// `periods`: sliding periods run; `tolerance`: `numerics.periodic_tolerance`.
pub fn time_stepped(
    mu_hys: f64,
    mu_energy: f64,
    slides: bool,
    periodic_error: f64,
    periods: usize,
    tolerance: f64,
) -> Diagnostics {
    let mut d = Diagnostics {
        energy_gap: energy_gap(mu_hys, mu_energy),
        periodic_error: slides.then_some(periodic_error),
        ..Diagnostics::default()
    };
    if !slides {
        return d;
    }
    if !periodic_error.is_finite() {
        d.not_converged(format!(
            "the sliding phase ended after {periods} period(s) without an estimate of its \
             periodic error (two periods at least): raise numerics.sliding_periods"
        ));
    } else if periodic_error > PERIODIC_ERROR_LIMIT {
        d.not_converged(format!(
            "periodic error {periodic_error:.2e} after {periods} sliding periods, above the \
             limit {PERIODIC_ERROR_LIMIT:.0e}: not periodic yet, raise numerics.sliding_periods"
        ));
    } else if periodic_error > tolerance {
        d.warn(format!(
            "periodic error {periodic_error:.2e} after {periods} sliding periods, above \
             numerics.periodic_tolerance = {tolerance:.0e}"
        ));
    } else if periods < 3 {
        d.warn(format!(
            "periodic error {periodic_error:.2e} is the last change of {periods} sliding \
             periods (three give the geometric estimate): raise numerics.sliding_periods"
        ));
    }
    let resolved = (mu_energy - mu_hys).abs() <= MU_FLOOR;
    match d.energy_gap {
        Some(g) if !resolved && (!g.is_finite() || g.abs() > ENERGY_GAP_LIMIT) => {
            d.not_converged(format!(
                "energy gap mu_energy / mu_hys - 1 = {g:+.3e} (mu_hys {mu_hys:.4e}, mu_energy \
                 {mu_energy:.4e}), beyond +-{ENERGY_GAP_LIMIT}: the mesh or the time step does \
                 not resolve this run; raise numerics.elements_per_wavelength and \
                 numerics.steps_per_wavelength"
            ))
        }
        Some(g) if !resolved && g.abs() > ENERGY_GAP_WARNING => d.warn(format!(
            "energy gap mu_energy / mu_hys - 1 = {g:+.3e}, beyond +-{ENERGY_GAP_WARNING}: the \
             run's mesh or time-step error is of that order"
        )),
        _ => {}
    }
    if mu_hys < -MU_FLOOR && d.status != Status::NotConverged {
        d.not_converged(format!(
            "mu_hys = {mu_hys:.4e} < 0 on a passive block: the run is not resolved"
        ));
    }
    d
}

/// `mu_energy / mu_hys - 1`; `None` where both are zero (an elastic frictionless scene, zero
/// by construction).
pub fn energy_gap(mu_hys: f64, mu_energy: f64) -> Option<f64> {
    if mu_hys == 0.0 && mu_energy == 0.0 {
        None
    } else {
        Some(mu_energy / mu_hys - 1.0)
    }
}

/// The small-strain model's limits met by a window (see the module doc): warnings naming the
/// figures, empty for the finite-strain model or within the limits. `rms_slope` of the window;
/// `spread` the local contact pressures' `p_98 - p_2` (Pa) over the scale's runs;
/// `shear_modulus` `|G*|` at the window's shortest wavelength's sliding frequency (Pa);
/// `remedy` ends each warning ([`FINITE_STRAIN_REMEDY`] where the scene chose small strain).
pub fn small_strain_limits(
    model: Model,
    rms_slope: f64,
    spread: f64,
    shear_modulus: f64,
    remedy: &str,
) -> Vec<String> {
    let mut out = Vec::new();
    if model != Model::SmallStrain {
        return out;
    }
    if rms_slope > RMS_SLOPE_LIMIT {
        out.push(format!(
            "small-strain model on a window of rms slope {rms_slope:.2} (limit \
             {RMS_SLOPE_LIMIT}): the finite-strain model may differ by 5 % or more; {remedy}"
        ));
    }
    let strain = spread / shear_modulus;
    if strain > LOCAL_STRAIN_LIMIT {
        out.push(format!(
            "small-strain model at local contact pressures spread over {strain:.2} |G*| \
             (p_98 - p_2, limit {LOCAL_STRAIN_LIMIT}): large local strains, the finite-strain \
             model may differ by several per cent; {remedy}"
        ));
    }
    out
}

/// The end of a small-strain limit's warning where the scene chose the small-strain model.
pub const FINITE_STRAIN_REMEDY: &str = "use numerics.model = \"finite_strain\" to know";

/// The end of a small-strain limit's warning on a finer scale that the scene meant to solve
/// with finite strain, solved with small strain because its table ran past its time budget.
pub const TABLE_BUDGET_REMEDY: &str = "the scene's model is finite strain, and a larger \
     numerics.table_time_budget lets this scale's finite-strain table run";

/// The spread `p_98 - p_2` of a run's local contact pressures (Pa).
pub fn pressure_spread(result: &MicroResult) -> f64 {
    let q = result.local_pressure_quantiles;
    q[3] - q[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_of_a_time_stepped_run() {
        let status = |mu: f64, mue: f64, pe: f64, periods: usize| {
            time_stepped(mu, mue, true, pe, periods, 1e-3).status
        };
        assert_eq!(status(0.1, 0.1003, 1e-4, 5), Status::Ok);
        assert_eq!(status(0.1, 0.106, 1e-4, 5), Status::Warning);
        assert_eq!(status(0.1, 0.121, 1e-4, 5), Status::NotConverged);
        assert_eq!(status(0.1, 0.1, 5e-3, 20), Status::Warning);
        assert_eq!(status(0.1, 0.1, 2e-2, 20), Status::NotConverged);
        assert_eq!(status(0.1, 0.1, 1e-4, 2), Status::Warning);
        assert_eq!(status(0.1, 0.1, f64::INFINITY, 1), Status::NotConverged);
        assert_eq!(status(-1e-3, 1e-3, 1e-4, 5), Status::NotConverged);
        // zero to round-off: no judgement of the gap or the sign
        assert_eq!(status(-1e-13, 1e-12, 1e-4, 5), Status::Ok);
        // elastic frictionless: nothing slides, nothing to judge
        let d = time_stepped(0.0, 0.0, false, 0.0, 0, 1e-3);
        assert_eq!(
            (d.status, d.energy_gap, d.periodic_error),
            (Status::Ok, None, None)
        );
    }

    #[test]
    fn small_strain_limits_name_their_figures() {
        assert!(
            small_strain_limits(Model::FiniteStrain, 2.0, 10.0, 1.0, FINITE_STRAIN_REMEDY)
                .is_empty()
        );
        assert!(
            small_strain_limits(Model::SmallStrain, 0.4, 2.0, 1.0, FINITE_STRAIN_REMEDY).is_empty()
        );
        let w = small_strain_limits(Model::SmallStrain, 0.6, 4.0, 1.0, FINITE_STRAIN_REMEDY);
        assert_eq!(w.len(), 2);
        assert!(w[0].contains("0.60") && w[1].contains("4.00"), "{w:?}");
        assert!(w.iter().all(|w| w.ends_with(FINITE_STRAIN_REMEDY)), "{w:?}");
        let w = small_strain_limits(Model::SmallStrain, 0.6, 4.0, 1.0, TABLE_BUDGET_REMEDY);
        assert!(w.iter().all(|w| w.ends_with(TABLE_BUDGET_REMEDY)), "{w:?}");
    }

    #[test]
    fn contact_patch_counts_across_the_periodic_end() {
        let warned = |active: &[bool]| {
            let mut d = Diagnostics::default();
            contact_patch(&mut d, active);
            d.warnings.first().cloned()
        };
        let t = true;
        let f = false;
        // a patch of 4 nodes that wraps over the window's end: no warning
        assert_eq!(warned(&[t, t, f, f, f, f, t, t]), None);
        // the largest of two patches spans 3 elements
        let w = warned(&[t, f, t, t, t, f, f, f]).expect("a warning");
        assert!(w.contains("spans 3 of the window's 8"), "{w}");
        // full contact and no contact say nothing
        assert_eq!(warned(&[t; 8]), None);
        assert_eq!(warned(&[f; 8]), None);
    }
}
