//! The files of CONTRACT.md: `summary.json`, `mu_v.csv`, `timeseries_<i>.csv`,
//! `pressure_<i>.csv` (`<i>` is the velocity's index in the scene), `measured.csv` (a scene
//! with `[measured]`: the measured points with their velocity shifted to the scene
//! temperature, [`crate::measured::MeasuredFriction::csv`]), and `theory.csv`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::{PointFailure, RunOutcome, VelocityResult};
use crate::results::{Staging, csv_cells, csv_text, number_cell};
use crate::scene::{Scene, SurfaceSpec};
use crate::theory::{Sinusoid, TheoryPoint, theory_for_profile};

/// Columns of `mu_v.csv`, in order; each is also a key of a `summary.json` result.
pub const MU_V_COLUMNS: [&str; 9] = [
    "velocity",
    "pressure",
    "mu_hys",
    "mu_adh",
    "mu_total",
    "contact_area_ratio",
    "mu_energy",
    "adhesion_shear_stress",
    "wall_seconds",
];

/// The diagnostics columns of `mu_v.csv` after [`MU_V_COLUMNS`] (and the spread columns of a
/// run with realisations): the fields of a result's `diagnostics` object (`whole_band` as its
/// two values, `warnings` joined by `" | "`; an empty cell for `null`).
pub const DIAGNOSTICS_COLUMNS: [&str; 10] = [
    "status",
    "energy_gap",
    "periodic_error",
    "table_error",
    "discretisation_error",
    "coupling_error",
    "whole_band_mu_hys",
    "whole_band_contact_area_ratio",
    "contact_residual",
    "warnings",
];

/// Columns of `mu_v.csv` added after [`MU_V_COLUMNS`] when the run has phase realisations
/// (`extend_realisations > 1`): the number of realisations and the sample standard deviation
/// of each mean (the keys of a result's `realisations` object).
pub const MU_V_SPREAD_COLUMNS: [(&str, &str); 5] = [
    ("mu_hys_std", "mu_hys"),
    ("mu_adh_std", "mu_adh"),
    ("mu_total_std", "mu_total"),
    ("contact_area_ratio_std", "contact_area_ratio"),
    ("mu_energy_std", "mu_energy"),
];

/// `mu_v.csv` from the `summary.json` result objects (so that `rfx merge` writes the same).
fn mu_v_csv(results: &[Value]) -> String {
    let spread = results.iter().any(|r| r.get("realisations").is_some());
    let mut header: Vec<&str> = MU_V_COLUMNS.to_vec();
    if spread {
        header.push("realisations");
        header.extend(MU_V_SPREAD_COLUMNS.iter().map(|c| c.0));
    }
    header.extend(DIAGNOSTICS_COLUMNS.iter());
    csv_cells(
        &header,
        results.iter().map(|r| {
            let d = &r["diagnostics"];
            let num = |v: &Value| number_cell(v.as_f64());
            let mut row: Vec<String> = MU_V_COLUMNS.iter().map(|k| num(&r[*k])).collect();
            if spread {
                let re = &r["realisations"];
                row.push(number_cell(re["seeds"].as_array().map(|a| a.len() as f64)));
                row.extend(MU_V_SPREAD_COLUMNS.iter().map(|c| num(&re[c.1]["std"])));
            }
            row.push(d["status"].as_str().unwrap_or_default().to_string());
            for k in [
                "energy_gap",
                "periodic_error",
                "table_error",
                "discretisation_error",
                "coupling_error",
            ] {
                row.push(num(&d[k]));
            }
            row.push(num(&d["whole_band"]["mu_hys"]));
            row.push(num(&d["whole_band"]["contact_area_ratio"]));
            row.push(num(&d["contact_residual"]));
            let warnings: Vec<&str> = d["warnings"]
                .as_array()
                .map(|a| a.iter().filter_map(|w| w.as_str()).collect())
                .unwrap_or_default();
            row.push(warnings.join(" | "));
            row
        }),
    )
}

fn timeseries_csv(r: &VelocityResult) -> String {
    csv_text(
        &[
            "time",
            "sliding_distance",
            "fx",
            "fz",
            "mu",
            "contact_area_ratio",
        ],
        r.timeseries.iter().map(|s| {
            vec![
                Some(s.time),
                Some(s.sliding_distance),
                Some(s.fx),
                Some(s.fz),
                Some(s.mu),
                Some(s.area),
            ]
        }),
    )
}

fn pressure_csv(r: &VelocityResult) -> String {
    csv_text(
        &["x", "pressure"],
        r.pressure_field
            .iter()
            .map(|(x, p)| vec![Some(*x), Some(*p)]),
    )
}

