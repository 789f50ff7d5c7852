//! Running a scene: the velocity sweep (points in parallel with rayon), adhesion on top of the
//! hysteresis results, and the result files of CONTRACT.md.
//!
//! `mu_total = mu_hys + mu_adh`, `mu_adh = tau(v a_T) (A/A0) / p0` (PHYSICS.md section 6), with
//! `A/A0` the real contact area at the finest resolution. A wet scene computes no adhesion.
//!
//! **How far `mu_adh` is physical.** `A/A0` keeps falling as finer roughness is resolved, so a
//! result whose chain stops above [`ADHESION_RESOLUTION`] (10 um) carries a warning that its
//! `mu_adh` is an upper bound (the area of the resolved band over-estimates the real one).
//!
//! **Phase realisations.** A scene continued below its measured range (`[scales] extend_to`)
//! with `extend_realisations = N` runs every velocity through `N` chains whose continued windows
//! differ in their random phases only (seeds `extend_seed + r`). The result's `mu_hys`,
//! `mu_energy`, `A/A0`, `mu_adh` and `mu_total` are the means over the realisations; their
//! spread (sample standard deviation, extremes, every value) is in
//! [`VelocityResult::realisations`]; the scales, time series, fields and diagnostics are those
//! of the first realisation (the diagnostics joined over all).

pub mod fit;
mod output;
mod progress;
mod shard;

pub use output::{
    DIAGNOSTICS_COLUMNS, MU_V_COLUMNS, merge_dirs, theory_points, write_run, write_theory,
};
pub use progress::{StderrProgress, earliest_end, progress_line};
pub use shard::Shard;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::multiscale::{self, ScaleResult};
use crate::scene::Scene;
use crate::solver::{Progress, Sample};

/// Shortest wavelength (m) the roughness must be resolved (or continued) down to for the real
/// contact area, and so `mu_adh`, to be taken as physical (PHYSICS.md section 6).
pub const ADHESION_RESOLUTION: f64 = 10e-6;

/// A continued scale whose window has an rms slope above this is flagged: the small-strain
/// model's linearised contact is far outside its small-slope range there.
pub const STEEP_CONTINUED_SLOPE: f64 = 1.0;

/// Mean and spread of one quantity over the phase realisations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    /// Sample standard deviation (`n - 1`); 0 for one realisation.
    pub std: f64,
    pub min: f64,
    pub max: f64,
    /// One value per realisation, in seed order.
    pub values: Vec<f64>,
}

impl Spread {
    pub fn of(values: Vec<f64>) -> Spread {
        let n = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Spread {
            mean,
            std,
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            values,
        }
    }
}

/// The spread of a velocity point over the continuation's phase realisations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Realisations {
    /// `extend_seed + r`, one per realisation.
    pub seeds: Vec<u64>,
    pub mu_hys: Spread,
    pub mu_energy: Spread,
    pub contact_area_ratio: Spread,
    pub mu_adh: Spread,
    pub mu_total: Spread,
}

/// One velocity point of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct VelocityResult {
    /// Index of the velocity in the scene's list.
    pub index: usize,
    /// m/s.
    pub velocity: f64,
    /// p0 (Pa).
    pub pressure: f64,
    pub mu_hys: f64,
    pub mu_adh: f64,
    pub mu_total: f64,
    /// A/A0 at the finest resolution.
    pub contact_area_ratio: f64,
    /// Friction from the dissipated energy (the check on mu_hys).
    pub mu_energy: f64,
    /// Adhesive shear stress tau(v) used (Pa); 0 when wet.
    pub adhesion_shear_stress: f64,
    pub wall_seconds: f64,
    /// Per-scale values, coarsest first.
    pub scales: Vec<ScaleResult>,
    /// How far to trust this result (CONTRACT.md `diagnostics`).
    pub diagnostics: crate::results::Diagnostics,
    /// Mean and spread over the phase realisations of a continued scene
    /// (`extend_realisations > 1`); the values above are then the means.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realisations: Option<Realisations>,
    /// The coarsest scale's time series.
    #[serde(skip)]
    pub timeseries: Vec<Sample>,
    /// The coarsest scale's contact pressure at the end of the run: (x m, p Pa).
    #[serde(skip)]
    pub pressure_field: Vec<(f64, f64)>,
}

