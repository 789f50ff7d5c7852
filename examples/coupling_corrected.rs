//! The corrected-coupling investigation of issue 13 (release): `cargo run --release
//! --no-default-features --example coupling_corrected -- SCENE.toml [SCENE.toml ...]`.
//!
//! Two-scale small-strain scenes. Per velocity: the chain's `mu_hys` and `A/A0` (the paper's
//! coupling), the whole band solved at once (`diagnostics.whole_band`), and two corrections,
//! each against the whole band (docs/multiscale.md, "The chain against the whole band, and a
//! corrected coupling"):
//!
//! * **A, the double counting subtracted**: the chain's `mu` less the coarser scale's own
//!   dissipation below its cut-off (`MicroResult::sub_band_mu` of the coarsest run: the modal
//!   bulk dissipation at wavelengths shorter than the coarse band, which the finer scale's
//!   table counts again). With two scales the subtraction after the run is the whole
//!   correction (the finest table has no finer scale); more scales would need it in every
//!   intermediate table, so they are refused here.
//! * **B, the coarse block seen through the finer roughness's contact layer** (an effective
//!   modulus): the finer scale's table also gives the mean separation `u(p)` of its face from
//!   the road at each local pressure (`TablePoint::mean_gap`), so its contact layer has the
//!   normal compliance `d(p) = -du/dp` (the inverse of the interfacial stiffness). The coarsest
//!   scale is solved again, with the same local law, with that layer in series between its
//!   face and the road (`numerics.interface_compliance`: contact operator `C + d/h I`). A mode
//!   of wavenumber `q` of the coarse face then meets the road with the effective plane-strain
//!   modulus `E_eff(q) = E* / (1 + E* q d / 2)` instead of `E*` (half-space compliance
//!   `2 / (E* q)` plus `d`). The layer is linear: `d` is the tangent at the coarse contact's
//!   mean pressure `p0 / (A/A0)_coarse` (the pressure the chain's finer scale is reported at),
//!   taken from `u(p)` piecewise linear in `ln p` between the table points, and found
//!   self-consistently (the layered run's own mean contact pressure, until `d` changes by less
//!   than 1 %). Nothing is fitted to the whole band.
//! * **B + A**: B's run less its own sub-band dissipation.
//! * **B2, the nonlinear layer**: the layer's compression `delta(p) = u(0) - u(p)` itself
//!   (`numerics.interface_layer`), `u` piecewise linear in `p` through the table's points and
//!   five more finer-scale runs below the table (`p_lo / 2^j`), `u(0)` the finer window's
//!   rigid limit `max z - mean z`; the local law gets those five runs too (the layer carries
//!   the coarse patches' edges into pressures below the table). The steady solver splits the
//!   layer into a linear part in its contact operator and a remainder by fixed-point rounds
//!   (guaranteed to contract, slowly: hundreds to thousands of rounds).
//!
//! The first table is `mu_hys`, the second `A/A0`, the coarse contact (its own `A/A0`, its
//! patches), the linear layer's strength (`E_eff / E*` at the coarse band's shortest
//! wavelength, with `E* = 4 |G*(2 pi v / lambda_c)|`) and wall times (the chain and the whole
//! band run in parallel; "whole" is the whole band's own solve). `COUPLING_TRACE=1` prints the
//! finer tables' mean gaps.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rfx::multiscale::{Chain, TablePoint};
use rfx::scene::Scene;
use rfx::solver::{self, LocalLaw, MicroProblem, MicroResult};

/// Most self-consistency rounds of the layer's compliance.
const ROUNDS: usize = 8;

/// The layer compliance `-du/dp` (m/Pa) at `p` from the table's mean gaps, `u` piecewise
/// linear in `ln p` (the end intervals continue past the table). A finer face in full contact
/// at both ends of the interval has zero gaps and no layer compliance (a linear block conforms
/// to a roughness it fully touches whatever the pressure): a value within `1e-9` of the
/// block's own compliance `block` at the cut-off is that round-off zero; a negative value
/// beyond it is an error of the table, reported.
fn layer_compliance(table: &[TablePoint], p: f64, block: f64) -> Result<f64, String> {
    let n = table.len();
    let k = table.partition_point(|t| t.pressure <= p).clamp(1, n - 1) - 1;
    let (a, b) = (&table[k], &table[k + 1]);
    let slope = (b.mean_gap - a.mean_gap) / (b.pressure / a.pressure).ln();
    let d = -slope / p;
    if d.abs() <= 1e-9 * block {
        Ok(0.0)
    } else if d > 0.0 && d.is_finite() {
        Ok(d)
    } else {
        Err(format!(
            "layer compliance {d:.3e} m/Pa at p = {p:.3e} Pa is not >= 0 (mean gaps {:.4e} m at \
             {:.4e} Pa, {:.4e} m at {:.4e} Pa)",
            a.mean_gap, a.pressure, b.mean_gap, b.pressure
        ))
    }
}

