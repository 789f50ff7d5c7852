//! Steady sliding of the small-strain block, solved directly for its periodic steady state.
//!
//! In periodic steady sliding every field of the small-strain model is a wave travelling with
//! the road, `f(x - v t)`: the transient solver (`super::micro`) time-steps towards this state
//! over several periods, and its time step (steps per shortest wavelength) limits the accuracy
//! of `mu_hys` on rough windows. Here the state is computed directly. A Fourier mode
//! `exp(i q x)` of the node rows (`q = 2 pi k / L`) then varies in time as
//! `exp(-i q v t)`, so each Maxwell branch answers it with its complex modulus at
//! `omega = -q v`, and the deviatoric stress of the mode is `2 G*(omega) e`
//! (`G*(omega) = G_eq + sum G_i i omega tau_i / (1 + i omega tau_i)`, PHYSICS.md section 3, at
//! the scene temperature). Mode by mode the FE block is the elastic one of
//! [`super::condensed`] with `G` replaced by `G*(omega_k)`: the same mesh, the same Q1/P0 element
//! tangents (`G K_dev + K K_vol`), the same boundary conditions, condensed exactly onto the
//! contact face. Nothing is time-stepped, so there is no time-step error, no compression or hold
//! history and no transient: the result is the limit of the transient small-strain solver as its
//! step goes to zero and its periods to infinity (checked in `tests/solver_steady.rs`).
//!
//! **Contact on the face**: see [`super::steady_contact`] (the linear complementarity problem
//! of the steady state and its solution).
//!
//! **A contact layer in series (internal, the coupling investigation of issue 13).** With
//! `numerics.interface_compliance = d` (m/Pa) a node at the local pressure `p` stands `d p`
//! further from the road than the block's face: the contact operator is `C + (d / h) I`
//! ([`FaceCompliance::with_interface`]). With `numerics.interface_layer` the layer's
//! compression is a nondecreasing `delta(p)`, split into `D p` in the operator (`D` half its
//! largest slope) and `delta(p) - D p` in the heights, found by fixed-point rounds with the
//! local law's friction (each contracts by at least `D / (c_min + D)`). The layer is elastic
//! and does no net work over a period: `F_x` and the dissipation below are the block's and the
//! law's, unchanged.
//!
//! **Friction.** `mu_hys = F_x / F_z` with the road's force `F_x = -sum F_i du_i/dx`: its work
//! rate over `v`, the contact forces on the face times the face's velocity `du/dt = -v du/dx`
//! (spectral derivative of the face modes), the steady state's own time derivative. (The linear
//! theory's `-sum F_i z'(x_i)`, the road slope at the nodes, is the same where the contact is
//! resolved, since the contact nodes then follow the road; on a contact narrower than an element
//! it samples the slope beside the true contact point and gave a `mu` 200 times the
//! dissipation.) On a coarser scale the local law's tangential forces `T_i = mu(p_i) F_i phi(v)`
//! (every node slips at the sliding velocity) add to `F_x`; they are found by fixed-point
//! iteration with the normal contact. `mu_energy` is the time mean of the bulk dissipation
//! `sum_i |q_i|^2 / (2 G_i tau_i)` (the Maxwell overstresses
//! `q_i = 2 G_i (i omega tau_i / (1 + i omega tau_i)) e` of every mode at every Gauss point,
//! averaged over a period by Parseval's identity) plus the frictional work, over `F_z v`. The
//! two agree by the discrete energy balance of the steady state up to the sampling of the node
//! passage (a check of the solver, not of its resolution: `rfx convergence` measures that).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use num_complex::Complex64 as C64;

use super::contact::{contact_integral, contact_length};
use super::face_compliance::FaceCompliance;
use super::law::slip_factor;
use super::mesh::BlockMesh;
use super::numerics::{ElasticSolver, Model, Numerics};
use super::problem::{
    DeformedMesh, FaceSetup, MicroProblem, MicroResult, Phase, Progress, Sample, SolverError,
    Stats, next_run, quantiles,
};
use super::road::Road;
use super::steady_contact::{ContactCache, SteadyContact, steady_contact};
use super::steady_fields::{
    DRAW_COLUMNS, branch_powers, drawn_fields, modal_row_dissipation, mode_factors, row_geometry,
    time_domain_dissipation,
};

