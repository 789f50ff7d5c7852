//! The corrected-coupling investigation of issue 13 (release): `cargo run --release
//! --no-default-features --example coupling_corrected -- SCENE.toml [SCENE.toml ...]`.
//!
//! Two-scale small-strain scenes. Per velocity: the chain's `mu_hys` (the paper's coupling),
//! the whole band solved at once (`diagnostics.whole_band`), and the chain with the coarser
//! scale's own dissipation below its cut-off left out (`MicroResult::sub_band_mu` of the
//! coarsest run: the modal bulk dissipation at wavelengths shorter than the coarse band, which
//! the finer scale's table counts again; see docs/multiscale.md, "A corrected coupling"), with
//! both against the whole band. With two scales the subtraction after the run is the whole
//! correction (the finest table has no finer scale); more scales would need it in every
//! intermediate table, so they are refused here.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use rfx::scene::Scene;
use rfx::sweep::{realisation_chains, solve_point};

fn main() {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        eprintln!("usage: coupling_corrected SCENE.toml [SCENE.toml ...]");
        std::process::exit(2);
    }
    println!(
        "| scene | v (m/s) | mu_hys chain | whole band | corrected | chain - whole | corrected - whole | sub-band share of the coarse mu | A/A0 chain | whole band |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for path in &paths {
        let scene = match Scene::load(Path::new(path)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let chains = match realisation_chains(&scene) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        };
        let name = Path::new(path)
            .file_stem()
            .map_or(path.clone(), |s| s.to_string_lossy().into_owned());
        for i in 0..scene.conditions.velocities.len() {
            let (r, fields) =
                match solve_point(&scene, &chains, i, &mut |_, _| {}, &AtomicBool::new(false)) {
                    Ok(x) => x,
                    Err(e) => {
                        println!("| {name} | failed: {e} |");
                        continue;
                    }
                };
            if r.scales.len() != 2 {
                eprintln!(
                    "{path}: {} scales; this investigation takes two",
                    r.scales.len()
                );
                std::process::exit(2);
            }
            let Some(wb) = r.diagnostics.whole_band else {
                println!("| {name} | {:.0e} | no whole band |", r.velocity);
                continue;
            };
            let sub = fields.as_ref().and_then(|f| f.sub_band_mu).unwrap_or(0.0);
            let corrected = r.mu_hys - sub;
            println!(
                "| {name} | {:.0e} | {:.4e} | {:.4e} | {:.4e} | {:+.1} % | {:+.1} % | {:.1} % | {:.4} | {:.4} |",
                r.velocity,
                r.mu_hys,
                wb.mu_hys,
                corrected,
                100.0 * (r.mu_hys / wb.mu_hys - 1.0),
                100.0 * (corrected / wb.mu_hys - 1.0),
                100.0 * sub / r.mu_hys,
                r.contact_area_ratio,
                wb.contact_area_ratio
            );
        }
    }
}
