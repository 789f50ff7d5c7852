//! The elastic contact area of a 1024-point rough line against the `tamaas` boundary-element
//! solver (release): `cargo run --release --example bench_tamaas [-- key=value ...]`.
//!
//! Needs `python3` with `tamaas` (`python3 -m pip install tamaas`). Prints a markdown table per
//! load: `A/A0` of the FE (rfx's edge measure and the node count), of tamaas (grid points with
//! positive traction), their difference, the FE and tamaas solve times and the FE peak memory
//! (VmHWM of each FE run), first for the default FE (the block condensed onto its contact face,
//! `numerics.small_strain_solver = "condensed"`), then for the full FE system of the same mesh
//! (`"full"`: the same small-slope contact, sparse LDLT Newton over all 74 753 unknowns). The
//! problem is in `tests/common/tamaas.rs` (shared with `tests/tamaas.rs`); the FE numerics are
//! the defaults with one surface element per sample. Optional overrides: `depth=`, `grading=`,
//! `ramp=` (FE numerics), `repeats=` (tamaas repeats, default 5), `loads=a,b,c`
//! (`p0 / (E* s_rms)`), `full=0` (skip the full FE), `verbose=1` (full FE time split to stderr).
//! The FE time is the whole `solve` (mesh, condensation, the load ramp), tamaas's its solve.
//!
//! A second table (`defaults=0` skips it) runs the same line as a user's scene at the default
//! settings: the 1024 heights as a profile file (`x,z` in m), one scale, the elastic rubber,
//! `model = "small_strain"` and no resolution key, so `numerics.tolerance` (standard: 1 %)
//! picks the mesh, at most one element per sample. Its time is the whole `run_scene` (the
//! chain built from the loaded profile, the resolution levels), first call and best of 3.

#[path = "../tests/common/tamaas.rs"]
mod common;

use common::{TamaasError, elastic_rubber, fe_area, fe_numerics, rough_line, tamaas_areas};
use rfx::solver::ElasticSolver;
use rfx::surface::stats::rms_slope;