/// Road positions per node spacing whose steady states are averaged: the discrete state
/// depends on where the road's samples fall between the nodes, and its time mean over one
/// node passage (the whole period: a shift by a whole node spacing gives the same state) is
/// taken by this rule (rectangle rule of a periodic function, spectrally accurate).
pub const OFFSETS: usize = 4;

/// The steady state with the road advanced by `s`.
struct Offset {
    s: f64,
    y0: f64,
    mu: f64,
    /// Work rate of the local law at the slip velocity over `F_z v` (0 without one).
    friction: f64,
    area: f64,
    fine: Option<f64>,
    local: Vec<f64>,
    /// The spectra of the vertical and horizontal contact forces (the modal dissipation).
    fs: Vec<C64>,
    fxs: Option<Vec<C64>>,
    /// Modal node-row displacements `[j][k]` of every mode, for the time-domain energy check
    /// (empty past its budget).
    rows: Vec<Vec<[C64; 2]>>,
    contact: SteadyContact,
}

/// Largest time-domain energy check: road offsets x element rows x branches x node columns
/// (steps of 12 lanes each; about 2 s on one core). Past it (wide windows of
/// broad compounds) `mu_energy` is the modal dissipation and the result says so.
const TIME_DOMAIN_BUDGET: usize = 1 << 27;

/// `|mu_energy / mu_hys - 1|` above which a steady result carries a warning: the branches'
/// response to the steady state is not resolved along the rows (the gap falls with the square
/// of the element size, `tests/solver_steady.rs`; 1e-4 at 64 elements per wavelength on a
/// resolved contact).
pub const ENERGY_GAP_WARNING: f64 = 0.01;

/// Share of the modal dissipation that the branches, and separately the element rows, left
/// out of the time-domain check may carry together (their modal share is kept instead):
/// branches far from the window's frequencies and the deep rows of the block cost as much as
/// the others and carry almost nothing. The smallest are left out first, while their sum stays
/// within the share; what is checked independently is then at least `1 - 2 NEGLIGIBLE_SHARE`
/// of the dissipation, well inside the warning's 1 %.
const NEGLIGIBLE_SHARE: f64 = 1e-3;

/// Which of `values` (non-negative shares) are kept: the smallest are left out while their sum
/// stays within `share` of the total.
/// Node forces (N/m) on the nodes `xs` (spacing `h`, period `l`) from a contact pressure
/// `(x, p)` sampled at other nodes of the same period (another resolution's solution), by
/// periodic linear interpolation; `None` when it holds no positive pressure.
fn pressure_start(p: &[(f64, f64)], xs: &[f64], l: f64, h: f64) -> Option<Vec<f64>> {
    let n = p.len();
    if n < 2 || !p.iter().any(|(_, v)| *v > 0.0) {
        return None;
    }
    let f = xs
        .iter()
        .map(|&x| {
            let x = x.rem_euclid(l);
            // the last sample at or before x (periodically: the last one of the period)
            let k = p.partition_point(|(px, _)| *px <= x);
            let (a, b) = if k == 0 {
                ((p[n - 1].0 - l, p[n - 1].1), p[0])
            } else if k == n {
                (p[n - 1], (p[0].0 + l, p[0].1))
            } else {
                (p[k - 1], p[k])
            };
            let t = if b.0 > a.0 {
                (x - a.0) / (b.0 - a.0)
            } else {
                0.0
            };
            ((1.0 - t) * a.1 + t * b.1).max(0.0) * h
        })
        .collect::<Vec<f64>>();
    f.iter().any(|v| *v > 0.0).then_some(f)
}

fn significant(values: &[f64], share: f64) -> Vec<bool> {
    let total: f64 = values.iter().sum();
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|a, b| values[*a].total_cmp(&values[*b]));
    let mut keep = vec![true; values.len()];
    let mut left = 0.0;
    for i in order {
        if left + values[i] > share * total {
            break;
        }
        left += values[i];
        keep[i] = false;
    }
    keep
}

