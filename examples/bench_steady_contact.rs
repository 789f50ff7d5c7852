//! The steady sliding solver on large faces (release): `cargo run --release
//! --no-default-features --example bench_steady_contact [-- sizes=12,14,16 p0=2e5 v=1e-2
//! epw=8 material=filled_sbr]`.
//!
//! One rough single-scale window per size: a self-affine line (Hurst 0.8, 32 mm, flat PSD
//! above 8 mm, rms height 0.2 mm) with `2^p` samples, band-limited to 8 samples per shortest
//! wavelength, meshed with one surface element per sample (`elements_per_wavelength` = 8 per
//! shortest wavelength), the small-strain steady solver, the preset compound. Prints per size:
//! surface nodes, element rows, nodes in contact, wall time of the whole solve (and of the
//! error estimate's solve at half the elements in it), the `discretisation_error`, contact iterations (inner
//! conjugate-gradient iterations) and projection steps, the contact certificate (largest
//! relative residual), `mu_hys`, the energy gap `mu_energy / mu_hys - 1`, `A/A0`, and the peak memory (VmHWM) of the run.

use std::sync::atomic::AtomicBool;

use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::{SelfAffine, self_affine};

fn vm_hwm_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let mut sizes = vec![12u32, 14, 16];
    let mut p0 = 2.0e5;
    let mut v = 1.0e-2;
    let mut epw = 8usize;
    let mut material = "filled_sbr".to_string();
    // fixed band: the shortest wavelength (m) held while the nodes grow
    let mut band: Option<f64> = None;
    for kv in std::env::args().skip(1) {
        let Some((k, val)) = kv.split_once('=') else {
            continue;
        };
        match k {
            "sizes" => sizes = val.split(',').filter_map(|x| x.parse().ok()).collect(),
            "p0" => p0 = val.parse().unwrap_or(p0),
            "v" => v = val.parse().unwrap_or(v),
            "epw" => epw = val.parse().unwrap_or(epw),
            "material" => material = val.to_string(),
            "band" => band = val.parse().ok(),
            _ => eprintln!("unknown key {k}"),
        }
    }
    let mat = rfx::material::presets::preset(&material).expect("a preset name");
    println!(
        "| nodes | rows | contact nodes | wall (s) | of which the error check at half the elements (s) | discretisation_error | inner its | projection steps | certificate | mu_hys | energy gap | A/A0 | peak memory (MB) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for p in sizes {
        let n = 1usize << p;
        let length = 0.032;
        let short = band.unwrap_or(epw as f64 * length / n as f64);
        let epw = (short / (length / n as f64)).round() as usize;
        let profile = self_affine(&SelfAffine {
            hurst: 0.8,
            rms_height: 2.0e-4,
            length,
            points: n,
            long_cutoff: length,
            rolloff: 8.0e-3,
            short_cutoff: short,
            seed: 11,
        })
        .expect("valid generator parameters");
        let numerics = Numerics {
            model: Model::SmallStrain,
            elements_per_wavelength: Some(epw),
            ..Numerics::default()
        };
        let problem = MicroProblem {
            profile,
            material: mat.clone(),
            temperature: 20.0,
            pressure: p0,
            velocity: v,
            shortest_wavelength: short,
            numerics,
            local_law: None,
        };
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        let cancel = AtomicBool::new(false);
        match solve(&problem, &mut |_| {}, &cancel) {
            Ok(r) => println!(
                "| 2^{p} | {} | {} | {:.2} | {:.2} | {} | {} | {} | {:.1e} | {:.5e} | {:+.1e} | {:.4} | {:.0} |",
                r.mesh.ny,
                r.pressure.iter().filter(|(_, p)| *p > 0.0).count(),
                r.stats.wall_seconds,
                r.stats.levels.first().map_or(0.0, |l| l[3]),
                r.diagnostics
                    .discretisation_error
                    .map_or("-".into(), |e| format!("{:.2} %", 100.0 * e)),
                r.stats.newton_iterations,
                r.stats.projection_steps,
                r.diagnostics.contact_residual.unwrap_or(f64::NAN),
                r.mu_hys,
                r.diagnostics.energy_gap.unwrap_or(f64::NAN),
                r.contact_area_ratio,
                vm_hwm_mb()
            ),
            Err(e) => println!("| 2^{p} | - | failed: {e} |"),
        }
    }
}