fn main() {
    let profile = rough_line();
    let material = elastic_rubber();
    let (e, nu, estar) = common::young_poisson(&material);
    let slope = rms_slope(&profile.z, profile.dx);
    let mut numerics = fe_numerics();
    let mut loads = vec![0.02, 0.05, 0.1, 0.2, 0.4];
    let mut repeats = 5;
    let mut verbose = false;
    let mut with_full = true;
    let mut defaults = true;
    for kv in std::env::args().skip(1) {
        let Some((k, v)) = kv.split_once('=') else {
            eprintln!("ignored argument {kv}");
            continue;
        };
        match k {
            "depth" => numerics.depth_factor = v.parse().ok(),
            "grading" => numerics.grading = v.parse().ok(),
            "ramp" => numerics.ramp_steps = v.parse().ok(),
            "verbose" => verbose = v == "1",
            "full" => with_full = v != "0",
            "defaults" => defaults = v != "0",
            "repeats" => repeats = v.parse().unwrap_or(repeats),
            "loads" => loads = v.split(',').filter_map(|x| x.parse().ok()).collect(),
            _ => eprintln!("unknown key {k}"),
        }
    }
    let pressures: Vec<f64> = loads.iter().map(|f| f * estar * slope).collect();
    println!(
        "profile: {} ({} points, dx = {:.3e} m, rms slope {slope:.4}); E* = {estar:.4e} Pa (E = {e:.4e} Pa, nu = {nu:.4})",
        profile.source,
        profile.points(),
        profile.dx
    );
    let tm = match tamaas_areas(&profile, e, nu, &pressures, repeats) {
        Ok(t) => t,
        Err(TamaasError::NotInstalled(why)) => {
            println!("skipped: tamaas not installed ({why})");
            return;
        }
        Err(TamaasError::Failed(why)) => {
            eprintln!("tamaas failed: {why}");
            std::process::exit(1);
        }
    };
    let mut full_numerics = numerics.clone();
    full_numerics.small_strain_solver = Some(ElasticSolver::Full);
    println!(
        "\n| p0/E* | A/A0 FE | A/A0 FE (node count) | A/A0 tamaas | difference | FE s | tamaas s | ratio | FE contact iterations | FE peak memory | A/A0 full FE | full FE - FE | full FE s | full FE Newton its / LU (s per LU) | full FE peak memory |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut block = 0.0;
    let mut dofs = 0;
    // all the condensed runs first: the peak-memory reading of a run can only be trusted while
    // no larger run came before it in the process (freed pages stay resident)
    let condensed: Vec<_> = pressures
        .iter()
        .map(|p| {
            common::reset_hwm();
            let fe = fe_area(&profile, &material, *p, &numerics);
            (fe, common::vm_hwm_kb() as f64 / 1024.0)
        })
        .collect();
    for ((p, t), (fe, mem)) in pressures.iter().zip(&tm).zip(condensed) {
        let cell = match &fe {
            Ok(f) => {
                block = f.block_height;
                dofs = f.dofs;
                format!(
                    "{:.4} | {:.4} | {:.4} | {:+.2} % | {:.4} | {:.4} | {:.1} | {} | {mem:.0} MB",
                    f.area,
                    f.node_area,
                    t.area,
                    100.0 * (f.area / t.area - 1.0),
                    f.seconds,
                    t.seconds,
                    f.seconds / t.seconds,
                    f.newton_iterations
                )
            }
            Err(why) => format!("failed: {why} | | | | | | | |"),
        };
        let full_cell = if with_full {
            common::reset_hwm();
            let full = fe_area(&profile, &material, *p, &full_numerics);
            let mem = common::vm_hwm_kb() as f64 / 1024.0;
            if verbose && let Ok(f) = &full {
                eprintln!(
                    "  full FE: steps {} cutbacks {} assembly {:.3} s factor {:.3} s linear {:.3} s",
                    f.steps, f.cutbacks, f.assembly_seconds, f.factor_seconds, f.linear_seconds
                );
            }
            match (&full, &fe) {
                (Ok(f), Ok(c)) => format!(
                    "{:.4} | {:+.2} % | {:.2} | {} / {} ({:.3}) | {mem:.0} MB",
                    f.area,
                    100.0 * (f.area / c.area - 1.0),
                    f.seconds,
                    f.newton_iterations,
                    f.factorisations,
                    f.factor_seconds / f.factorisations.max(1) as f64
                ),
                (Err(why), _) => format!("failed: {why} | | | |"),
                (Ok(f), Err(_)) => format!("{:.4} | | {:.2} | | {mem:.0} MB", f.area, f.seconds),
            }
        } else {
            "| | | |".into()
        };
        println!("| {:.3e} | {cell} | {full_cell} |", p / estar);
    }
    println!(
        "\nFE: {dofs} unknowns, block height {block:.3e} m = {:.2} L, grading {}, {} ramp steps",
        block / profile.len(),
        numerics.grading(),
        numerics.ramp_steps()
    );
    if defaults {
        default_settings(&profile, &material, &pressures, estar, &tm);
    }
}

/// The line as a user's scene at the default settings (see the module doc).
fn default_settings(
    profile: &rfx::surface::Profile,
    material: &rfx::material::Material,
    pressures: &[f64],
    estar: f64,
    tm: &[common::TamaasRun],
) {
    use std::fmt::Write as _;
    use std::sync::atomic::AtomicBool;
    use std::time::Instant;
    let dir = std::env::temp_dir().join(format!("rfx_bench_tamaas_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let mut csv = String::from("x,z\n");
    for (i, z) in profile.z.iter().enumerate() {
        let _ = writeln!(csv, "{:.9e},{z:.9e}", i as f64 * profile.dx);
    }
    std::fs::write(dir.join("line.csv"), csv).expect("the profile file");
    println!(
        "\nDefault settings (scene: the line as a file, one scale, model = \"small_strain\", no \
         resolution key):\n"
    );
    println!(
        "| p0/E* | A/A0 FE | A/A0 tamaas | difference | discretisation_error | status | FE s (first) | FE s (best of 3) | tamaas s | ratio (best) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (p, t) in pressures.iter().zip(tm) {
        let text = format!(
            "[surface]\nkind = \"file\"\npath = \"line.csv\"\n\n[material]\nshear_modulus = {g:e}\n\
             bulk_modulus = {k:e}\n\n[conditions]\npressure = {p:e}\nvelocities = [1.0e-3]\ntemperature = 20.0\nwet = true\n\n\
             [numerics]\nmodel = \"small_strain\"\n",
            g = material.shear_modulus,
            k = material.bulk_modulus,
        );
        let path = dir.join("scene.toml");
        std::fs::write(&path, text).expect("the scene file");
        let scene = match rfx::scene::Scene::load(&path) {
            Ok(s) => s,
            Err(e) => {
                println!("| {:.3e} | scene refused: {e} |", p / estar);
                continue;
            }
        };
        let mut times = Vec::new();
        let mut out = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let r = rfx::sweep::run_scene(&scene, None, &|_| {}, &AtomicBool::new(false));
            times.push(t0.elapsed().as_secs_f64());
            out = Some(r);
        }
        match out.expect("three runs") {
            Ok(o) => {
                let r = &o.results[0];
                let d = &r.diagnostics;
                let best = times.iter().cloned().fold(f64::INFINITY, f64::min);
                println!(
                    "| {:.3e} | {:.4} | {:.4} | {:+.2} % | {} | {} | {:.4} | {:.4} | {:.4} | {:.1} |",
                    p / estar,
                    r.contact_area_ratio,
                    t.area,
                    100.0 * (r.contact_area_ratio / t.area - 1.0),
                    d.discretisation_error
                        .map_or("-".into(), |e| format!("{:.2} %", 100.0 * e)),
                    d.status.as_str(),
                    times[0],
                    best,
                    t.seconds,
                    best / t.seconds
                );
            }
            Err(e) => println!("| {:.3e} | failed: {e} |", p / estar),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