/// Largest modal field kept per road offset for the check: node rows x modes (32 bytes each).
const MAX_KEPT_ROWS: usize = 1 << 22;

/// Whether `problem` is solved here: small strain, `numerics.small_strain_solver` not
/// `"full"`, and a block that dissipates (a branch with a modulus) or a local friction law.
pub fn applies(problem: &MicroProblem) -> bool {
    solves(&problem.numerics)
        && (problem.local_law.is_some()
            || problem
                .material
                .branches
                .iter()
                .any(|b| b.shear_modulus > 0.0))
}

/// Whether scenes with these numerics are solved here when they slide: small strain and
/// `numerics.small_strain_solver` not `"full"`.
pub fn solves(n: &Numerics) -> bool {
    n.model == Model::SmallStrain && n.small_strain_solver() == ElasticSolver::Condensed
}
/// Runs a small-strain sliding problem ([`applies`]) for its periodic steady state; the result
/// has the shape of the transient solver's, with a time series of the (constant) steady state
/// over one period.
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
        load,
    } = FaceSetup::new(problem)?;
    let num = &problem.numerics;
    let v = problem.velocity;
    let t = problem.temperature;
    let omega = |k: usize| mode_frequency(k, l, v);
    let gstar = |k: usize| problem.material.complex_shear_modulus(omega(k), t);
    let trace = std::env::var_os("RFX_TRACE").is_some();
    let mut comp = FaceCompliance::viscoelastic(&mesh, material.bulk_modulus, &gstar)
        .ok_or_else(|| SolverError::Invalid("degenerate element row".into()))?;
    // a contact layer in series (numerics.interface_compliance, m/Pa): nodal force F = p h
    if let Some(d) = problem.numerics.interface_compliance {
        if !(d >= 0.0 && d.is_finite()) {
            return Err(SolverError::Invalid(format!(
                "interface compliance {d} m/Pa is not a finite value >= 0"
            )));
        }
        comp = comp.with_interface(d / h);
    }
    // a nonlinear layer: its linear part D p in the operator, the rest in the heights
    let layer = match &problem.numerics.interface_layer {
        Some(points) => {
            if problem.numerics.interface_compliance.is_some() {
                return Err(SolverError::Invalid(
                    "both a linear and a nonlinear interface layer".into(),
                ));
            }
            let layer = Layer::new(points).map_err(SolverError::Invalid)?;
            comp = comp.with_interface(layer.linear / h);
            Some(layer)
        }
        None => None,
    };
    // largest fixed-point rounds of the normal contact with the local law and the layer
    let max_rounds = if layer.is_some() { 20_000 } else { 100 };
    if trace {
        eprintln!(
            "steady: {nx} nodes x {ny} rows condensed in {:.3} s",
            start.elapsed().as_secs_f64()
        );
    }
    let tol = num.newton_tolerance();
    let not_converged =
        |reason: String| SolverError::face_failure(cancel, Phase::Sliding, 1, 0.0, reason);
    // friction of a coarser scale: every node slips at v, the regularised sign at the rate v
    let law = problem.local_law.as_deref();
    let phi = law.map_or(0.0, |l| {
        slip_factor(1.0, l.slip_regularisation, l.slip_regularisation).0
    });
    let branches: Vec<(f64, f64)> = material
        .branches
        .iter()
        .filter(|b| b.shear_modulus > 0.0)
        .map(|b| (b.shear_modulus, b.relaxation_time))
        .collect();
    let geos = row_geometry(&mesh);
    let modes = nx / 2 + 1;
    let factors = mode_factors(modes, &branches, &omega);
    let drawn_modes = modes.min(DRAW_COLUMNS / 2 + 1);
    let cols = nx.min(DRAW_COLUMNS);
    // the time-domain energy check, within its budget
    let check = !branches.is_empty()
        && !problem.numerics.skip_energy_check
        && OFFSETS * ny * branches.len() * nx <= TIME_DOMAIN_BUDGET
        && (ny + 1) * modes <= MAX_KEPT_ROWS;
    // a run that only estimates another's error (no energy check, no fields): its mu_hys and
    // A/A0 are all it gives; the dissipation is not computed (mu_energy NaN)
    let estimate_only = num.skip_energy_check && num.skip_fields;
    let mut iterations = 0;
    // the forces of the last solve start the next (road offset, friction round)
    let mut set: Option<Vec<f64>> = None;
    let mut projection_steps = 0;
    let mut residual = 0.0f64;
    let mut contact_warnings: Vec<String> = Vec::new();
    let mut points: Vec<Offset> = Vec::with_capacity(OFFSETS);
    // the pivoting's factors of the last contact set (the friction rounds reuse them)
    let mut contact_cache = ContactCache::default();
    let run = next_run();
    for o in 0..OFFSETS {
        // the road advanced by o / OFFSETS of a node spacing
        let s = o as f64 / OFFSETS as f64 * h;
        let zs: Vec<f64> = xs.iter().map(|x| road.eval(x - s).0).collect();
        let y0 = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let heights: Vec<f64> = zs.iter().map(|z| z - y0).collect();
        // the last offset's forces, moved with the road (the steady state travels with it)
        // (linear interpolation: a patch grows by one node at most)
        let mut current = match set.take() {
            Some(f) => {
                let w = 1.0 / OFFSETS as f64;
                Some(
                    (0..nx)
                        .map(|i| (1.0 - w) * f[i] + w * f[(i + nx - 1) % nx])
                        .collect::<Vec<f64>>(),
                )
            }
            // the first offset: from another resolution's pressure where one is given
            None => num
                .start_pressure
                .as_deref()
                .and_then(|p| pressure_start(p, &xs, l, h)),
        };
        let mut fx = vec![0.0; nx];
        // the nonlinear layer's remainder delta(p) - D p at the last round's pressures
        let mut rest: Vec<f64> = match (&layer, &current) {
            (Some(layer), Some(f)) => f.iter().map(|f| layer.rest(f / h)).collect(),
            _ => vec![0.0; nx],
        };
        let range = heights.iter().copied().fold(0.0f64, |m, z| m.max(-z));
        let mut rounds = 0;
        let contact = loop {
            rounds += 1;
            let mut shifted: Vec<f64> = if law.is_some() {
                let d = comp.apply_x(&fx);
                heights.iter().zip(&d).map(|(h, d)| h - d).collect()
            } else {
                heights.clone()
            };
            if layer.is_some() {
                shifted.iter_mut().zip(&rest).for_each(|(z, r)| *z -= r);
            }
            let t_contact = std::time::Instant::now();
            let c = steady_contact(
                &comp,
                &shifted,
                load,
                current.as_deref(),
                tol,
                cancel,
                &mut contact_cache,
            )
            .map_err(&not_converged)?;
            let t_contact = t_contact.elapsed().as_secs_f64();
            iterations += c.iterations;
            projection_steps += c.projection_steps;
            if trace {
                eprintln!(
                    "steady: offset {o} round {rounds}: {:?}, {} iterations, {} steps, residual \
                     {:.1e}, {} in contact, {t_contact:.3} s",
                    c.method,
                    c.iterations,
                    c.projection_steps,
                    c.residuals.max(),
                    c.force.iter().filter(|f| **f > 0.0).count()
                );
            }
            residual = residual.max(c.residuals.max());
            for w in &c.warnings {
                if trace {
                    eprintln!("steady: offset {o} round {rounds}: {w}");
                }
                if !contact_warnings.contains(w) {
                    contact_warnings.push(w.clone());
                }
            }
            current = Some(c.force.clone());
            if law.is_none() && layer.is_none() {
                break c;
            }
            let mut change = 0.0f64;
            if let Some(law) = law {
                let next: Vec<f64> = c.force.iter().map(|f| law.mu(f / h).0 * f * phi).collect();
                change = next
                    .iter()
                    .zip(&fx)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>()
                    / load;
                fx = next;
            }
            if let Some(layer) = &layer {
                let next: Vec<f64> = c.force.iter().map(|f| layer.rest(f / h)).collect();
                // relative to the heights' range, like the contact certificate's penetration
                let moved = next
                    .iter()
                    .zip(&rest)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    / range.max(f64::MIN_POSITIVE);
                change = change.max(moved);
                rest = next;
            }
            if change <= tol.max(1e-12) {
                if trace && layer.is_some() {
                    eprintln!("steady: offset {o}: layer and friction in {rounds} rounds");
                }
                break c;
            }
            if rounds >= max_rounds {
                let what = if layer.is_some() {
                    "friction and interface-layer coupling"
                } else {
                    "friction coupling"
                };
                return Err(not_converged(format!(
                    "{what}: {max_rounds} rounds, last change {change:.3e}"
                )));
            }
        };
        set = current;
        let fs = comp.spectrum(&contact.force);
        let fxs = law.map(|_| comp.spectrum(&fx));
        let face = comp.face_modes(&fs, fxs.as_deref());
        // the road's work rate over v: the contact forces on the face times its velocity,
        // with the steady state's own time derivative d/dt = -v d/dx
        let fx_road = -contact
            .force
            .iter()
            .zip(comp.face_slope(&face, l, 1))
            .map(|(f, d)| f * d)
            .sum::<f64>();
        let fx_law: f64 = fx.iter().sum();
        // the law's work at the slip velocity v - du_x/dt = v (1 + du_x/dx)
        let law_work: f64 = if law.is_some() {
            fx.iter()
                .zip(comp.face_slope(&face, l, 0))
                .map(|(t, d)| t * (1.0 + d))
                .sum()
        } else {
            0.0
        };
        let active: Vec<bool> = contact.force.iter().map(|f| *f > 0.0).collect();
        let area = contact_length(&xs, l, &active, &contact.gap) / l;
        let local: Vec<f64> = contact.force.iter().map(|f| f / h).collect();
        let fine = law.map(|law| {
            contact_integral(&xs, l, &active, &contact.gap, &local, |p| law.area(p).0) / l
        });
        // every mode's node rows for the time-domain check (the dissipation and the drawn
        // rows come after the last offset, from one pass over the modes for all offsets)
        let rows = if check {
            let t_rows = std::time::Instant::now();
            let rows = comp.modal_rows(&fs, fxs.as_deref(), fs.len());
            if trace {
                eprintln!(
                    "steady: offset {o}: node rows in {:.3} s",
                    t_rows.elapsed().as_secs_f64()
                );
            }
            rows
        } else {
            Vec::new()
        };
        let mu = (fx_road + fx_law) / load;
        observer(&Progress {
            phase: Phase::Sliding,
            step: o + 1,
            fraction: (o + 1) as f64 / OFFSETS as f64,
            least_fraction: 1.0,
            time: s / v,
            sliding_distance: s,
            mu,
            area,
            run,
            pressure: problem.pressure,
            finished: o + 1 == OFFSETS,
            repeated_at: None,
        });
        points.push(Offset {
            s,
            y0,
            mu,
            friction: law_work / load,
            area,
            fine,
            local,
            fs,
            fxs,
            rows,
            contact,
        });
    }
    let mean = |f: &dyn Fn(&Offset) -> f64| points.iter().map(f).sum::<f64>() / OFFSETS as f64;
    let mu_hys = mean(&|p| p.mu);
    let mu_energy_friction = mean(&|p| p.friction);
    // the modal dissipation of every offset and the strain measure of each mode, their means
    // (the energy check and the sub-band part), and the drawn rows of offset 0 unless the
    // check's rows hold them (a run for an error estimate only: no dissipation, see
    // `estimate_only`)
    let t_fields = std::time::Instant::now();
    let keep = if check || num.skip_fields {
        0
    } else {
        drawn_modes
    };
    let (modal_density, strain, drawn_rows) = if estimate_only {
        (vec![0.0; ny], vec![0.0; modes], Vec::new())
    } else {
        let loads: Vec<(&[C64], Option<&[C64]>)> = points
            .iter()
            .map(|p| (&p.fs[..], p.fxs.as_deref()))
            .collect();
        modal_row_dissipation(&comp, &geos, &loads, &factors, keep)
    };
    if trace {
        eprintln!(
            "steady: dissipation of {OFFSETS} offsets in {:.3} s",
            t_fields.elapsed().as_secs_f64()
        );
    }
    let modal_energy = row_power(&mesh, &modal_density) / (load * v);
    // on a scale with a finer one: the modal dissipation at wavelengths below the band
    let sub_band_mu = (law.is_some() && !estimate_only).then(|| {
        let kc = l / problem.shortest_wavelength * (1.0 + 1e-9);
        let (mut sub, mut all) = (0.0, 0.0);
        for (k, f) in factors.iter().enumerate().take(modes) {
            let w = f * strain[k];
            all += w;
            if k as f64 > kc {
                sub += w;
            }
        }
        if all > 0.0 {
            sub / all * modal_energy
        } else {
            0.0
        }
    });
    let mut notes: Vec<String> = Vec::new();
    // the branches that carry the dissipation; those that carry together at most
    // `NEGLIGIBLE_SHARE` of it are left out of the time-domain check (they keep their modal
    // share) and of the drawn instantaneous dissipation
    let powers = branch_powers(&strain, &branches, &omega);
    let carrying = significant(&powers, NEGLIGIBLE_SHARE);
    let kept: Vec<(f64, f64)> = (0..branches.len())
        .filter(|i| carrying[*i])
        .map(|i| branches[i])
        .collect();
    let (density, bulk_energy) = if check {
        let total: f64 = powers.iter().sum();
        let rest: f64 = (0..branches.len())
            .filter(|i| !carrying[*i])
            .map(|i| powers[i])
            .sum();
        let all: Vec<&[Vec<[C64; 2]>]> = points.iter().map(|p| &p.rows[..]).collect();
        let t0 = std::time::Instant::now();
        let row_powers: Vec<f64> = (0..ny)
            .map(|j| modal_density[j] * (mesh.ys[j + 1] - mesh.ys[j]))
            .collect();
        let rows_checked = significant(&row_powers, NEGLIGIBLE_SHARE);
        let mut d = time_domain_dissipation(&comp, &geos, &all, h, v, &kept, &rows_checked);
        // the rows left out keep their modal density (of the checked branches: the rest is
        // added below for every row)
        let kept_share = 1.0 - rest / total.max(f64::MIN_POSITIVE);
        for j in 0..ny {
            if !rows_checked[j] {
                d[j] = modal_density[j] * kept_share;
            }
        }
        if std::env::var_os("RFX_TRACE").is_some() {
            eprintln!(
                "steady: time-domain check {} of {} branches, {:.3} s; solve so far {:.3} s",
                kept.len(),
                branches.len(),
                t0.elapsed().as_secs_f64(),
                start.elapsed().as_secs_f64()
            );
        }
        let e = (row_power(&mesh, &d) + rest) / (load * v);
        (d, e)
    } else {
        if !branches.is_empty() && !problem.numerics.skip_energy_check {
            notes.push(format!(
                "energy check not computed: {nx} surface nodes x {ny} rows x {} branches is past its budget; mu_energy is the modal dissipation (the same quadratic form as the road's work)",
                branches.len()
            ));
        }
        (modal_density, modal_energy)
    };
    let mu_energy = if estimate_only {
        f64::NAN
    } else {
        bulk_energy + mu_energy_friction
    };
    let area = mean(&|p| p.area);
    let fine = law.map(|_| mean(&|p| p.fine.unwrap_or(0.0)));
    let visited: Vec<f64> = points
        .iter()
        .flat_map(|p| p.local.iter().copied().filter(|p| *p > 0.0))
        .collect();
    // the fields of the state at offset 0, the road in its place (a wide face drawn from its
    // low-pass on `cols` columns)
    let first = &points[0];
    let c = &first.contact;
    let pending = (!num.skip_fields).then(|| PendingFields {
        geos,
        rows: if check {
            first
                .rows
                .iter()
                .map(|r| r[..drawn_modes.min(r.len())].to_vec())
                .collect()
        } else {
            drawn_rows
        },
        nx,
        cols,
        branches: kept,
        length: l,
        velocity: v,
        density,
        mesh: mesh.clone(),
        y0: first.y0,
        road,
        approach: c.approach,
    });
    let (deformed, pending_fields) = match pending {
        None => (DeformedMesh::empty(), None),
        Some(p) if num.defer_fields => (DeformedMesh::empty(), Some(Arc::new(p))),
        Some(p) => (p.draw(), None),
    };
    // one node passage: the state repeats after every whole node spacing
    let mut timeseries: Vec<Sample> = points
        .iter()
        .map(|p| Sample {
            time: p.s / v,
            sliding_distance: p.s,
            fx: p.mu * load,
            fz: load,
            mu: p.mu,
            area: p.area,
        })
        .collect();
    timeseries.push(Sample {
        time: h / v,
        sliding_distance: h,
        ..timeseries[0]
    });
    let stats = Stats {
        steps: 1,
        elements_per_wavelength: num.elements_per_wavelength(),
        newton_iterations: iterations,
        wall_seconds: start.elapsed().as_secs_f64(),
        dofs: mesh.unknowns(),
        elements: mesh.elements(),
        condensed: true,
        steady_state: true,
        projection_steps,
        ..Stats::default()
    };
    let energy_gap = (mu_hys != 0.0).then(|| mu_energy / mu_hys - 1.0);
    if let Some(gap) = energy_gap.filter(|g| check && g.abs() > ENERGY_GAP_WARNING) {
        notes.push(format!(
            "energy check: mu_energy differs from mu_hys by {:+.1} %: the rubber's response is \
             not resolved along the window ({} surface elements per shortest wavelength; \
             refine numerics.elements_per_wavelength or lower numerics.tolerance)",
            100.0 * gap,
            num.elements_per_wavelength()
        ));
    }
    let mut diagnostics = crate::results::Diagnostics {
        contact_residual: Some(residual),
        energy_gap,
        ..Default::default()
    };
    for w in contact_warnings.into_iter().chain(notes) {
        diagnostics.warn(w);
    }
    Ok(MicroResult {
        sub_band_mu,
        mu_hys,
        mu_energy,
        mu_energy_friction,
        contact_area_ratio: area,
        fine_contact_area_ratio: fine,
        local_pressure_quantiles: quantiles(visited),
        period_mu: vec![mu_hys],
        periodic_error: 0.0,
        hold_time: 0.0,
        block_height: mesh.ys[ny],
        timeseries,
        pressure: xs.iter().zip(&first.local).map(|(x, p)| (*x, *p)).collect(),
        gap: c.gap.clone(),
        mesh: deformed,
        stats,
        diagnostics,
        pending_fields,
    })
}