/// `(patches, mean patch length)` of a run's contact (m): runs of nodes with a positive
/// pressure, periodic.
fn patches(run: &MicroResult, length: f64) -> (usize, f64) {
    let on: Vec<bool> = run.pressure.iter().map(|(_, p)| *p > 0.0).collect();
    let n = on.len();
    let starts = (0..n).filter(|&i| on[i] && !on[(i + n - 1) % n]).count();
    let count = if starts == 0 && on.iter().all(|c| *c) {
        1
    } else {
        starts
    };
    (count, run.contact_area_ratio * length / count.max(1) as f64)
}

struct Layered {
    run: MicroResult,
    compliance: f64,
    rounds: usize,
    seconds: f64,
}

/// Correction B: the coarsest window with the finer table's law and its contact layer.
fn layered(
    scene: &Scene,
    chain: &Chain,
    table: &[TablePoint],
    velocity: f64,
    first_area: f64,
    block: f64,
) -> Result<Layered, String> {
    let start = Instant::now();
    let law = LocalLaw::new(
        table.iter().map(|t| t.pressure).collect(),
        table.iter().map(|t| t.mu_hys.max(0.0)).collect(),
        table.iter().map(|t| t.fine_contact_area_ratio).collect(),
    )?;
    let law = Arc::new(law);
    let w = &chain.windows[0];
    let p0 = scene.conditions.pressure;
    let mut d = layer_compliance(table, p0 / first_area, block)?;
    for round in 1..=ROUNDS {
        let mut numerics = w.numerics.clone();
        numerics.interface_compliance = Some(d);
        let problem = MicroProblem {
            profile: w.profile.clone(),
            material: scene.material.clone(),
            temperature: scene.conditions.temperature,
            pressure: p0,
            velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics,
            local_law: Some(law.clone()),
        };
        let run = solver::solve(&problem, &mut |_| {}, &AtomicBool::new(false))
            .map_err(|e| e.to_string())?;
        let next = layer_compliance(table, p0 / run.contact_area_ratio, block)?;
        if (next - d).abs() <= 0.01 * d || round == ROUNDS {
            return Ok(Layered {
                run,
                compliance: d,
                rounds: round,
                seconds: start.elapsed().as_secs_f64(),
            });
        }
        d = next;
    }
    unreachable!("the loop returns at its last round")
}

/// Finer-scale runs below the table's lowest pressure for the nonlinear layer: at
/// `p_lo / 2^j`, `j = 1 ..= LOW_RUNS`.
const LOW_RUNS: usize = 5;

struct NonlinearLayer {
    run: MicroResult,
    /// `(p, u)` of the finer scale, the table's and the extra runs' (Pa, m), and `u(0)`.
    u0: f64,
    lowest: f64,
    seconds: f64,
}

