//! Measured friction curves: the file a user brings (a friction tester's `mu(v)`, dry and wet,
//! at one or more temperatures), read with file-and-line error messages, and shifted to a
//! scene's temperature by WLF time-temperature superposition.
//!
//! # File
//!
//! Delimited text (comma, semicolon or tab, detected from the header line) with one header line
//! naming the columns, in any order, case-insensitive:
//!
//! * `velocity`: sliding velocity (m/s), required;
//! * `mu`: friction coefficient, required;
//! * `temperature`: degrees C, optional (an empty cell or a missing column: the scene's);
//! * `condition`: `dry` or `wet`, optional (missing: `dry`).
//!
//! A column name may carry its unit in brackets (`velocity (m/s)`, `temperature [C]`); only
//! m/s and C are accepted. Lines before the header that start with `#` and blank lines are
//! skipped anywhere. Every value is checked: `velocity > 0`, `mu >= 0`, finite numbers, a
//! temperature above the WLF singularity; the first bad value is an error naming the file, the
//! line and the column.
//!
//! # Temperatures
//!
//! Rubber friction is a function of `v a_T(T)` (PHYSICS.md sections 3 and 6), so a point
//! measured at `v` and temperature `T` belongs on a curve at the scene temperature `T_s` at the
//! shifted velocity `v_s = v a_T(T) / a_T(T_s)` ([`MeasuredFriction::shifted`]); a point without
//! a temperature is taken at `T_s`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::material::Material;

/// Dry or wet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Condition {
    Dry,
    Wet,
}

impl Condition {
    pub fn name(self) -> &'static str {
        match self {
            Condition::Dry => "dry",
            Condition::Wet => "wet",
        }
    }
}

/// One measured point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasuredPoint {
    /// Sliding velocity as measured (m/s).
    pub velocity: f64,
    pub mu: f64,
    /// Temperature of the measurement (C); `None`: the scene's.
    pub temperature: Option<f64>,
    pub condition: Condition,
    /// Line in the file (1-based).
    pub line: usize,
}

/// A measured friction file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredFriction {
    pub path: PathBuf,
    pub points: Vec<MeasuredPoint>,
}

/// A measured point at the scene temperature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShiftedPoint {
    pub point: MeasuredPoint,
    /// `v a_T(T) / a_T(T_s)` (m/s): the velocity at the scene temperature with the same
    /// `v a_T`.
    pub velocity: f64,
}

/// A measured friction file that cannot be used; the message names the file and the line.
#[derive(Debug, thiserror::Error)]
pub enum MeasuredError {
    #[error("{path}: cannot read the measured friction file: {reason}")]
    Read { path: String, reason: String },
    #[error("{path}, line {line}: {problem}")]
    Line {
        path: String,
        line: usize,
        problem: String,
    },
}

fn delimiter(header: &str) -> u8 {
    for d in [b'\t', b';', b','] {
        if header.as_bytes().contains(&d) {
            return d;
        }
    }
    b','
}

/// The column's name without a bracketed unit, and the unit.
fn name_and_unit(field: &str) -> (String, Option<String>) {
    let f = field.trim().trim_start_matches('\u{feff}');
    match f.find(['(', '[']) {
        Some(i) => {
            let unit = f[i + 1..]
                .trim_end_matches([')', ']'])
                .trim()
                .to_lowercase();
            (f[..i].trim().to_lowercase(), Some(unit))
        }
        None => (f.to_lowercase(), None),
    }
}