/// The frequency (rad/s) with which the road, sliding at `v`, drives mode `k` of a window of
/// length `l`: `omega = -q_k v`, `q_k = 2 pi k / l`.
fn mode_frequency(k: usize, l: f64, v: f64) -> f64 {
    -2.0 * std::f64::consts::PI * k as f64 / l * v
}

/// What the drawn fields of a steady state need: the state at road offset 0 (its modal node rows
/// of the drawn modes), the mesh and the road ([`PendingFields::draw`]).
#[derive(Debug, Clone)]
pub struct PendingFields {
    geos: Vec<Option<super::element::Geo>>,
    rows: Vec<Vec<[C64; 2]>>,
    nx: usize,
    cols: usize,
    /// The branches that carry the dissipation `(G, tau)`.
    branches: Vec<(f64, f64)>,
    length: f64,
    velocity: f64,
    /// Period-mean dissipation density of each element row (W/m^3).
    density: Vec<f64>,
    mesh: BlockMesh,
    y0: f64,
    road: Road,
    approach: f64,
}

impl PendingFields {
    /// The deformed block of offset 0 with its period-mean and instantaneous dissipation (a
    /// wide face drawn from its low-pass on `cols` columns).
    pub(crate) fn draw(&self) -> DeformedMesh {
        let t0 = std::time::Instant::now();
        let r = self.draw_inner();
        if std::env::var_os("RFX_TRACE").is_some() {
            eprintln!(
                "steady: drew {} nodes on {} columns in {:.3} s",
                self.nx,
                self.cols,
                t0.elapsed().as_secs_f64()
            );
        }
        r
    }

