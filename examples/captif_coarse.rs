//! The coarsest scale of a two-scale scene with the finite-strain model, on the table of the
//! small-strain steady chain (seconds instead of the finite-strain tables' hour): `cargo run
//! --release --no-default-features --example captif_coarse -- SCENE.toml [v] [key=value ...]`
//! (keys: `epw`, `spw`, `ramp`, `cut`, `grading`, `depth`, `periods`, `compress=1`: stop after
//! the compression ramp). Prints each compression step and
//! the outcome: what `rfx run` meets on the coarsest scale of the same scene.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rfx::multiscale::{Chain, rough_numerics};
use rfx::scene::Scene;
use rfx::solver::{LocalLaw, MicroProblem, Model, solve};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = a.first() else {
        eprintln!("usage: captif_coarse SCENE.toml [v] [key=value ...]");
        return;
    };
    let mut scene = match Scene::load(Path::new(path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let v: f64 = a
        .get(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(scene.conditions.velocities[0]);
    let finite = scene.numerics.clone();
    scene.numerics.model = Model::SmallStrain;
    let chain = Chain::new(&scene).expect("chain");
    let start = std::time::Instant::now();
    let point = chain
        .solve_velocity_sync(v, &|_, _| {}, &AtomicBool::new(false))
        .expect("small-strain chain");
    let t = &point.scales[1].table;
    println!(
        "small-strain chain: mu_hys {:.4e}, A/A0 {:.4}, table of {} points in {:.1} s",
        point.mu_hys,
        point.contact_area_ratio,
        t.len(),
        start.elapsed().as_secs_f64()
    );
    let law = LocalLaw::new(
        t.iter().map(|p| p.pressure).collect(),
        t.iter().map(|p| p.mu_hys).collect(),
        t.iter().map(|p| p.fine_contact_area_ratio).collect(),
    )
    .expect("law");
    let w = &chain.windows[0];
    let mut numerics = rough_numerics(&finite);
    let mut compress_only = false;
    for kv in &a[2.min(a.len())..] {
        if let Some((k, x)) = kv.split_once('=') {
            match k {
                "epw" => numerics.elements_per_wavelength = x.parse().ok(),
                "spw" => numerics.steps_per_wavelength = x.parse().ok(),
                "ramp" => numerics.ramp_steps = x.parse().ok(),
                "cut" => numerics.max_cutbacks = x.parse().ok(),
                "grading" => numerics.grading = x.parse().ok(),
                "depth" => numerics.depth_factor = x.parse().ok(),
                "periods" => numerics.sliding_periods = x.parse().ok(),
                "compress" => compress_only = x == "1",
                _ => eprintln!("unknown key {k}"),
            }
        }
    }
    let slope = rfx::solver::limits::rms_slope(&w.profile);
    println!(
        "coarsest window {:.4e} m, {} samples, rms slope {slope:.3}",
        w.profile.len(),
        w.profile.points()
    );
    if std::env::var("RFX_PRINT_WINDOW").is_ok() {
        for (i, z) in w.profile.z.iter().enumerate() {
            println!("z {} {:.4e} {:.4e}", i, i as f64 * w.profile.dx, z);
        }
        let q = &scene.profile;
        let i0 = 0;
        for (i, z) in q.z.iter().enumerate().skip(i0) {
            println!("raw {} {:.5e} {:.4e}", i, i as f64 * q.dx, z);
        }
        return;
    }
    let problem = MicroProblem {
        profile: w.profile.clone(),
        material: scene.material.clone(),
        temperature: scene.conditions.temperature,
        pressure: scene.conditions.pressure,
        velocity: v,
        shortest_wavelength: w.shortest_wavelength,
        numerics,
        local_law: Some(Arc::new(law)),
    };
    let start = std::time::Instant::now();
    let cancel = AtomicBool::new(false);
    let r = solve(
        &problem,
        &mut |p| {
            if compress_only && p.phase != rfx::solver::Phase::Compression {
                cancel.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            if p.phase != rfx::solver::Phase::Sliding || p.step % 50 == 0 {
                println!(
                    "  {} {} t = {:.3e} s, mu {:.4e}, A/A0 {:.4}",
                    p.phase, p.step, p.time, p.mu, p.area
                )
            }
        },
        &cancel,
    );
    match r {
        Ok(r) => println!(
            "finite strain: mu_hys {:.4e}, mu_energy {:.4e}, fine A/A0 {:?}, status {}, {:?}, cut-backs {}, {:.1} s",
            r.mu_hys,
            r.mu_energy,
            r.fine_contact_area_ratio,
            r.diagnostics.status.as_str(),
            r.diagnostics.warnings,
            r.stats.cutbacks,
            start.elapsed().as_secs_f64()
        ),
        Err(e) => println!(
            "finite strain failed: {e} ({:.1} s)",
            start.elapsed().as_secs_f64()
        ),
    }
}