fn summary(
    scene_echo: Value,
    results: Vec<Value>,
    failures: &[PointFailure],
    extra: Option<(&str, Value)>,
) -> Value {
    let mut s = json!({
        "rfx_version": env!("CARGO_PKG_VERSION"),
        "scene": scene_echo,
        "results": results,
    });
    // the failed velocity points, only where there are any
    if !failures.is_empty() {
        s["failures"] = serde_json::to_value(failures).unwrap_or(Value::Null);
    }
    if let Some((k, v)) = extra {
        s[k] = v;
    }
    s
}

/// Write the results of `rfx run` into `dir`, atomically as a set (summary.json last).
pub fn write_run(scene: &Scene, outcome: &RunOutcome, dir: &Path) -> std::io::Result<()> {
    let mut st = Staging::new(dir)?;
    let results: Vec<Value> = outcome
        .results
        .iter()
        .map(|r| serde_json::to_value(r).unwrap_or(Value::Null))
        .collect();
    for r in &outcome.results {
        st.write(
            &format!("timeseries_{}.csv", r.index),
            timeseries_csv(r).as_bytes(),
        )?;
        st.write(
            &format!("pressure_{}.csv", r.index),
            pressure_csv(r).as_bytes(),
        )?;
    }
    st.write("mu_v.csv", mu_v_csv(&results).as_bytes())?;
    if let Some(m) = &scene.measured {
        let text = m
            .csv(&scene.material, scene.conditions.temperature)
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()))?;
        st.write("measured.csv", text.as_bytes())?;
    }
    let echo = serde_json::to_value(&scene.file).unwrap_or(Value::Null);
    let shard = outcome
        .shard
        .map(|s| ("shard", json!({ "index": s.index, "count": s.count, "velocities": scene.conditions.velocities.len() })));
    let mut all = summary(echo, results, &outcome.failures, shard);
    if let Some(ext) = &scene.scales.extension {
        all["continuation"] = serde_json::to_value(ext).unwrap_or(Value::Null);
    }
    let text = serde_json::to_string_pretty(&all).unwrap_or_default();
    st.write("summary.json", text.as_bytes())?;
    st.commit()
}

/// Why a merge was refused.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{0}: {1}")]
    Read(PathBuf, String),
    #[error("{0}: comes from a different scene than {1}")]
    SceneMismatch(PathBuf, PathBuf),
    #[error("the shards are incomplete: velocity indices {0:?} are missing")]
    Missing(Vec<usize>),
    #[error("{0}: cannot write: {1}")]
    Write(PathBuf, String),
}

/// `rfx merge`: join shard folders into one complete result folder.
pub fn merge_dirs(dirs: &[PathBuf], out: &Path) -> Result<(), MergeError> {
    let mut echo: Option<(Value, PathBuf)> = None;
    let mut continuation = Value::Null;
    let mut total = 0usize;
    let mut by_index: BTreeMap<usize, (Value, PathBuf)> = BTreeMap::new();
    let mut failures: Vec<PointFailure> = Vec::new();
    for d in dirs {
        let f = d.join("summary.json");
        let text =
            std::fs::read_to_string(&f).map_err(|e| MergeError::Read(f.clone(), e.to_string()))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| MergeError::Read(f.clone(), format!("not valid JSON: {e}")))?;
        let scene = v["scene"].clone();
        if continuation.is_null() {
            continuation = v["continuation"].clone();
        }
        match &echo {
            None => echo = Some((scene, f.clone())),
            Some((s, first)) if *s != scene => {
                return Err(MergeError::SceneMismatch(f, first.clone()));
            }
            _ => {}
        }
        let n = v["scene"]["conditions"]["velocities"]
            .as_array()
            .map_or(0, |a| a.len());
        total = total.max(n);
        let results = v["results"]
            .as_array()
            .ok_or_else(|| MergeError::Read(f.clone(), "has no `results` list".into()))?;
        for r in results {
            let i = r["index"]
                .as_u64()
                .ok_or_else(|| MergeError::Read(f.clone(), "a result has no `index`".into()))?
                as usize;
            by_index.insert(i, (r.clone(), d.clone()));
        }
        // a shard's failed points are part of it: carried into the merged summary
        if let Some(list) = v.get("failures") {
            let list: Vec<PointFailure> = serde_json::from_value(list.clone())
                .map_err(|e| MergeError::Read(f.clone(), format!("bad `failures` list: {e}")))?;
            failures.extend(list);
        }
    }
    failures.sort_by_key(|p| p.index);
    failures.dedup_by_key(|p| p.index);
    let missing: Vec<usize> = (0..total)
        .filter(|i| !by_index.contains_key(i) && !failures.iter().any(|p| p.index == *i))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing(missing));
    }
    let werr = |e: std::io::Error| MergeError::Write(out.to_path_buf(), e.to_string());
    let mut st = Staging::new(out).map_err(werr)?;
    for (i, (_, d)) in &by_index {
        for name in [format!("timeseries_{i}.csv"), format!("pressure_{i}.csv")] {
            let bytes = std::fs::read(d.join(&name))
                .map_err(|e| MergeError::Read(d.join(&name), e.to_string()))?;
            st.write(&name, &bytes).map_err(werr)?;
        }
    }
    if let Some(d) = dirs.iter().find(|d| d.join("measured.csv").exists()) {
        let f = d.join("measured.csv");
        let bytes = std::fs::read(&f).map_err(|e| MergeError::Read(f, e.to_string()))?;
        st.write("measured.csv", &bytes).map_err(werr)?;
    }
    let results: Vec<Value> = by_index.into_values().map(|(r, _)| r).collect();
    st.write("mu_v.csv", mu_v_csv(&results).as_bytes())
        .map_err(werr)?;
    let echo = echo.map(|e| e.0).unwrap_or(Value::Null);
    let extra = (!continuation.is_null()).then_some(("continuation", continuation));
    let text =
        serde_json::to_string_pretty(&summary(echo, results, &failures, extra)).unwrap_or_default();
    st.write("summary.json", text.as_bytes()).map_err(werr)?;
    st.commit().map_err(werr)
}