    /// [`PendingFields::draw`] without its trace.
    fn draw_inner(&self) -> DeformedMesh {
        let (l, v, cols) = (self.length, self.velocity, self.cols);
        let omega = |k: usize| mode_frequency(k, l, v);
        // the instantaneous dissipation of the branches that carry it (each branch costs
        // three inverse transforms per element row)
        let (field, now) = drawn_fields(
            &self.geos,
            &self.rows,
            self.nx,
            cols,
            &self.branches,
            &omega,
        );
        let dissipation = (0..self.mesh.ny)
            .flat_map(|j| std::iter::repeat_n(self.density[j], cols))
            .collect();
        let drawn = BlockMesh {
            nx: cols,
            ..self.mesh.clone()
        };
        DeformedMesh::build(
            &drawn,
            self.y0,
            &self.road,
            0.0,
            |i, j| {
                let u = field[j * cols + i % cols];
                [u[0], u[1] + self.approach]
            },
            dissipation,
            now,
        )
    }
}

/// A nonlinear contact layer `delta(p)` ([`Numerics::interface_layer`]) split into its linear
/// part `linear p` (`linear` = half the largest slope, m/Pa) and the remainder.
struct Layer {
    points: Vec<[f64; 2]>,
    linear: f64,
}

impl Layer {
    fn new(points: &[[f64; 2]]) -> Result<Layer, String> {
        if points.len() < 2 || points[0] != [0.0, 0.0] {
            return Err("interface layer: at least two points, the first [0, 0]".into());
        }
        let mut slope = 0.0f64;
        for w in points.windows(2) {
            let (dp, dd) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            if !(dp > 0.0 && dd >= 0.0 && dp.is_finite() && dd.is_finite()) {
                return Err(format!(
                    "interface layer: pressures must increase and compressions not decrease \
                     (at {:.4e} Pa)",
                    w[1][0]
                ));
            }
            slope = slope.max(dd / dp);
        }
        Ok(Layer {
            points: points.to_vec(),
            linear: 0.5 * slope,
        })
    }