/// What a sweep reports while it runs.
#[derive(Debug, Clone)]
pub enum SweepEvent {
    /// The sweep starts with `points` velocity points.
    Started { points: usize },
    /// Solver progress of one point on one scale.
    Progress {
        index: usize,
        velocity: f64,
        scale: usize,
        progress: Progress,
    },
    /// One velocity point is finished.
    PointDone(Box<VelocityResult>),
}

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("velocity {velocity} m/s: {reason}")]
    Solver { velocity: f64, reason: String },
    #[error("cancelled")]
    Cancelled,
}

/// The results of a sweep (or its shard), ordered by velocity index.
#[derive(Debug, Clone, Serialize)]
pub struct RunOutcome {
    pub results: Vec<VelocityResult>,
    /// The velocity points whose solve failed (no result to write), ordered by index: the
    /// other points are kept, and `rfx run` writes them and then exits 1.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failures: Vec<PointFailure>,
    /// Which shard this is, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
}

/// A velocity point whose solve failed, with the solver's message.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PointFailure {
    /// Index into `conditions.velocities`.
    pub index: usize,
    pub velocity: f64,
    pub reason: String,
}

/// The points of a sweep split into results and failures (each ordered as given); a
/// cancellation cancels the whole sweep.
fn split_failures<T>(
    points: Vec<(usize, f64, Result<T, SweepError>)>,
) -> Result<(Vec<T>, Vec<PointFailure>), SweepError> {
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for (index, velocity, r) in points {
        match r {
            Ok(t) => ok.push(t),
            Err(SweepError::Cancelled) => return Err(SweepError::Cancelled),
            Err(SweepError::Solver { reason, .. }) => failed.push(PointFailure {
                index,
                velocity,
                reason,
            }),
        }
    }
    Ok((ok, failed))
}

/// Adhesion on top of a hysteresis result (PHYSICS.md section 6).
pub fn adhesive_friction(scene: &Scene, velocity: f64, area: f64) -> (f64, f64) {
    match &scene.adhesion {
        None => (0.0, 0.0),
        Some(law) => {
            let a_t = scene.material.shift_factor(scene.conditions.temperature);
            let tau = law.shear_stress(velocity, a_t);
            (tau * area / scene.conditions.pressure, tau)
        }
    }
}

impl VelocityResult {
    /// The result of velocity `index` of `scene` from its chain point, adhesion added
    /// ([`adhesive_friction`]); the point's fields are dropped (take them first if needed).
    pub fn new(
        scene: &Scene,
        index: usize,
        velocity: f64,
        point: multiscale::PointResult,
        wall_seconds: f64,
    ) -> VelocityResult {
        VelocityResult::from_realisations(scene, index, velocity, vec![point], wall_seconds)
    }

    /// The result of velocity `index` from one chain point per phase realisation (realisation
    /// `r` from [`multiscale::Chain::realisation`]`(scene, r)`, in order; at least one): the means
    /// and, for more than one, their spread (see the module doc). Adhesion is added per
    /// realisation, and the diagnostics carry the warnings of [`adhesion_warnings`] and
    /// [`continuation_warnings`].
    ///
    /// # Panics
    /// When `points` is empty.
    pub fn from_realisations(
        scene: &Scene,
        index: usize,
        velocity: f64,
        points: Vec<multiscale::PointResult>,
        wall_seconds: f64,
    ) -> VelocityResult {
        assert!(!points.is_empty(), "a velocity point needs a chain result");
        let n = points.len();
        let adh: Vec<(f64, f64)> = points
            .iter()
            .map(|p| adhesive_friction(scene, velocity, p.contact_area_ratio))
            .collect();
        let tau = adh[0].1;
        let realisations = (n > 1).then(|| {
            let seed = scene.scales.extension.as_ref().map_or(0, |e| e.seed);
            let of = |f: &dyn Fn(usize) -> f64| Spread::of((0..n).map(f).collect());
            Realisations {
                seeds: (0..n).map(|r| seed.wrapping_add(r as u64)).collect(),
                mu_hys: of(&|r| points[r].mu_hys),
                mu_energy: of(&|r| points[r].mu_energy),
                contact_area_ratio: of(&|r| points[r].contact_area_ratio),
                mu_adh: of(&|r| adh[r].0),
                mu_total: of(&|r| points[r].mu_hys + adh[r].0),
            }
        });
        let mean = |f: &dyn Fn(usize) -> f64| (0..n).map(f).sum::<f64>() / n as f64;
        let mu_hys = mean(&|r| points[r].mu_hys);
        let mu_energy = mean(&|r| points[r].mu_energy);
        let area = mean(&|r| points[r].contact_area_ratio);
        let mu_adh = mean(&|r| adh[r].0);
        let mut diagnostics = points[0].diagnostics.clone();
        for p in &points[1..] {
            diagnostics.merge(&p.diagnostics);
        }
        let first = points.into_iter().next().expect("checked non-empty");
        for w in adhesion_warnings(scene, &first.scales, mu_adh, area) {
            diagnostics.warn(w);
        }
        VelocityResult {
            index,
            velocity,
            pressure: scene.conditions.pressure,
            mu_hys,
            mu_adh,
            mu_total: mu_hys + mu_adh,
            contact_area_ratio: area,
            mu_energy,
            adhesion_shear_stress: tau,
            wall_seconds,
            scales: first.scales,
            diagnostics,
            realisations,
            timeseries: first.timeseries,
            pressure_field: first.pressure_field,
        }
    }
}

