//! The scale chain (PHYSICS.md section 5): each scale's periodic FE window, solved from the
//! micro scale up, and the per-scale results.
//!
//! One scale: the scene's profile, band-limited to the shortest wavelength, is the FE window.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use crate::scene::{Scene, SurfaceSpec};
use crate::solver::{self, MicroProblem, Progress, Sample, SolverError};
use crate::surface::{self, Profile};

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
    /// Friction of this scale, including the hysteresis of all finer scales.
    pub mu_hys: f64,
    pub mu_energy: f64,
    /// A/A0 of this scale alone.
    pub contact_area_ratio: f64,
    pub newton_iterations: usize,
    pub cutbacks: usize,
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
}

/// The prepared chain of a scene: windows per scale, coarsest first.
#[derive(Debug, Clone)]
pub struct Chain<'a> {
    scene: &'a Scene,
    pub windows: Vec<ScaleWindow>,
}

/// Most surface elements a single FE window may need before rfx asks for cut-offs or a window.
pub const MAX_WAVELENGTHS_PER_WINDOW: f64 = 256.0;

impl<'a> Chain<'a> {
    pub fn new(scene: &'a Scene) -> Result<Chain<'a>, String> {
        if !scene.scales.cutoffs.is_empty() {
            return Err(
                "multi-scale scenes (scales.cutoffs not empty) are not available yet".into(),
            );
        }
        let window = match &scene.surface {
            SurfaceSpec::Sinusoid { terms } => ScaleWindow {
                profile: scene.profile.clone(),
                longest_wavelength: terms[0].1,
                shortest_wavelength: terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min),
            },
            _ => {
                let p = &scene.profile;
                let short = scene
                    .scales
                    .shortest_wavelength
                    .unwrap_or_else(|| surface::default_shortest_wavelength(p.dx));
                let waves = p.len() / short;
                if waves > MAX_WAVELENGTHS_PER_WINDOW {
                    return Err(format!(
                        "the window ({:.3e} m) holds {waves:.0} shortest wavelengths ({short:.3e} m): more than \
                         {MAX_WAVELENGTHS_PER_WINDOW} for one FE scale; set scales.cutoffs, a shorter \
                         surface.window or a longer scales.shortest_wavelength",
                        p.len()
                    ));
                }
                let points = ((p.len() / short) * 16.0).ceil().max(64.0) as usize;
                let profile = surface::band_window(p, 0.0, p.len(), None, short, points)
                    .map_err(|e| e.to_string())?;
                ScaleWindow {
                    profile,
                    longest_wavelength: p.len(),
                    shortest_wavelength: short,
                }
            }
        };
        Ok(Chain {
            scene,
            windows: vec![window],
        })
    }

    /// Solve one velocity through all scales.
    pub fn solve_velocity(
        &self,
        velocity: f64,
        on_progress: &mut dyn FnMut(usize, &Progress),
        cancel: &AtomicBool,
    ) -> Result<PointResult, ChainError> {
        let w = &self.windows[0];
        let problem = MicroProblem {
            profile: w.profile.clone(),
            material: self.scene.material.clone(),
            temperature: self.scene.conditions.temperature,
            pressure: self.scene.conditions.pressure,
            velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics: self.scene.numerics.clone(),
            local_law: None,
        };
        let r = solver::solve(&problem, &mut |p: &Progress| on_progress(0, p), cancel)?;
        let scale = ScaleResult {
            scale: 1,
            longest_wavelength: w.longest_wavelength,
            shortest_wavelength: w.shortest_wavelength,
            window_length: w.profile.len(),
            mu_hys: r.mu_hys,
            mu_energy: r.mu_energy,
            contact_area_ratio: r.contact_area_ratio,
            newton_iterations: r.stats.newton_iterations,
            cutbacks: r.stats.cutbacks,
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
}
