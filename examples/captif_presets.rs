//! The three presets on the CAPTIF two-scale scene, FE against Persson (release):
//! `cargo run --release --no-default-features --example captif_presets -- [SCENE.toml] [OUT_DIR]`.
//!
//! Runs the scene (default `assets/scenes/captif_two_scale.toml`, which reads
//! `../shared/surfaces/`) once per preset, dry, through `rfx::sweep::run_scene` (what `rfx run`
//! does) and the Persson curves of `rfx::sweep::theory_points` (what `rfx theory` does) for the
//! same scene, then writes `OUT_DIR/captif_presets.csv`, `captif_presets_mu.png` (mu_hys,
//! mu_adh, mu_total and Persson's mu_visc against v) and `captif_presets_area.png` (A/A0, FE and
//! Persson) and prints the markdown table of the README. OUT_DIR defaults to `docs`.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rfx::plot::{Figure, Series, write_png};
use rfx::scene::Scene;
use rfx::sweep::{run_scene, theory_points};

const PRESETS: [&str; 3] = ["soft_tread", "filled_sbr", "high_tg_tread"];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = PathBuf::from(
        args.first()
            .cloned()
            .unwrap_or_else(|| "assets/scenes/captif_two_scale.toml".into()),
    );
    let out = PathBuf::from(args.get(1).cloned().unwrap_or_else(|| "docs".into()));
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            std::process::exit(2);
        }
    };
    let mut csv = String::from(
        "preset,velocity,mu_hys,mu_adh,mu_total,contact_area_ratio,mu_energy,mu_persson_1d,area_persson_1d,mu_persson_2d,area_persson_2d,wall_seconds\n",
    );
    let mut rows = Vec::new();
    let mut mu_fig = Figure::new(
        "CAPTIF station 0, two scales, 0.3 MPa, 20 C, dry",
        "sliding velocity v (m/s)",
        "friction coefficient",
    )
    .log_x()
    .log_y();
    let mut area_fig = Figure::new(
        "A/A0 of the resolved band (2.5 mm and up)",
        "sliding velocity v (m/s)",
        "A/A0",
    )
    .log_x();
    let palette = [[0u8, 114, 178], [213, 94, 0], [0, 158, 115]];
    for (k, preset) in PRESETS.iter().enumerate() {
        let t = text.replace("preset = \"filled_sbr\"", &format!("preset = \"{preset}\""));
        let scene = match Scene::from_toml(&t, &path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let start = Instant::now();
        let run = match run_scene(&scene, None, &|_| {}, &AtomicBool::new(false)) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{preset}: {e}");
                std::process::exit(1);
            }
        };
        let theory = theory_points(&scene).unwrap_or_default();
        eprintln!(
            "{preset}: {} points in {:.1} s",
            run.results.len(),
            start.elapsed().as_secs_f64()
        );
        let c = Some(palette[k]);
        let pts = |f: &dyn Fn(&rfx::sweep::VelocityResult) -> f64| -> Vec<(f64, f64)> {
            run.results.iter().map(|r| (r.velocity, f(r))).collect()
        };
        mu_fig.series.push(Series {
            colour: c,
            ..Series::new(format!("{preset} mu_total"), pts(&|r| r.mu_total)).with_markers()
        });
        mu_fig.series.push(Series {
            colour: c,
            ..Series::new(format!("{preset} mu_hys (FE)"), pts(&|r| r.mu_hys)).with_markers()
        });
        mu_fig.series.push(Series {
            colour: c,
            ..Series::new(
                format!("{preset} mu_visc (Persson 1D)"),
                theory
                    .iter()
                    .map(|t| (t.velocity, t.mu_persson_1d))
                    .collect(),
            )
            .dashed()
        });
        area_fig.series.push(Series {
            colour: c,
            ..Series::new(format!("{preset} FE"), pts(&|r| r.contact_area_ratio)).with_markers()
        });
        area_fig.series.push(Series {
            colour: c,
            ..Series::new(
                format!("{preset} Persson 1D"),
                theory
                    .iter()
                    .map(|t| (t.velocity, t.area_persson_1d))
                    .collect(),
            )
            .dashed()
        });
        for r in &run.results {
            let th = theory
                .iter()
                .find(|t| (t.velocity / r.velocity - 1.0).abs() < 1e-9);
            let (m1, a1, m2, a2) = th.map_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN), |t| {
                (
                    t.mu_persson_1d,
                    t.area_persson_1d,
                    t.mu_persson_2d,
                    t.area_persson_2d,
                )
            });
            csv.push_str(&format!(
                "{preset},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:.2}\n",
                r.velocity,
                r.mu_hys,
                r.mu_adh,
                r.mu_total,
                r.contact_area_ratio,
                r.mu_energy,
                m1,
                a1,
                m2,
                a2,
                r.wall_seconds
            ));
            rows.push(format!(
                "| {preset} | {:.0e} | {:.3e} | {:.3e} | {:.3e} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:+.0e} |",
                r.velocity,
                r.mu_hys,
                m1,
                m2,
                r.contact_area_ratio,
                a1,
                a2,
                r.mu_adh,
                r.mu_total,
                r.mu_energy / r.mu_hys - 1.0
            ));
        }
    }
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("{}: {e}", out.display());
        std::process::exit(1);
    }
    let write = |name: &str, body: &str| {
        let p = out.join(name);
        if let Err(e) = std::fs::write(&p, body) {
            eprintln!("{}: {e}", p.display());
            std::process::exit(1);
        }
    };
    write("captif_presets.csv", &csv);
    for (fig, name) in [
        (&mu_fig, "captif_presets_mu.png"),
        (&area_fig, "captif_presets_area.png"),
    ] {
        if let Err(e) = write_png(fig, &out.join(name), 1000, 640) {
            eprintln!("{name}: {e}");
            std::process::exit(1);
        }
    }
    println!(
        "| preset | v (m/s) | mu_hys FE | mu_visc Persson 1D | Persson 2D | A/A0 FE | A/A0 Persson 1D | Persson 2D | mu_adh | mu_total | mu_energy/mu_hys - 1 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        println!("{r}");
    }
}