/// The warning of a dry result whose chain stops above [`ADHESION_RESOLUTION`]: its `mu_adh`
/// is an upper bound. Empty for a wet scene or a chain that reaches 10 um.
pub fn adhesion_warnings(
    scene: &Scene,
    scales: &[ScaleResult],
    mu_adh: f64,
    area: f64,
) -> Vec<String> {
    if scene.adhesion.is_none() {
        return Vec::new();
    }
    let finest = scales
        .iter()
        .map(|s| s.shortest_wavelength)
        .fold(f64::INFINITY, f64::min);
    if finest <= ADHESION_RESOLUTION * (1.0 + 1e-9) {
        return Vec::new();
    }
    vec![format!(
        "mu_adh = {mu_adh:.3} is an upper bound: A/A0 = {area:.3e} comes from the roughness down \
         to {:.1} um only, and the real contact area that carries adhesion needs it down to \
         about {:.0} um or below (lower scales.shortest_wavelength, or continue the PSD with \
         scales.extend_to)",
        finest * 1e6,
        ADHESION_RESOLUTION * 1e6
    )]
}

/// Warnings about the continued scales of `chain` that hold for every velocity: the model they
/// run with when the scene asked for finite strain, and windows steeper than
/// [`STEEP_CONTINUED_SLOPE`].
pub fn continuation_warnings(scene: &Scene, chain: &multiscale::Chain) -> Vec<String> {
    let mut out = Vec::new();
    let n = chain.windows.len();
    let continued: Vec<(usize, &multiscale::ScaleWindow)> = chain
        .windows
        .iter()
        .enumerate()
        .filter(|(_, w)| w.continued)
        .map(|(i, w)| (n - i, w))
        .collect();
    if continued.is_empty() {
        return out;
    }
    if scene.numerics.model == crate::solver::Model::FiniteStrain {
        out.push(format!(
            "the {} continued scale(s) ran with the small-strain model solved for its steady \
             state, not the scene's finite-strain model",
            continued.len()
        ));
    }
    for (number, w) in continued {
        let p = &w.profile;
        let slope = crate::surface::stats::rms_slope(&p.z, p.dx);
        if slope > STEEP_CONTINUED_SLOPE {
            out.push(format!(
                "continued scale {number} ({:.2e} m to {:.2e} m): rms slope {slope:.2}, beyond \
                 the small-slope range of the small-strain contact (linearised in the slope): \
                 its hysteresis and contact area are indicative only",
                w.shortest_wavelength, w.longest_wavelength
            ));
        }
    }
    out
}

/// One velocity point of `scene` through `chains` ([`realisation_chains`]), for a caller whose
/// progress callback is not `Sync` (the explorer's worker): each realisation's chain solved
/// with [`multiscale::Chain::solve_velocity`], the result of [`VelocityResult::from_realisations`]
/// with [`continuation_warnings`] added, as [`run_scene`] makes it; and the first realisation's
/// coarsest-scale fields for the views.
pub fn solve_point(
    scene: &Scene,
    chains: &[multiscale::Chain],
    index: usize,
    on_progress: &mut dyn FnMut(usize, &Progress),
    cancel: &AtomicBool,
) -> Result<(VelocityResult, Option<Box<crate::solver::MicroResult>>), SweepError> {
    let velocity = scene.conditions.velocities[index];
    let start = Instant::now();
    let mut points = Vec::with_capacity(chains.len());
    for chain in chains {
        let p = chain
            .solve_velocity(velocity, on_progress, cancel)
            .map_err(|e| match e {
                multiscale::ChainError::Cancelled => SweepError::Cancelled,
                multiscale::ChainError::Solver(reason) => SweepError::Solver { velocity, reason },
            })?;
        points.push(p);
    }
    let fields = points.first_mut().and_then(|p| p.fields.take());
    let mut r = VelocityResult::from_realisations(
        scene,
        index,
        velocity,
        points,
        start.elapsed().as_secs_f64(),
    );
    if let Some(chain) = chains.first() {
        for w in continuation_warnings(scene, chain) {
            r.diagnostics.warn(w);
        }
    }
    Ok((r, fields))
}

