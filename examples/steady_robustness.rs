//! Robustness of the steady small-strain solver (issue 14 item 4; release): `cargo run --release
//! --no-default-features --example steady_robustness [-- n=10000 seed=20]`.
//!
//! `n` random sinusoid scenes from the space of the proptest in `tests/solver_steady.rs`
//! (slopes 0.01 to 0.5, `p0` from 1e-3 to 20 times the full-contact pressure, seven decades of
//! velocity, six of relaxation time, `G_g / G_eq` 1.5 to 1000, `K/G` 100 to 1e5, 16 to 63
//! elements per wavelength; one SLS branch; `p0 < 0.05 K`), drawn from a ChaCha8 stream with a
//! fixed seed. Every scene must return a result (a solver error is a failure), finite, with
//! `mu_hys >= 0`, `mu_energy >= 0`, `0 <= A/A0 <= 1`, a contact certificate at most 1e-9, and an
//! energy gap above 1 % only with a warning. Where the contact spans 8 elements or more, a gap
//! above 10 % must be the mesh's: the scene is solved again at twice and four times the
//! elements and the gap must fall, to a quarter or less at four times. Prints the counts of each failure, of the contact methods' fallbacks
//! (the warnings), and the time; `replay=...` (printed with every failure) runs one scene.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[path = "../tests/common/steady_space.rs"]
mod steady_space;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rfx::solver::solve;
use steady_space::{LAMBDA, random_space_problem};

