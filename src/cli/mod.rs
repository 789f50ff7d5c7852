//! The headless command line (CONTRACT.md). Exit status: 0 success, 2 bad input (one line on
//! stderr naming the file, key or line), 1 solver failure (with the reason).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};

use crate::scene::Scene;

#[derive(Parser, Debug)]
#[command(
    name = "rfx",
    version,
    about = "Rubber friction on rough roads: multiscale FE explorer"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Open the explorer, optionally on a scene file.
    Gui { scene: Option<PathBuf> },
    /// Run a scene headless; progress on stderr, results into DIR.
    Run {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Compute only shard K of N of the velocity sweep (1-based), e.g. `--shard 2/8`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Join the result folders of a sharded run into one.
    Merge {
        /// Shard result folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Profile statistics as JSON on stdout.
    Surface {
        profile: PathBuf,
        /// Cut-off wavelength (m); repeat for several, largest first.
        #[arg(long = "cutoff", value_name = "M")]
        cutoffs: Vec<f64>,
        /// Shortest wavelength kept (m); default: a few sampling steps.
        #[arg(long, value_name = "M")]
        shortest_wavelength: Option<f64>,
        /// Write the PSD C1(q) to this CSV file.
        #[arg(long, value_name = "FILE.csv")]
        psd: Option<PathBuf>,
        /// Length unit of both columns of a plain two-column file: m, mm, um, nm or in.
        #[arg(long)]
        units: Option<String>,
        /// Negate heights.
        #[arg(long)]
        invert: bool,
        /// Whether the record joins periodically: auto (decided from its ends), true or false.
        #[arg(long, value_name = "auto|true|false")]
        periodic: Option<String>,
        /// Remove the mean (default: for a non-periodic record only): true or false.
        #[arg(long, value_name = "true|false")]
        detrend: Option<bool>,
        /// Continue the PSD self-affinely below the shortest wavelength down to this one (m):
        /// prints the continued scales' bands.
        #[arg(long, value_name = "M")]
        extend_to: Option<f64>,
        /// Hurst exponent of the continuation (default: fitted).
        #[arg(long, value_name = "H")]
        extend_hurst: Option<f64>,
    },
    /// Analytic and semi-analytic curves (Persson, exact sinusoid) for the scene.
    Theory {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Fit the adhesion law tau0, v0, c to measured friction: fit.json and scene.toml in DIR.
    FitAdhesion {
        scene: PathBuf,
        /// Measured friction CSV: velocity (m/s), mu, optional temperature (C), condition.
        #[arg(long, value_name = "FILE.csv")]
        measured: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// The scene at rising resolution: error against run time.
    Convergence {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        quiet: bool,
    },
}

/// What went wrong, and so which exit status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit status 2.
    #[error("{0}")]
    Input(String),
    /// The solver failed: exit status 1.
    #[error("{0}")]
    Solver(String),
}

impl CliError {
    fn code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Solver(_) => 1,
        }
    }
}

fn input(e: impl std::fmt::Display) -> CliError {
    CliError::Input(e.to_string())
}

/// Entry point of the `rfx` binary; returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match dispatch(cli.command) {
        Ok(()) => 0,
        Err(e) => {
            // (a closed stderr is no reason to panic: the exit status still tells)
            let _ = writeln!(std::io::stderr(), "rfx: {e}");
            e.code()
        }
    }
}

fn dispatch(cmd: Option<Command>) -> Result<(), CliError> {
    match cmd {
        None => open_gui(None),
        Some(Command::Gui { scene }) => open_gui(scene),
        Some(Command::Run {
            scene,
            out,
            quiet,
            shard,
        }) => run(&scene, &out, quiet, shard.as_deref()),
        Some(Command::Merge { dirs, out }) => crate::sweep::merge_dirs(&dirs, &out).map_err(input),
        Some(Command::Surface {
            profile,
            cutoffs,
            shortest_wavelength,
            psd,
            units,
            invert,
            periodic,
            detrend,
            extend_to,
            extend_hurst,
        }) => surface(
            &profile,
            &cutoffs,
            shortest_wavelength,
            psd.as_deref(),
            LoadFlags {
                units,
                invert,
                periodic,
                detrend,
            },
            (extend_to, extend_hurst),
        ),
        Some(Command::Theory { scene, out }) => theory(&scene, &out),
        Some(Command::Convergence { scene, out, quiet }) => convergence(&scene, &out, quiet),
        Some(Command::FitAdhesion {
            scene,
            measured,
            out,
            quiet,
        }) => fit_adhesion(&scene, &measured, &out, quiet),
    }
}