impl MeasuredFriction {
    /// Reads a measured friction file (see the module doc).
    pub fn load(path: &Path) -> Result<MeasuredFriction, MeasuredError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| MeasuredError::Read {
            path: name.clone(),
            reason: e.to_string(),
        })?;
        let mut m = MeasuredFriction::parse(&text, &name)?;
        m.path = path.to_path_buf();
        Ok(m)
    }

    /// Parses the text of a measured friction file; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<MeasuredFriction, MeasuredError> {
        let err = |line: usize, problem: String| MeasuredError::Line {
            path: name.to_string(),
            line,
            problem,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((hline, header)) = lines.next() else {
            return Err(err(
                1,
                "empty: expected a header line naming the columns velocity, mu (and optionally \
                 temperature, condition)"
                    .into(),
            ));
        };
        let d = delimiter(header);
        let split =
            |l: &str| -> Vec<String> { l.split(d as char).map(|f| f.trim().to_string()).collect() };
        let names = split(header);
        let (mut iv, mut imu, mut it, mut ic) = (None, None, None, None);
        for (i, f) in names.iter().enumerate() {
            let (n, unit) = name_and_unit(f);
            let slot = match n.as_str() {
                "velocity" | "v" | "speed" => &mut iv,
                "mu" | "friction" | "friction coefficient" => &mut imu,
                "temperature" | "t" | "temp" => &mut it,
                "condition" => &mut ic,
                _ => {
                    return Err(err(
                        hline,
                        format!(
                            "unknown column \"{f}\": the columns are velocity (m/s), mu, and \
                             optionally temperature (C) and condition (dry | wet)"
                        ),
                    ));
                }
            };
            if slot.is_some() {
                return Err(err(hline, format!("the column \"{n}\" appears twice")));
            }
            let unit_ok = match (n.as_str(), unit.as_deref()) {
                (_, None) => true,
                ("velocity" | "v" | "speed", Some(u)) => u == "m/s",
                ("temperature" | "t" | "temp", Some(u)) => matches!(u, "c" | "°c" | "degc"),
                (_, Some(u)) => u.is_empty() || u == "-",
            };
            if !unit_ok {
                return Err(err(
                    hline,
                    format!(
                        "column \"{f}\": unit not accepted (velocity in m/s, temperature in C)"
                    ),
                ));
            }
            *slot = Some(i);
        }
        let (Some(iv), Some(imu)) = (iv, imu) else {
            return Err(err(
                hline,
                format!(
                    "the header \"{header}\" must name the columns velocity and mu (optionally \
                     temperature and condition)"
                ),
            ));
        };
        let mut points = Vec::new();
        for (line, l) in lines {
            let f = split(l);
            if f.len() != names.len() {
                return Err(err(
                    line,
                    format!("{} field(s) where the header has {}", f.len(), names.len()),
                ));
            }
            let num = |i: usize, what: &str| -> Result<f64, MeasuredError> {
                let s = &f[i];
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| err(line, format!("{what}: \"{s}\" is not a finite number")))
            };
            let velocity = num(iv, "velocity")?;
            if velocity <= 0.0 {
                return Err(err(
                    line,
                    format!("velocity: {velocity} m/s must be positive"),
                ));
            }
            let mu = num(imu, "mu")?;
            if mu < 0.0 {
                return Err(err(line, format!("mu: {mu} must be >= 0")));
            }
            let temperature = match it {
                Some(i) if !f[i].is_empty() => {
                    let t = num(i, "temperature")?;
                    if !(-100.0..=300.0).contains(&t) {
                        return Err(err(
                            line,
                            format!("temperature: {t} C must lie in [-100, 300] C"),
                        ));
                    }
                    Some(t)
                }
                _ => None,
            };
            let condition = match ic.map(|i| f[i].to_lowercase()) {
                None => Condition::Dry,
                Some(c) if c.is_empty() || c == "dry" => Condition::Dry,
                Some(c) if c == "wet" => Condition::Wet,
                Some(c) => {
                    return Err(err(line, format!("condition: \"{c}\" must be dry or wet")));
                }
            };
            points.push(MeasuredPoint {
                velocity,
                mu,
                temperature,
                condition,
                line,
            });
        }
        if points.is_empty() {
            return Err(err(hline, "no data lines after the header".into()));
        }
        Ok(MeasuredFriction {
            path: PathBuf::from(name),
            points,
        })
    }

    /// The points shifted to `scene_temperature` (C) with `material`'s WLF factor (see the
    /// module doc). Errors naming the line when a point's temperature is at or below the WLF
    /// singularity.
    pub fn shifted(
        &self,
        material: &Material,
        scene_temperature: f64,
    ) -> Result<Vec<ShiftedPoint>, MeasuredError> {
        let a_s = material.shift_factor(scene_temperature);
        self.points
            .iter()
            .map(|p| {
                let a = match p.temperature {
                    None => a_s,
                    Some(t) => {
                        let w = &material.wlf;
                        if w.c2 + t - w.reference_temperature <= 0.0 {
                            return Err(MeasuredError::Line {
                                path: self.path.display().to_string(),
                                line: p.line,
                                problem: format!(
                                    "temperature: {t} C is at or below the WLF singularity \
                                     T_ref - C2 = {} C of the material",
                                    w.reference_temperature - w.c2
                                ),
                            });
                        }
                        material.shift_factor(t)
                    }
                };
                let velocity = p.velocity * a / a_s;
                if !(velocity.is_finite() && velocity > 0.0) {
                    return Err(MeasuredError::Line {
                        path: self.path.display().to_string(),
                        line: p.line,
                        problem: format!(
                            "the WLF shift of {} m/s to {scene_temperature} C is not finite",
                            p.velocity
                        ),
                    });
                }
                Ok(ShiftedPoint {
                    point: *p,
                    velocity,
                })
            })
            .collect()
    }

    /// The `measured.csv` of a run: `line, condition, temperature, velocity, velocity_shifted,
    /// mu`, one row per point, `velocity_shifted` at `scene_temperature` (see
    /// [`MeasuredFriction::shifted`]).
    pub fn csv(
        &self,
        material: &Material,
        scene_temperature: f64,
    ) -> Result<String, MeasuredError> {
        let shifted = self.shifted(material, scene_temperature)?;
        let mut w = csv::Writer::from_writer(Vec::new());
        let header = [
            "line",
            "condition",
            "temperature",
            "velocity",
            "velocity_shifted",
            "mu",
        ];
        // writing into a Vec cannot fail
        let _ = w.write_record(header);
        for s in &shifted {
            let p = &s.point;
            let _ = w.write_record([
                p.line.to_string(),
                p.condition.name().to_string(),
                p.temperature.map(|t| format!("{t:e}")).unwrap_or_default(),
                format!("{:e}", p.velocity),
                format!("{:e}", s.velocity),
                format!("{:e}", p.mu),
            ]);
        }
        Ok(String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_in_any_order_with_units() {
        let m = MeasuredFriction::parse(
            "# tester export\ncondition;Temperature [C];mu;Velocity (m/s)\n\
             dry;20;1.1;1e-3\nwet;;0.4;1e-2\n\n",
            "f.csv",
        )
        .unwrap();
        assert_eq!(m.points.len(), 2);
        assert_eq!(m.points[0].temperature, Some(20.0));
        assert_eq!(m.points[1].condition, Condition::Wet);
        assert_eq!(m.points[1].temperature, None);
        assert_eq!((m.points[1].velocity, m.points[1].line), (1e-2, 4));
    }

    #[test]
    fn bad_values_name_file_line_and_column() {
        for (text, line, what) in [
            ("velocity,mu\n1e-3,abc\n", 2, "mu"),
            ("velocity,mu\n1e-3,0.5\n-1,0.5\n", 3, "velocity"),
            ("velocity,mu\n1e-3\n", 2, "field"),
            ("velocity,mu,condition\n1e-3,0.5,damp\n", 2, "dry or wet"),
            ("velocity,mu,temperature\n1e-3,0.5,1000\n", 2, "temperature"),
            ("velocity,friction\n", 1, "no data"),
            ("speed (km/h),mu\n1,0.5\n", 1, "unit"),
            ("velocity,mu,colour\n1,0.5,red\n", 1, "unknown column"),
            ("mu\n0.5\n", 1, "velocity and mu"),
            ("", 1, "empty"),
        ] {
            let e = MeasuredFriction::parse(text, "m.csv")
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("m.csv") && e.contains(&format!("line {line}")) && e.contains(what),
                "{text:?}: {e}"
            );
        }
    }

    #[test]
    fn wlf_shift_to_the_scene_temperature() {
        let mat = crate::material::preset("filled_sbr").unwrap();
        let m =
            MeasuredFriction::parse("velocity,mu,temperature\n1e-3,1.0,40\n1e-3,1.0,\n", "t.csv")
                .unwrap();
        let s = m.shifted(&mat, 20.0).unwrap();
        let want = 1e-3 * mat.shift_factor(40.0) / mat.shift_factor(20.0);
        assert!((s[0].velocity / want - 1.0).abs() < 1e-12);
        assert!(s[0].velocity < 1e-3, "warmer is like slower");
        assert_eq!(s[1].velocity, 1e-3);
    }
}