/// The chains of `scene`'s phase realisations ([`multiscale::Chain::realisation`]); one for a
/// scene without continuation.
pub fn realisation_chains(scene: &Scene) -> Result<Vec<multiscale::Chain<'_>>, String> {
    let n = scene
        .scales
        .extension
        .as_ref()
        .map_or(1, |e| e.realisations);
    (0..n)
        .map(|r| multiscale::Chain::realisation(scene, r))
        .collect()
}

/// Run the velocity sweep of `scene` (or the shard of it), points in parallel.
pub fn run_scene(
    scene: &Scene,
    shard: Option<Shard>,
    observer: &(dyn Fn(&SweepEvent) + Sync),
    cancel: &AtomicBool,
) -> Result<RunOutcome, SweepError> {
    let chains = realisation_chains(scene).map_err(|reason| SweepError::Solver {
        velocity: scene.conditions.velocities[0],
        reason,
    })?;
    let chain_warnings = continuation_warnings(scene, &chains[0]);
    let indices: Vec<usize> = (0..scene.conditions.velocities.len())
        .filter(|i| shard.is_none_or(|s| s.contains(*i)))
        .collect();
    observer(&SweepEvent::Started {
        points: indices.len(),
    });
    // The first point alone, with every core on its table points (so that it is out as soon
    // as possible: a user sees a result while the rest run), then the others in parallel.
    let one = |&index: &usize| -> Result<VelocityResult, SweepError> {
        let velocity = scene.conditions.velocities[index];
        let start = Instant::now();
        let on_progress = |scale: usize, p: &Progress| {
            observer(&SweepEvent::Progress {
                index,
                velocity,
                scale,
                progress: p.clone(),
            })
        };
        // the phase realisations side by side: each chain's own parallelism (its table
        // points) leaves cores idle between its scales, which run one after the other
        let points = chains
            .par_iter()
            .map(|chain| chain.solve_velocity_sync(velocity, &on_progress, cancel))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| match e {
                multiscale::ChainError::Cancelled => SweepError::Cancelled,
                multiscale::ChainError::Solver(reason) => SweepError::Solver { velocity, reason },
            })?;
        let mut r = VelocityResult::from_realisations(
            scene,
            index,
            velocity,
            points,
            start.elapsed().as_secs_f64(),
        );
        for w in &chain_warnings {
            r.diagnostics.warn(w.clone());
        }
        observer(&SweepEvent::PointDone(Box::new(r.clone())));
        Ok(r)
    };
    let velocity = |i: usize| scene.conditions.velocities[i];
    let mut points = Vec::with_capacity(indices.len());
    if let Some(&first) = indices.first() {
        let r = one(&first);
        if matches!(r, Err(SweepError::Cancelled)) {
            return Err(SweepError::Cancelled);
        }
        points.push((first, velocity(first), r));
        let rest: Vec<_> = indices[1..]
            .par_iter()
            .map(|i| (*i, velocity(*i), one(i)))
            .collect();
        points.extend(rest);
    }
    let (mut results, failures) = split_failures(points)?;
    results.sort_by_key(|r| r.index);
    Ok(RunOutcome {
        results,
        failures,
        shard,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_points_are_kept_apart_and_a_cancel_cancels() {
        let fail = |v: f64| SweepError::Solver {
            velocity: v,
            reason: format!("no convergence at {v}"),
        };
        let (ok, failed) = split_failures(vec![
            (0, 1e-4, Err(fail(1e-4))),
            (1, 1e-3, Ok("a")),
            (2, 1e-2, Err(fail(1e-2))),
        ])
        .unwrap();
        assert_eq!(ok, vec!["a"]);
        assert_eq!(
            failed
                .iter()
                .map(|f| (f.index, f.velocity))
                .collect::<Vec<_>>(),
            vec![(0, 1e-4), (2, 1e-2)]
        );
        assert_eq!(failed[1].reason, "no convergence at 0.01");
        let cancelled = split_failures(vec![
            (0, 1e-4, Ok(1)),
            (1, 1e-3, Err(SweepError::Cancelled)),
        ]);
        assert!(matches!(cancelled, Err(SweepError::Cancelled)));
    }
}