#[cfg(feature = "gui")]
fn open_gui(scene: Option<PathBuf>) -> Result<(), CliError> {
    if let Some(s) = &scene {
        Scene::load(s).map_err(input)?;
    }
    crate::app::run_app(scene).map_err(CliError::Solver)
}

#[cfg(not(feature = "gui"))]
fn open_gui(_scene: Option<PathBuf>) -> Result<(), CliError> {
    Err(CliError::Input(
        "this rfx was built without the `gui` feature: use `rfx run`, or rebuild with default features".into(),
    ))
}

fn run(scene: &Path, out: &Path, quiet: bool, shard: Option<&str>) -> Result<(), CliError> {
    let scene = Scene::load(scene).map_err(input)?;
    let shard = match shard {
        Some(s) => Some(
            crate::sweep::Shard::parse(s).map_err(|m| CliError::Input(format!("--shard: {m}")))?,
        ),
        None => None,
    };
    let cancel = AtomicBool::new(false);
    let report = crate::sweep::StderrProgress::new(quiet);
    let outcome = crate::sweep::run_scene(&scene, shard, &|e| report.event(e), &cancel)
        .map_err(|e| CliError::Solver(e.to_string()))?;
    crate::sweep::write_run(&scene, &outcome, out)
        .map_err(|e| CliError::Solver(format!("{}: cannot write results: {e}", out.display())))?;
    report.done(out);
    // every result is written; a result that did not converge still fails the run (CONTRACT.md)
    let failed: Vec<&crate::sweep::VelocityResult> = outcome
        .results
        .iter()
        .filter(|r| r.diagnostics.status == crate::results::Status::NotConverged)
        .collect();
    if let Some(first) = outcome.failures.first() {
        return Err(CliError::Solver(format!(
            "{} of {} velocity point(s) failed (listed under `failures` in {}/summary.json; \
             the {} other result(s) written beside them); v = {:e} m/s: {}",
            outcome.failures.len(),
            outcome.failures.len() + outcome.results.len(),
            out.display(),
            outcome.results.len(),
            first.velocity,
            first.reason
        )));
    }
    if let Some(first) = failed.first() {
        let reason = first.diagnostics.warnings.join(" | ");
        return Err(CliError::Solver(format!(
            "{} of {} result(s) not converged (written to {} with their diagnostics); v = {:e} \
             m/s: {reason}",
            failed.len(),
            outcome.results.len(),
            out.display(),
            first.velocity
        )));
    }
    Ok(())
}

mod erased {
    /// Serialisation to a JSON value through a trait object.
    pub trait Ser {
        fn value(&self) -> Result<serde_json::Value, serde_json::Error>;
    }
    impl<T: serde::Serialize> Ser for T {
        fn value(&self) -> Result<serde_json::Value, serde_json::Error> {
            serde_json::to_value(self)
        }
    }
}

/// The loader flags of `rfx surface`.
struct LoadFlags {
    units: Option<String>,
    invert: bool,
    periodic: Option<String>,
    detrend: Option<bool>,
}

