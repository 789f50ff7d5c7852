//! Speed of the scale chain (release): `cargo run --release --no-default-features --example
//! bench_multiscale -- [SCENE.toml] [epw=N] [spw=N] [periods=N] [ptol=X] [ntol=X] [v=V]
//! [small=1 | finite=1] [full=1]`.
//!
//! Runs the scene's whole velocity sweep as `rfx run` does (points in parallel with rayon, tables
//! in parallel inside each point) and prints one row per velocity, the time until the first
//! point was done and the total wall time. The `key=value` options override numerics keys (for
//! the accuracy check against a finer resolution); `small=1` / `finite=1` set the model,
//! `full=1` time-steps a small-strain scene instead of solving its steady state. Default scene:
//! `assets/scenes/default.toml`.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rfx::scene::Scene;
use rfx::sweep::{SweepEvent, run_scene};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .iter()
        .find(|a| !a.contains('='))
        .cloned()
        .unwrap_or_else(|| "assets/scenes/default.toml".into());
    let mut scene = match Scene::load(Path::new(&path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    for kv in &args {
        if let Some((k, v)) = kv.split_once('=') {
            let n = &mut scene.numerics;
            match k {
                "epw" => n.elements_per_wavelength = v.parse().ok(),
                "tol" => n.tolerance = v.parse().ok(),
                "spw" => n.steps_per_wavelength = v.parse().ok(),
                "periods" => n.sliding_periods = v.parse().ok(),
                "ptol" => n.periodic_tolerance = v.parse().ok(),
                "ntol" => n.newton_tolerance = v.parse().ok(),
                "small" => n.model = rfx::solver::Model::SmallStrain,
                "finite" => n.model = rfx::solver::Model::FiniteStrain,
                "full" => n.small_strain_solver = Some(rfx::solver::ElasticSolver::Full),
                "v" => scene.conditions.velocities = vec![v.parse().unwrap_or(1e-3)],
                _ => eprintln!("unknown key {k}"),
            }
        }
    }
    let start = Instant::now();
    let first = Mutex::new(None::<f64>);
    let observer = |e: &SweepEvent| {
        if let SweepEvent::PointDone(r) = e
            && let Ok(mut f) = first.lock()
            && f.is_none()
        {
            *f = Some(start.elapsed().as_secs_f64());
            eprintln!(
                "first point (v = {} m/s) after {:.2} s",
                r.velocity,
                f.unwrap_or(0.0)
            );
        }
    };
    let out = match run_scene(&scene, None, &observer, &AtomicBool::new(false)) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let total = start.elapsed().as_secs_f64();
    println!("scene: {path}");
    println!(
        "| v (m/s) | mu_hys | mu_adh | mu_total | A/A0 | mu_energy | energy gap | discretisation error | whole band mu_hys, A/A0 | coupling error | status | per scale: window (mm), mu, A/A0, FE runs | point wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &out.results {
        let scales: Vec<String> = r
            .scales
            .iter()
            .map(|s| {
                format!(
                    "{}: {:.2}, {:.4e}, {:.3}, {}",
                    s.scale,
                    s.window_length * 1e3,
                    s.mu_hys,
                    s.contact_area_ratio,
                    s.runs
                )
            })
            .collect();
        let d = &r.diagnostics;
        let pct = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:+.2e}", x));
        println!(
            "| {:.0e} | {:.4e} | {:.4e} | {:.4e} | {:.4} | {:.4e} | {} | {} | {} | {} | {} | {} | {:.2} |",
            r.velocity,
            r.mu_hys,
            r.mu_adh,
            r.mu_total,
            r.contact_area_ratio,
            r.mu_energy,
            pct(Some(r.mu_energy / r.mu_hys - 1.0)),
            pct(d.discretisation_error),
            d.whole_band.map_or("-".to_string(), |w| format!(
                "{:.4e}, {:.4}",
                w.mu_hys, w.contact_area_ratio
            )),
            pct(d.coupling_error),
            d.status.as_str(),
            scales.join("; "),
            r.wall_seconds
        );
        for w in &d.warnings {
            println!("  warning: {w}");
        }
    }
    let first = first.lock().ok().and_then(|f| *f).unwrap_or(f64::NAN);
    println!(
        "\n{} velocities in {total:.1} s wall ({} threads); first point after {first:.1} s",
        out.results.len(),
        rayon::current_num_threads()
    );
}
