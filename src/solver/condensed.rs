//! The elastic, small-strain, frictionless scene solved on the contact face of the FE block.
//!
//! Without Prony branches, with the small-strain model and without a local friction law the FE
//! block is linear: all the nonlinearity is the contact inequality on the bottom face. The block
//! is therefore condensed exactly onto that face (static condensation, a Schur complement of the
//! FE stiffness) and the contact is solved there. Nothing of the FE discretisation is replaced:
//! same mesh ([`super::problem::block_mesh`]), same Q1/P0 element ([`super::element`]), same
//! boundary conditions (periodic sides, top `u_x = 0`, `u_y = w` of the loaded plate).
//!
//! **Contact on the face**, small-slope kinematics (the consistent linearisation of the small
//! strain model, and the model of Westergaard's solution and of boundary-element codes such as
//! tamaas): vertical nodal forces `F_i >= 0` (N/m) on the bottom nodes at their reference
//! positions `x_i = i h`, the vertical face displacement `u = w + C F` (`C` the circulant
//! compliance, applied by FFT), the gap `g_i = y0 + u_i - z(x_i) >= 0`, `g_i F_i = 0`,
//! `sum F_i = p0 L`. This is the quadratic programme `min 1/2 F.C F - F.(z - y0)` over
//! `F >= 0, sum F = p0 L` (the approach `w` is its multiplier), solved by the constrained
//! conjugate gradient of Polonsky and Keer (Wear 231, 1999). The full FE of the same scene
//! (`numerics.small_strain_solver = "full"`) keeps the normal gap to the road at the current node
//! positions and the normal direction of the contact force; the two differ by terms of the order
//! of the squared slope.
//!
//! As in the full FE the load is applied in `ramp_steps` steps (each started from the last
//! solution) so that the time series shows the contact growing with the load; the result at full
//! load does not depend on the path (unique solution of a strictly convex programme). The
//! horizontal force is zero (vertical contact forces), and so is `mu_hys`.

use std::sync::atomic::{AtomicBool, Ordering};

use super::contact::contact_length;
use super::face_compliance::FaceCompliance;
use super::numerics::{ElasticSolver, Model};
use super::polonsky_keer::{FaceContact, polonsky_keer};
use super::problem::{
    DeformedMesh, FaceSetup, MicroProblem, MicroResult, Phase, Progress, Sample, SolverError,
    Stats, next_run, quantiles, sliding_step,
};

/// Whether `problem` is solved here: small strain, no branch with a modulus, no local friction
/// law, and `numerics.small_strain_solver` not `"full"`.
pub fn applies(problem: &MicroProblem) -> bool {
    let n = &problem.numerics;
    n.model == Model::SmallStrain
        && n.small_strain_solver() == ElasticSolver::Condensed
        && problem.local_law.is_none()
        && problem
            .material
            .branches
            .iter()
            .all(|b| b.shear_modulus <= 0.0)
}

/// Runs an elastic small-strain frictionless problem ([`applies`]) on the condensed face; the
/// result has the shape of the full solver's.
pub fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    let FaceSetup {
        start,
        mesh,
        nx,
        ny,
        l,
        h,
        material,
        road,
        xs,
        load: fz_target,
    } = FaceSetup::new(problem)?;
    let num = &problem.numerics;
    let comp = FaceCompliance::new(&mesh, material.shear_modulus, material.bulk_modulus)
        .ok_or_else(|| SolverError::Invalid("degenerate element row".into()))?;
    let z: Vec<f64> = xs.iter().map(|x| road.eval(*x).0).collect();
    let y0 = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let heights: Vec<f64> = z.iter().map(|z| z - y0).collect();
    // the time axis of the full solver's ramp
    let n_ramp = num.ramp_steps();
    let ramp_time = num
        .ramp_time
        .unwrap_or(n_ramp as f64 * sliding_step(problem, l).1);
    let tol = num.newton_tolerance();
    let max_it = 50 * nx.max(20);
    let run = next_run();
    let mut timeseries = Vec::with_capacity(n_ramp);
    let mut iterations = 0;
    let mut last: Option<FaceContact> = None;
    let mut report: Option<Progress> = None;
    let area_of = |c: &FaceContact| {
        let active: Vec<bool> = c.force.iter().map(|f| *f > 0.0).collect();
        contact_length(&xs, l, &active, &c.gap) / l
    };
    for k in 1..=n_ramp {
        if cancel.load(Ordering::Relaxed) {
            return Err(SolverError::Cancelled);
        }
        let load = fz_target * k as f64 / n_ramp as f64;
        let time = ramp_time * k as f64 / n_ramp as f64;
        let c = polonsky_keer(
            &|f| comp.apply(f),
            &heights,
            load,
            last.as_ref().map(|c| &c.force[..]),
            tol,
            max_it,
            cancel,
        )
        .map_err(|reason| SolverError::face_failure(cancel, Phase::Compression, k, time, reason))?;
        iterations += c.iterations;
        let area = area_of(&c);
        timeseries.push(Sample {
            time,
            sliding_distance: 0.0,
            fx: 0.0,
            fz: load,
            mu: 0.0,
            area,
        });
        let p = Progress {
            phase: Phase::Compression,
            step: k,
            fraction: k as f64 / n_ramp as f64,
            least_fraction: 1.0,
            time,
            sliding_distance: 0.0,
            mu: 0.0,
            area,
            run,
            pressure: problem.pressure,
            finished: false,
            repeated_at: None,
        };
        observer(&p);
        report = Some(p);
        last = Some(c);
    }
    let c = last.ok_or_else(|| SolverError::Invalid("numerics.ramp_steps = 0".into()))?;
    let area = area_of(&c);
    let pressure: Vec<(f64, f64)> = xs.iter().zip(&c.force).map(|(x, f)| (*x, f / h)).collect();
    let visited = c
        .force
        .iter()
        .filter(|f| **f > 0.0)
        .map(|f| f / h)
        .collect();
    // the deformed block: the clamped field plus the plate's translation
    let field = comp.field(&c.force);
    let deformed = DeformedMesh::build(
        &mesh,
        y0,
        &road,
        0.0,
        |i, j| {
            let u = field[j * nx + i % nx];
            [u[0], u[1] + c.approach]
        },
        vec![0.0; mesh.elements()],
        vec![0.0; mesh.elements()],
    );
    let stats = Stats {
        steps: n_ramp,
        elements_per_wavelength: num.elements_per_wavelength(),
        newton_iterations: iterations,
        wall_seconds: start.elapsed().as_secs_f64(),
        dofs: mesh.unknowns(),
        elements: mesh.elements(),
        condensed: true,
        ..Stats::default()
    };
    if let Some(mut p) = report.take() {
        p.finished = true;
        p.fraction = 1.0;
        observer(&p);
    }
    Ok(MicroResult {
        sub_band_mu: None,
        pending_fields: None,
        mu_hys: 0.0,
        mu_energy: 0.0,
        mu_energy_friction: 0.0,
        contact_area_ratio: area,
        fine_contact_area_ratio: None,
        local_pressure_quantiles: quantiles(visited),
        period_mu: Vec::new(),
        periodic_error: 0.0,
        hold_time: 0.0,
        block_height: mesh.ys[ny],
        timeseries,
        pressure,
        gap: c.gap,
        mesh: deformed,
        stats,
        diagnostics: crate::results::Diagnostics::default(),
    })
}
