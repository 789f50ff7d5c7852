//! Running a scene: the velocity sweep (points in parallel with rayon), adhesion on top of the
//! hysteresis results, and the result files of CONTRACT.md.
//!
//! `mu_total = mu_hys + mu_adh`, `mu_adh = tau(v a_T) (A/A0) / p0` (PHYSICS.md section 6), with
//! `A/A0` the real contact area at the finest resolution. A wet scene computes no adhesion.

mod output;
mod progress;
mod shard;

pub use output::{
    DIAGNOSTICS_COLUMNS, MU_V_COLUMNS, merge_dirs, theory_points, write_run, write_theory,
};
pub use progress::{StderrProgress, progress_line};
pub use shard::Shard;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::multiscale::{self, ScaleResult};
use crate::scene::Scene;
use crate::solver::{Progress, Sample};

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
    /// Which shard this is, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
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
        let (mu_adh, tau) = adhesive_friction(scene, velocity, point.contact_area_ratio);
        VelocityResult {
            index,
            velocity,
            pressure: scene.conditions.pressure,
            mu_hys: point.mu_hys,
            mu_adh,
            mu_total: point.mu_hys + mu_adh,
            contact_area_ratio: point.contact_area_ratio,
            mu_energy: point.mu_energy,
            adhesion_shear_stress: tau,
            wall_seconds,
            scales: point.scales,
            diagnostics: point.diagnostics,
            timeseries: point.timeseries,
            pressure_field: point.pressure_field,
        }
    }
}

/// Run the velocity sweep of `scene` (or the shard of it), points in parallel.
pub fn run_scene(
    scene: &Scene,
    shard: Option<Shard>,
    observer: &(dyn Fn(&SweepEvent) + Sync),
    cancel: &AtomicBool,
) -> Result<RunOutcome, SweepError> {
    let chain = multiscale::Chain::new(scene).map_err(|reason| SweepError::Solver {
        velocity: scene.conditions.velocities[0],
        reason,
    })?;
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
        let point = chain
            .solve_velocity_sync(velocity, &on_progress, cancel)
            .map_err(|e| match e {
                multiscale::ChainError::Cancelled => SweepError::Cancelled,
                multiscale::ChainError::Solver(reason) => SweepError::Solver { velocity, reason },
            })?;
        let r = VelocityResult::new(scene, index, velocity, point, start.elapsed().as_secs_f64());
        observer(&SweepEvent::PointDone(Box::new(r.clone())));
        Ok(r)
    };
    let mut results = Vec::with_capacity(indices.len());
    if let Some(first) = indices.first() {
        results.push(one(first)?);
        let rest = indices[1..]
            .par_iter()
            .map(one)
            .collect::<Result<Vec<_>, SweepError>>()?;
        results.extend(rest);
    }
    results.sort_by_key(|r| r.index);
    Ok(RunOutcome { results, shard })
}