fn main() {
    let mut n = 10_000usize;
    let mut seed = 20u64;
    // `replay=slope,log_p,log_v,g_ratio,log_tau,log_k,epw`: the one scene a failure printed
    let mut replay: Option<Vec<f64>> = None;
    for kv in std::env::args().skip(1) {
        match kv.split_once('=') {
            Some(("n", v)) => n = v.parse().unwrap_or(n),
            Some(("seed", v)) => seed = v.parse().unwrap_or(seed),
            Some(("replay", v)) => {
                let x: Vec<f64> = v.split(',').filter_map(|t| t.trim().parse().ok()).collect();
                if x.len() != 7 {
                    eprintln!(
                        "replay needs 7 numbers: slope,log_p,log_v,g_ratio,log_tau,log_k,epw"
                    );
                    std::process::exit(2);
                }
                n = 1;
                replay = Some(x);
            }
            _ => eprintln!("ignored argument {kv}"),
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = Instant::now();
    let (mut run, mut skipped) = (0usize, 0usize);
    let mut errors: Vec<String> = Vec::new();
    let mut bad: Vec<String> = Vec::new();
    let (mut fallbacks, mut warned_gap, mut resolved) = (0usize, 0usize, 0usize);
    let mut worst_residual = 0.0f64;
    // energy gaps above 10 % on resolved contacts that halve when the mesh doubles
    let mut mesh_gaps: Vec<String> = Vec::new();
    let mut worst_gap_resolved = 0.0f64;
    let mut slowest = 0.0f64;
    while run < n {
        let (slope, log_p, log_v, g_ratio, log_tau, log_k, epw) = match &replay {
            Some(x) => (x[0], x[1], x[2], x[3], x[4], x[5], x[6] as usize),
            None => (
                rng.random_range(0.01..0.5),
                rng.random_range(-3.0..1.3),
                rng.random_range(-6.0..1.0),
                rng.random_range(1.5..1000.0),
                rng.random_range(-6.0..0.0),
                rng.random_range(2.0..5.0),
                rng.random_range(16..64),
            ),
        };
        let problem = random_space_problem(slope, log_p, log_v, g_ratio, log_tau, log_k, epw);
        let (lambda, p0) = (LAMBDA, problem.pressure);
        let h0 = slope * lambda / (2.0 * PI);
        if p0 >= 0.05 * problem.material.bulk_modulus {
            skipped += 1;
            continue;
        }
        run += 1;
        let case = format!(
            "slope {slope:.3}, p0/p* {:.3e}, v {:.2e}, G_g/G {g_ratio:.1}, tau {:.2e}, K/G {:.2e}, \
             {epw} elements (replay={slope:?},{log_p:?},{log_v:?},{g_ratio:?},{log_tau:?},\
             {log_k:?},{epw})",
            10f64.powf(log_p),
            10f64.powf(log_v),
            10f64.powf(log_tau),
            10f64.powf(log_k)
        );
        let t = Instant::now();
        let r = match solve(&problem, &mut |_| {}, &AtomicBool::new(false)) {
            Ok(r) => r,
            Err(e) => {
                errors.push(format!("{case}: {e}"));
                continue;
            }
        };
        slowest = slowest.max(t.elapsed().as_secs_f64());
        let d = &r.diagnostics;
        if d.warnings.iter().any(|w| w.contains("steady contact:")) {
            fallbacks += 1;
        }
        let residual = d.contact_residual.unwrap_or(f64::INFINITY);
        worst_residual = worst_residual.max(residual);
        let mut why = Vec::new();
        if !(r.mu_hys.is_finite() && r.mu_energy.is_finite()) {
            why.push("not finite".to_string());
        }
        if r.mu_hys < 0.0 || r.mu_energy < 0.0 {
            why.push(format!("mu_hys {} mu_energy {}", r.mu_hys, r.mu_energy));
        }
        if !(0.0..=1.0).contains(&r.contact_area_ratio) {
            why.push(format!("A/A0 {}", r.contact_area_ratio));
        }
        if residual > 1e-9 {
            why.push(format!("contact residual {residual:.1e}"));
        }
        let k = 2.0 * PI / lambda;
        let es = problem
            .material
            .plane_strain_modulus(k * problem.velocity, 20.0)
            .norm();
        let scale = (k * h0).powi(2) * es / (4.0 * p0);
        if r.mu_energy > 1e-4 * scale {
            let gap = r.mu_energy / r.mu_hys - 1.0;
            if r.contact_area_ratio * epw as f64 >= 8.0 {
                resolved += 1;
                worst_gap_resolved = worst_gap_resolved.max(gap.abs());
                if gap.abs() >= 0.1 {
                    // a large gap on a resolved contact must be the mesh's: it falls when the
                    // mesh is refined, to at most a quarter at four times the elements, or the
                    // check fails
                    let gap_at = |factor: usize| {
                        let mut finer = problem.clone();
                        finer.numerics.elements_per_wavelength = Some(factor * epw);
                        solve(&finer, &mut |_| {}, &AtomicBool::new(false))
                            .map(|f| f.mu_energy / f.mu_hys - 1.0)
                    };
                    match (gap_at(2), gap_at(4)) {
                        (Ok(g2), Ok(g4))
                            if g2.abs() < gap.abs() && g4.abs() <= 0.25 * gap.abs() =>
                        {
                            mesh_gaps.push(format!(
                                "{gap:+.3} at {epw}, {g2:+.3} at {}, {g4:+.3} at {}",
                                2 * epw,
                                4 * epw
                            ));
                        }
                        (Ok(g2), Ok(g4)) => why.push(format!(
                            "energy gap {gap:+.3e} on a resolved contact, {g2:+.3e} at twice \
                             and {g4:+.3e} at four times the elements"
                        )),
                        (Err(e), _) | (_, Err(e)) => why.push(format!("at a finer mesh: {e}")),
                    }
                }
            }
            if gap.abs() > 0.01 {
                if d.warnings.iter().any(|w| w.contains("energy check")) {
                    warned_gap += 1;
                } else {
                    why.push(format!("energy gap {gap:+.3e} without a warning"));
                }
            }
        }
        if !why.is_empty() {
            bad.push(format!("{case}: {}", why.join("; ")));
        }
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "| scenes | seed | solver errors | failed checks | contact fallbacks | energy gaps above 1 % (all warned) | resolved contacts: largest energy gap | of them above 10 %, a quarter or less at four times the elements | largest contact residual | slowest scene (s) | wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {run} ({skipped} drawn past p0 < 0.05 K) | {seed} | {} | {} | {fallbacks} | {warned_gap} | {worst_gap_resolved:.2e} ({resolved} scenes) | {} | {worst_residual:.1e} | {slowest:.2} | {wall:.0} |",
        errors.len(),
        bad.len(),
        mesh_gaps.len()
    );
    for e in errors.iter().chain(&bad).take(20) {
        println!("  {e}");
    }
    if !mesh_gaps.is_empty() {
        println!(
            "  energy gaps above 10 % against the mesh: {}",
            mesh_gaps.join("; ")
        );
    }
    if !errors.is_empty() || !bad.is_empty() {
        std::process::exit(1);
    }
}