fn surface(
    path: &Path,
    cutoffs: &[f64],
    shortest: Option<f64>,
    psd: Option<&Path>,
    flags: LoadFlags,
    (extend_to, extend_hurst): (Option<f64>, Option<f64>),
) -> Result<(), CliError> {
    use crate::surface::continuation::{continued_bands, default_fit_long, fit_psd};
    use crate::surface::{LengthUnit, LoadOptions, Periodic, Units};
    let units = match flags.units {
        Some(u) => Some(Units::both(LengthUnit::parse(&u).ok_or_else(|| {
            CliError::Input(format!(
                "--units: unknown unit \"{u}\": use m, mm, um, nm or in"
            ))
        })?)),
        None => None,
    };
    let periodic = match flags.periodic.as_deref() {
        None | Some("auto") => Periodic::Auto,
        Some("true") => Periodic::Yes,
        Some("false") => Periodic::No,
        Some(other) => {
            return Err(CliError::Input(format!(
                "--periodic: \"{other}\": use auto, true or false"
            )));
        }
    };
    for (i, c) in cutoffs.iter().enumerate() {
        if !(c.is_finite() && *c > 0.0) {
            return Err(CliError::Input(format!(
                "--cutoff #{}: must be a positive length in m, got {c}",
                i + 1
            )));
        }
    }
    let opts = LoadOptions {
        units,
        invert: flags.invert,
        periodic,
        detrend: flags.detrend,
        ..Default::default()
    };
    let (profile, load) = crate::surface::load_profile_with_report(path, &opts).map_err(input)?;
    let report = crate::surface::surface_report(&profile, cutoffs, shortest).map_err(input)?;
    if let Some(psd_path) = psd {
        let spectrum = crate::surface::psd(&profile);
        crate::surface::write_psd_csv(&spectrum, psd_path)
            .map_err(|e| CliError::Input(format!("{}: cannot write: {e}", psd_path.display())))?;
    }
    let ser = |v: &dyn erased::Ser| v.value().map_err(|e| CliError::Solver(e.to_string()));
    let mut json = ser(&report)?;
    json["load"] = ser(&load)?;
    // the self-affine fit of the measured PSD from the end of the macro range
    let spectrum = crate::surface::psd(&profile);
    let fit = fit_psd(
        &spectrum,
        default_fit_long(profile.len(), cutoffs),
        extend_hurst,
    );
    match (&fit, extend_to) {
        (Ok(f), _) => json["psd_fit"] = ser(f)?,
        (Err(e), None) => json["psd_fit"] = serde_json::json!({ "error": e.to_string() }),
        (Err(e), Some(_)) => return Err(CliError::Input(format!("--extend-to: {e}"))),
    }
    if let Some(to) = extend_to {
        let from = report.shortest_wavelength;
        if !(to.is_finite() && to > 0.0 && to < from) {
            return Err(CliError::Input(format!(
                "--extend-to: must be a positive wavelength below the shortest wavelength {from:e} m, got {to}"
            )));
        }
        let bands: Vec<serde_json::Value> = continued_bands(from, to)
            .into_iter()
            .map(|(s, l)| serde_json::json!({ "shortest_wavelength": s, "longest_wavelength": l }))
            .collect();
        json["continuation"] = serde_json::json!({ "from": from, "to": to, "scales": bands });
    }
    let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Solver(e.to_string()))?;
    // a reader that closed the pipe early (`rfx surface FILE | head -1`) ends rfx quietly
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::Solver(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

fn theory(scene: &Path, out: &Path) -> Result<(), CliError> {
    let scene = Scene::load(scene).map_err(input)?;
    crate::sweep::write_theory(&scene, out).map_err(CliError::Solver)
}

fn fit_adhesion(scene: &Path, measured: &Path, out: &Path, quiet: bool) -> Result<(), CliError> {
    use crate::sweep::fit::{FitError, run_fit, write_fit};
    let scene = Scene::load(scene).map_err(input)?;
    let data = crate::measured::MeasuredFriction::load(measured).map_err(input)?;
    let cancel = AtomicBool::new(false);
    let report = crate::sweep::StderrProgress::new(quiet);
    let fit = run_fit(&scene, &data, &|e| report.event(e), &cancel).map_err(|e| match e {
        FitError::Input(m) | FitError::Data(m) => CliError::Input(m),
        FitError::Solver(m) => CliError::Solver(m),
        FitError::Cancelled => CliError::Solver("cancelled".into()),
    })?;
    write_fit(&scene, &fit, out)
        .map_err(|e| CliError::Solver(format!("{}: cannot write the fit: {e}", out.display())))?;
    if !quiet {
        eprintln!(
            "tau0 = {:.4e} +- {:.2e} Pa, v0 = {:.4e} +- {:.2e} m/s, c = {:.4} +- {:.4} ({} points, \
             residual rms {:.3e}): {}",
            fit.tau0,
            fit.tau0_error,
            fit.v0,
            fit.v0_error,
            fit.c,
            fit.c_error,
            fit.points,
            fit.residual_rms,
            out.display()
        );
    }
    Ok(())
}

fn convergence(scene: &Path, out: &Path, quiet: bool) -> Result<(), CliError> {
    let scene = Scene::load(scene).map_err(input)?;
    let cancel = AtomicBool::new(false);
    crate::convergence::run_and_write(&scene, out, quiet, &cancel).map_err(|e| match e {
        crate::convergence::ConvergenceError::Io(m) => CliError::Solver(m),
        crate::convergence::ConvergenceError::Solver(m) => CliError::Solver(m),
        crate::convergence::ConvergenceError::Cancelled => CliError::Solver("cancelled".into()),
    })
}