    /// `delta(p)` (m) at the local pressure `p >= 0`.
    fn compression(&self, p: f64) -> f64 {
        let ps = &self.points;
        let n = ps.len();
        let k = ps.partition_point(|q| q[0] <= p).clamp(1, n - 1) - 1;
        let (a, b) = (ps[k], ps[k + 1]);
        a[1] + (b[1] - a[1]) * (p - a[0]) / (b[0] - a[0])
    }

    /// `delta(p) - linear p`, the part in the heights.
    fn rest(&self, p: f64) -> f64 {
        self.compression(p.max(0.0)) - self.linear * p.max(0.0)
    }
}

/// Power (W/m) of per-row dissipation densities over the whole window.
fn row_power(mesh: &BlockMesh, density: &[f64]) -> f64 {
    density
        .iter()
        .enumerate()
        .map(|(j, d)| d * (mesh.ys[j + 1] - mesh.ys[j]) * mesh.length)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::significant;

    /// The smallest shares are left out while their sum stays within the share, the others
    /// kept, whatever their order.
    /// The start of a finer level from a coarser one's pressure: linear between the coarse
    /// nodes, periodic across the window's end, times the fine node spacing.
    #[test]
    fn pressure_start_interpolates_periodically() {
        let l = 1.0;
        let coarse = vec![(0.0, 4.0), (0.25, 0.0), (0.5, 0.0), (0.75, 2.0)];
        let xs: Vec<f64> = (0..8).map(|i| i as f64 * 0.125).collect();
        let f = super::pressure_start(&coarse, &xs, l, 0.125).expect("a start");
        let p: Vec<f64> = f.iter().map(|v| v / 0.125).collect();
        assert_eq!(p, vec![4.0, 2.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        assert!(super::pressure_start(&[(0.0, 0.0), (0.5, 0.0)], &xs, l, 0.125).is_none());
    }

    #[test]
    fn significant_leaves_out_the_smallest_within_the_share() {
        let v = [5e-4, 0.6, 4e-4, 0.3, 2e-4, 0.0989];
        // total 1.0: 0 + 2e-4 + 4e-4 = 6e-4 <= 1e-3, adding 5e-4 would exceed it
        assert_eq!(
            significant(&v, 1e-3),
            vec![true, true, false, true, false, true]
        );
        assert_eq!(significant(&v, 0.0), vec![true; 6]);
        assert_eq!(significant(&[0.0, 1.0], 0.0), vec![false, true]);
    }
}
