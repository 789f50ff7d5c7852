//! Diagnostics of one (p0, v) point of a scene (release): `cargo run --release
//! --no-default-features --example probe_point -- SCENE.toml [VELOCITY] [key=value ...]`.
//! Prints mu, the exact value where there is one, and the solver statistics.

use std::sync::atomic::AtomicBool;

use rfx::multiscale::Chain;
use rfx::scene::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: probe_point SCENE.toml [VELOCITY] [key=value ...]");
        std::process::exit(2);
    };
    let mut scene = match Scene::load(std::path::Path::new(path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if let Some(v) = args.get(2).and_then(|a| a.parse::<f64>().ok()) {
        scene.conditions.velocities = vec![v];
    }
    for kv in args.iter().skip(2) {
        if let Some((k, v)) = kv.split_once('=') {
            let n = &mut scene.numerics;
            match k {
                "epw" => n.elements_per_wavelength = v.parse().ok(),
                "spw" => n.steps_per_wavelength = v.parse().ok(),
                "periods" => n.sliding_periods = v.parse().ok(),
                "hold" => n.hold_time = v.parse().ok(),
                "ptol" => n.periodic_tolerance = v.parse().ok(),
                "p0" => scene.conditions.pressure = v.parse().unwrap_or(scene.conditions.pressure),
                _ => eprintln!("unknown key {k}"),
            }
        }
    }
    let v = scene.conditions.velocities[0];
    let exact = rfx::sweep::theory_points(&scene)
        .ok()
        .and_then(|t| t.first().and_then(|p| p.mu_exact));
    let chain = match Chain::new(&scene) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    match chain.solve_velocity(v, &mut |_, _| {}, &AtomicBool::new(false)) {
        Ok(r) => {
            let f = r.fields.as_ref().expect("fields");
            let s = &f.stats;
            println!(
                "v {v:.3e} mu_hys {:.6e} mu_energy {:.6e} exact {:?} err {:?} A/A0 {:.5}",
                r.mu_hys,
                r.mu_energy,
                exact,
                exact.map(|x| r.mu_hys / x - 1.0),
                r.contact_area_ratio
            );
            println!(
                "dofs {} elements {} steps {} newton {} cutbacks {} lu {} wall {:.3} s assembly {:.3} s linear {:.3} s hold {:.3e} s",
                s.dofs,
                s.elements,
                s.steps,
                s.newton_iterations,
                s.cutbacks,
                s.factorisations,
                s.wall_seconds,
                s.assembly_seconds,
                s.linear_seconds,
                f.hold_time
            );
            println!(
                "periods {} periodic_error {:.2e} period_mu {:?}",
                f.period_mu.len(),
                f.periodic_error,
                f.period_mu
            );
        }
        Err(e) => println!("v {v:.3e} failed: {e}"),
    }
}