/// Correction B2: the coarsest window with the finer scale's nonlinear contact layer
/// `delta(p) = u(0) - u(p)`: `u(p)` the finer scale's mean gaps at the table's pressures and at
/// `LOW_RUNS` more below them, linear in `p` between, `u(0)` the finer window's rigid limit (a
/// flat face on its highest sample: `max z - mean z`); the local law is the table with those
/// runs below it.
fn nonlinear_layer(
    scene: &Scene,
    chain: &Chain,
    table: &[TablePoint],
    velocity: f64,
) -> Result<NonlinearLayer, String> {
    let start = Instant::now();
    let cancel = AtomicBool::new(false);
    let run = |w: &rfx::multiscale::ScaleWindow,
               p: f64,
               numerics: rfx::solver::Numerics,
               law: Option<Arc<LocalLaw>>| {
        let problem = MicroProblem {
            profile: w.profile.clone(),
            material: scene.material.clone(),
            temperature: scene.conditions.temperature,
            pressure: p,
            velocity,
            shortest_wavelength: w.shortest_wavelength,
            numerics,
            local_law: law,
        };
        solver::solve(&problem, &mut |_| {}, &cancel).map_err(|e| format!("at {p:.3e} Pa: {e}"))
    };
    let fine = &chain.windows[1];
    // (p, mean gap, mu, a): the table's points and the runs below them
    let mut u: Vec<(f64, f64, f64, f64)> = table
        .iter()
        .map(|t| {
            (
                t.pressure,
                t.mean_gap,
                t.mu_hys.max(0.0),
                t.fine_contact_area_ratio,
            )
        })
        .collect();
    let lowest = table[0].pressure;
    for j in 1..=LOW_RUNS {
        let p = lowest / 2f64.powi(j as i32);
        let r = run(fine, p, fine.numerics.clone(), None)?;
        let gap = r.gap.iter().sum::<f64>() / r.gap.len() as f64;
        let a = r.fine_contact_area_ratio.unwrap_or(r.contact_area_ratio);
        u.push((p, gap, r.mu_hys.max(0.0), a));
    }
    u.sort_by(|a, b| a.0.total_cmp(&b.0));
    let z = &fine.profile.z;
    let u0 = z.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - z.iter().sum::<f64>() / z.len() as f64;
    let mut points = vec![[0.0, 0.0]];
    points.extend(u.iter().map(|(p, g, _, _)| [*p, u0 - g]));
    // runs in full contact have zero gaps, equal to round-off (1e-19 m): a decrease within
    // 1e-9 u(0) is that round-off and the compression stays at its last value; a larger one is
    // an error of the finer runs, reported
    for k in 1..points.len() {
        let (before, now) = (points[k - 1][1], points[k][1]);
        if now < before && now >= before - 1e-9 * u0 {
            points[k][1] = before;
        }
    }
    for w in points.windows(2) {
        if w[1][1] < w[0][1] {
            return Err(format!(
                "the finer scale's mean gap grows with the pressure at {:.4e} Pa (compression \
                 {:.4e} m after {:.4e} m): no monotone layer",
                w[1][0], w[1][1], w[0][1]
            ));
        }
    }
    // the law with the runs below the table: the layer carries the coarse contact's edges into
    // those pressures
    let law = Arc::new(LocalLaw::new(
        u.iter().map(|t| t.0).collect(),
        u.iter().map(|t| t.2).collect(),
        u.iter().map(|t| t.3).collect(),
    )?);
    let coarse = &chain.windows[0];
    let mut numerics = coarse.numerics.clone();
    numerics.interface_layer = Some(points);
    let r = run(coarse, scene.conditions.pressure, numerics, Some(law))?;
    Ok(NonlinearLayer {
        run: r,
        u0,
        lowest: u[0].0,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn pct(a: f64, b: f64) -> String {
    format!("{:+.1} %", 100.0 * (a / b - 1.0))
}

fn main() {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        eprintln!("usage: coupling_corrected SCENE.toml [SCENE.toml ...]");
        std::process::exit(2);
    }
    let mut mu_rows = Vec::new();
    let mut area_rows = Vec::new();
    for path in &paths {
        let scene = match Scene::load(Path::new(path)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let chain = match Chain::new(&scene) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        };
        if chain.windows.len() != 2 {
            eprintln!(
                "{path}: {} scales; this investigation takes two",
                chain.windows.len()
            );
            std::process::exit(2);
        }
        let name = Path::new(path)
            .file_stem()
            .map_or(path.clone(), |s| s.to_string_lossy().into_owned());
        for &v in &scene.conditions.velocities {
            let t0 = Instant::now();
            let r = match chain.solve_velocity(v, &mut |_, _| {}, &AtomicBool::new(false)) {
                Ok(r) => r,
                Err(e) => {
                    mu_rows.push(format!("| {name} | {v:.0e} | failed: {e} |"));
                    continue;
                }
            };
            let t_chain = t0.elapsed().as_secs_f64();
            let (Some(wb), Some(coarse)) = (r.diagnostics.whole_band, r.fields.as_deref()) else {
                mu_rows.push(format!("| {name} | {v:.0e} | no whole band |"));
                continue;
            };
            let t_whole = r
                .whole_band_fields
                .as_ref()
                .map_or(f64::NAN, |w| w.stats.wall_seconds);
            let sub = coarse.sub_band_mu.unwrap_or(0.0);
            let a_mu = r.mu_hys - sub;
            let table = &r.scales[1].table;
            if std::env::var_os("COUPLING_TRACE").is_some() {
                for t in table {
                    eprintln!(
                        "{name} {v:.0e}: p {:.4e} Pa, mean gap {:.4e} m, a {:.4}, mu {:.4e}",
                        t.pressure, t.mean_gap, t.fine_contact_area_ratio, t.mu_hys
                    );
                }
            }
            // the block's half-space compliance 2 / (E* q) at the coarse band's shortest
            // wavelength, E* = 4 |G*| (incompressible plane strain)
            let lc = chain.windows[0].shortest_wavelength;
            let omega = 2.0 * std::f64::consts::PI * v / lc;
            let e_star = 4.0
                * scene
                    .material
                    .complex_shear_modulus(omega, scene.conditions.temperature)
                    .norm();
            let q = 2.0 * std::f64::consts::PI / lc;
            let block = 2.0 / (e_star * q);
            let b = match layered(&scene, &chain, table, v, coarse.contact_area_ratio, block) {
                Ok(b) => b,
                Err(e) => {
                    mu_rows.push(format!("| {name} | {v:.0e} | correction B failed: {e} |"));
                    continue;
                }
            };
            let b2 = match nonlinear_layer(&scene, &chain, table, v) {
                Ok(b) => b,
                Err(e) => {
                    mu_rows.push(format!("| {name} | {v:.0e} | correction B2 failed: {e} |"));
                    continue;
                }
            };
            if std::env::var_os("COUPLING_TRACE").is_some() {
                eprintln!(
                    "{name} {v:.0e}: B2 u(0) = {:.4e} m, lowest run {:.4e} Pa",
                    b2.u0, b2.lowest
                );
            }
            let b2_mu = b2.run.mu_hys;
            let b2a_mu = b2_mu - b2.run.sub_band_mu.unwrap_or(0.0);
            let b2_area = b2.run.fine_contact_area_ratio.unwrap_or(f64::NAN);
            let (n_b2, w_b2) = patches(&b2.run, chain.windows[0].profile.len());
            let b_mu = b.run.mu_hys;
            let ba_mu = b_mu - b.run.sub_band_mu.unwrap_or(0.0);
            let b_area = b.run.fine_contact_area_ratio.unwrap_or(f64::NAN);
            // the layer against the block at the coarse band's shortest wavelength
            let softening = 1.0 / (1.0 + b.compliance / block);
            let length = chain.windows[0].profile.len();
            let (n_chain, w_chain) = patches(coarse, length);
            let (n_b, w_b) = patches(&b.run, length);
            let fine = &chain.windows[1];
            mu_rows.push(format!(
                "| {name} | {v:.0e} | {:.4e} | {:.4e} | {:.4e} | {:.4e} | {:.4e} | {} | {} | {} | {} | {} | {} |",
                r.mu_hys,
                wb.mu_hys,
                a_mu,
                b_mu,
                b2_mu,
                pct(r.mu_hys, wb.mu_hys),
                pct(a_mu, wb.mu_hys),
                pct(b_mu, wb.mu_hys),
                pct(ba_mu, wb.mu_hys),
                pct(b2_mu, wb.mu_hys),
                pct(b2a_mu, wb.mu_hys),
            ));
            area_rows.push(format!(
                "| {name} | {v:.0e} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {n_chain}, {:.2} | {n_b}, {:.2} | {n_b2}, {:.2} | {:.2} .. {:.2} | {:.3} | {} | {:.2} | {:.2} | {:.2} | {:.2} |",
                r.contact_area_ratio,
                wb.contact_area_ratio,
                b_area,
                b2_area,
                pct(r.contact_area_ratio, wb.contact_area_ratio),
                pct(b_area, wb.contact_area_ratio),
                pct(b2_area, wb.contact_area_ratio),
                coarse.contact_area_ratio,
                b.run.contact_area_ratio,
                b2.run.contact_area_ratio,
                1e3 * w_chain,
                1e3 * w_b,
                1e3 * w_b2,
                1e3 * fine.shortest_wavelength,
                1e3 * fine.longest_wavelength,
                softening,
                b.rounds,
                t_chain,
                t_whole,
                b.seconds,
                b2.seconds,
            ));
        }
    }
    println!(
        "| scene | v (m/s) | mu_hys chain | whole band | A: subtracted | B: linear layer | B2: nonlinear layer | chain - whole | A - whole | B - whole | B + A - whole | B2 - whole | B2 + A - whole |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for row in &mu_rows {
        println!("{row}");
    }
    println!();
    println!(
        "| scene | v (m/s) | A/A0 chain | whole band | B | B2 | chain - whole | B - whole | B2 - whole | coarse A/A0 chain | B | B2 | coarse patches chain: count, mean length (mm) | B | B2 | finer band (mm) | B: E_eff/E* at cut-off | B rounds | chain + whole (s) | whole (s) | B (s) | B2 (s) |"
    );
    println!(
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for row in &area_rows {
        println!("{row}");
    }
}