/// `rfx theory`: `theory.csv` with Persson's 1D and 2D curves and the exact sinusoid result.
pub fn write_theory(scene: &Scene, dir: &Path) -> Result<(), String> {
    let points = theory_points(scene)?;
    let text = csv_text(
        &[
            "velocity",
            "mu_persson_1d",
            "area_persson_1d",
            "mu_persson_2d",
            "area_persson_2d",
            "mu_exact",
            "area_exact",
        ],
        points.iter().map(|p| {
            vec![
                Some(p.velocity),
                Some(p.mu_persson_1d),
                Some(p.area_persson_1d),
                Some(p.mu_persson_2d),
                Some(p.area_persson_2d),
                p.mu_exact,
                p.area_exact,
            ]
        }),
    );
    let io = |e: std::io::Error| format!("{}: cannot write: {e}", dir.display());
    let mut st = Staging::new(dir).map_err(io)?;
    st.write("theory.csv", text.as_bytes()).map_err(io)?;
    st.commit().map_err(io)
}

/// The analytic curves for a scene's velocities: Persson 1D and 2D on the scene's PSD (the
/// wavelengths the FE resolves: down to the shortest wavelength, and with `extend_to` the
/// continued law below it, [`crate::theory::theory_for_continued`]), and for a sinusoid the
/// exact full-contact result where it applies.
pub fn theory_points(scene: &Scene) -> Result<Vec<TheoryPoint>, String> {
    if let Some(ext) = &scene.scales.extension {
        return crate::theory::theory_for_continued(
            &scene.profile,
            &ext.fit,
            ext.from,
            ext.to,
            &scene.material,
            scene.conditions.pressure,
            scene.conditions.temperature,
            &scene.conditions.velocities,
        )
        .map_err(|e| format!("{}: theory: {e}", scene.origin.display()));
    }
    let (sinusoid, shortest) =
        match &scene.surface {
            SurfaceSpec::Sinusoid { terms } if terms.len() == 1 => (
                Some(Sinusoid {
                    amplitude: terms[0].0,
                    wavelength: terms[0].1,
                }),
                None,
            ),
            SurfaceSpec::Sinusoid { .. } => (None, None),
            _ => (
                None,
                Some(scene.scales.shortest_wavelength.unwrap_or_else(|| {
                    crate::surface::default_shortest_wavelength(scene.profile.dx)
                })),
            ),
        };
    let mut points = theory_for_profile(
        &scene.profile,
        sinusoid,
        shortest,
        &scene.material,
        scene.conditions.pressure,
        scene.conditions.temperature,
        &scene.conditions.velocities,
    )
    .map_err(|e| format!("{}: theory: {e}", scene.origin.display()))?;
    if let SurfaceSpec::Sinusoid { terms } = &scene.surface
        && terms.len() > 1
    {
        for p in &mut points {
            p.mu_exact = exact_sum_of_sinusoids(scene, terms, p.velocity);
        }
    }
    Ok(points)
}

/// The exact full-contact friction of a sum of sinusoids: in full contact the small-strain
/// problem is linear and the terms add (PHYSICS.md section 7). Full contact is certain when
/// `p0 >= sum_i (k_i h_i / 2) |E*(k_i v)|` (the pressure can nowhere drop below zero).
pub fn exact_sum_of_sinusoids(scene: &Scene, terms: &[(f64, f64)], velocity: f64) -> Option<f64> {
    let (m, p0, t) = (
        &scene.material,
        scene.conditions.pressure,
        scene.conditions.temperature,
    );
    let mut amplitude_sum = 0.0;
    let mut mu = 0.0;
    for &(a, l) in terms {
        let k = 2.0 * std::f64::consts::PI / l;
        let e = m.plane_strain_modulus(k * velocity, t);
        amplitude_sum += 0.5 * k * a * e.norm();
        mu += k * k * a * a * e.im / (4.0 * p0);
    }
    (amplitude_sum <= p0).then_some(mu)
}
