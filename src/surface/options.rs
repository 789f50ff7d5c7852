//! What the profile loader reads and takes: the options of a load ([`LoadOptions`]: units,
//! window, plates, periodicity, detrend, gap limits), the units of the columns, the parsed columns before
//! cleaning ([`RawData`]) and the report of what was found and done ([`LoadReport`]).
//!
//! Shared by the parser ([`super::load`]) and the cleaning chain ([`super::clean`]), which
//! import it and not each other's types.

use serde::{Deserialize, Serialize};

/// Default largest fraction of missing heights in a window.
pub const DEFAULT_MAX_MISSING_FRACTION: f64 = 0.2;
/// Upper bound of the default longest bridged gap (m).
pub const DEFAULT_MAX_GAP: f64 = 10e-3;
/// The default longest bridged gap as a fraction of the record length.
pub const DEFAULT_MAX_GAP_FRACTION: f64 = 0.05;

/// Where the texture lies between reference plates (file abscissa, m). `None`: no plate found at
/// that end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlateCut {
    /// First abscissa of the texture (after the start plate and its buffer).
    pub start: Option<f64>,
    /// Last abscissa of the texture (before the end plate and its buffer).
    pub end: Option<f64>,
}

/// A length unit of a column in a profile file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    #[serde(rename = "m")]
    M,
    #[serde(rename = "mm")]
    Mm,
    #[serde(rename = "um", alias = "µm", alias = "μm", alias = "micron")]
    Um,
    #[serde(rename = "nm")]
    Nm,
    #[serde(rename = "in")]
    In,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Mm => 1e-3,
            LengthUnit::Um => 1e-6,
            LengthUnit::Nm => 1e-9,
            LengthUnit::In => 0.0254,
        }
    }

    /// The unit's short name (`m`, `mm`, `um`, `nm`, `in`).
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::M => "m",
            LengthUnit::Mm => "mm",
            LengthUnit::Um => "um",
            LengthUnit::Nm => "nm",
            LengthUnit::In => "in",
        }
    }

    /// Parses a unit name, case-insensitive, with optional brackets: `mm`, `(mm)`, `[um]`, `µm`,
    /// `micron`, `microns`, `m`, `nm`, `in`, `inch`.
    pub fn parse(s: &str) -> Option<LengthUnit> {
        let t = s
            .trim()
            .trim_start_matches(['(', '['])
            .trim_end_matches([')', ']'])
            .trim()
            .to_lowercase();
        Some(match t.as_str() {
            "m" | "metre" | "meter" | "metres" | "meters" => LengthUnit::M,
            "mm" | "millimetre" | "millimeter" | "millimetres" | "millimeters" => LengthUnit::Mm,
            "um" | "µm" | "μm" | "micron" | "microns" | "micrometre" | "micrometer" => {
                LengthUnit::Um
            }
            "nm" | "nanometre" | "nanometer" => LengthUnit::Nm,
            "in" | "inch" | "inches" => LengthUnit::In,
            _ => return None,
        })
    }
}

impl std::str::FromStr for LengthUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LengthUnit::parse(s).ok_or_else(|| format!("unknown length unit '{s}' (m, mm, um, nm, in)"))
    }
}

/// Units of the two columns: `x` (abscissa) and `z` (height).
///
/// Deserialises from a single unit for both (`units = "mm"`), a pair (`units = ["mm", "um"]`)
/// or a table (`units = { x = "mm", z = "um" }`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Units {
    pub x: LengthUnit,
    pub z: LengthUnit,
}

impl Units {
    /// The same unit for both columns.
    pub fn both(u: LengthUnit) -> Units {
        Units { x: u, z: u }
    }
}

impl<'de> Deserialize<'de> for Units {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            One(LengthUnit),
            Pair([LengthUnit; 2]),
            Table { x: LengthUnit, z: LengthUnit },
        }
        match Repr::deserialize(d) {
            Ok(Repr::One(u)) => Ok(Units::both(u)),
            Ok(Repr::Pair([x, z])) => Ok(Units { x, z }),
            Ok(Repr::Table { x, z }) => Ok(Units { x, z }),
            Err(_) => Err(serde::de::Error::custom(
                "units must be a unit (\"mm\"), a pair ([\"mm\", \"um\"]) or a table \
                 ({ x = \"mm\", z = \"um\" }); units are m, mm, um, nm, in",
            )),
        }
    }
}

/// What to do with instrument reference plates at the ends of a scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlateMode {
    /// Cut them in CAPTIF files, leave other files untouched.
    #[default]
    Auto,
    /// Detect and cut them in any file.
    Cut,
    /// Never cut.
    Keep,
}

/// Whether a record's heights join periodically ([`LoadOptions::periodic`]): `"auto"` (the
/// test of [`super::clean::is_periodic`]), `true` or `false` in TOML.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Periodic {
    /// Decide from the record: its end mismatch against its rms sample-to-sample step.
    #[default]
    Auto,
    /// Periodic: used as it is (no tilt removed; the mean only when `detrend = true`).
    Yes,
    /// Not periodic: end-matched (the line through its two end points removed).
    No,
}

impl Periodic {
    /// `"auto"`, `"true"`, `"false"` (for messages and the GUI).
    pub fn name(self) -> &'static str {
        match self {
            Periodic::Auto => "auto",
            Periodic::Yes => "true",
            Periodic::No => "false",
        }
    }
}

impl Serialize for Periodic {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Periodic::Auto => s.serialize_str("auto"),
            Periodic::Yes => s.serialize_bool(true),
            Periodic::No => s.serialize_bool(false),
        }
    }
}

impl<'de> Deserialize<'de> for Periodic {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Flag(bool),
            Word(String),
        }
        let bad = || {
            serde::de::Error::custom(
                "periodic must be \"auto\" (decided from the record's ends), true or false",
            )
        };
        match Repr::deserialize(d).map_err(|_| bad())? {
            Repr::Flag(true) => Ok(Periodic::Yes),
            Repr::Flag(false) => Ok(Periodic::No),
            Repr::Word(w) if w.eq_ignore_ascii_case("auto") => Ok(Periodic::Auto),
            Repr::Word(_) => Err(bad()),
        }
    }
}

/// The detected file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileFormat {
    /// Delimited text columns.
    Columns,
    /// CAPTIF stationary laser profiler `.dat`.
    Captif,
}

/// Options of [`super::load::load_profile`]. `LoadOptions::default()` loads a plain `x,z` CSV in metres and a
/// CAPTIF `.dat` file correctly.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadOptions {
    /// Column units; overrides units read from the header. Default: from the header, else m.
    pub units: Option<Units>,
    /// Flip the sign of the heights (after the depth-to-height conversion).
    pub invert: bool,
    /// `[x_start, length]` (m) in the file's own abscissa (converted to m): keep the points with
    /// `x_start <= x < x_start + length`. Default: the whole (plate-free) record.
    pub window: Option<[f64; 2]>,
    /// Reference plate handling (default [`PlateMode::Auto`]).
    pub plates: PlateMode,
    /// Is the record periodic (its heights join at the ends)? Default [`Periodic::Auto`]: decided
    /// by [`super::clean::is_periodic`]. A periodic record is used as it is; a non-periodic one is
    /// end-matched (see [`super::clean`]), so that no jump between its ends is ever solved.
    pub periodic: Periodic,
    /// Remove the mean height (and, on a non-periodic record, its tilt: the end-matching line is
    /// removed in any case). Default ([`None`]): `true` for a non-periodic record, `false` for a
    /// periodic one (used as it is). A periodic record is never given a tilt: its least-squares
    /// line is an artefact of where the period starts (a sine over one period has one).
    pub detrend: Option<bool>,
    /// Longest run of missing heights that is bridged by linear interpolation, as the span (m)
    /// between the valid neighbours. Default ([`None`]): `min(10 mm, 5 % of the record)`, see
    /// [`super::clean::default_max_gap`].
    pub max_gap: Option<f64>,
    /// Largest fraction of missing heights accepted in the window (default 0.2).
    pub max_missing_fraction: f64,
    /// Spike filter threshold as a slope (dimensionless); `None` (default) = off. See
    /// [`super::clean::remove_spikes`].
    pub spike_slope: Option<f64>,
    /// Zero-based column indices `[x, z]` for files with more than two columns.
    pub columns: Option<[usize; 2]>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            units: None,
            invert: false,
            window: None,
            plates: PlateMode::Auto,
            periodic: Periodic::Auto,
            detrend: None,
            max_gap: None,
            max_missing_fraction: DEFAULT_MAX_MISSING_FRACTION,
            spike_slope: None,
            columns: None,
        }
    }
}

/// What the loader found and did, for messages, tests and the GUI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadReport {
    pub format: FileFormat,
    /// Number of data lines read.
    pub data_lines: usize,
    /// Units used for `x` and `z`.
    pub units: Units,
    /// The height column held depth (height = -depth).
    pub depth_column: bool,
    /// The abscissa was not ascending and was sorted.
    pub sorted: bool,
    /// Reference plate cut, in the file's abscissa (m); `None` when plates were not looked for.
    pub plates: Option<PlateCut>,
    /// Missing heights dropped at the ends of the kept range (not filled).
    pub trimmed_missing: usize,
    /// Missing heights filled by linear interpolation.
    pub dropouts: usize,
    /// Longest bridged gap, span between valid neighbours (m); 0 if none.
    pub longest_gap: f64,
    /// Samples replaced by the spike filter.
    pub spikes: usize,
    /// The abscissa was not uniform and the profile was resampled (linear interpolation).
    pub resampled: bool,
    /// Sampling step of the result (m).
    pub spacing: f64,
    /// First and last abscissa kept (m, file coordinates).
    pub x_range: [f64; 2],
    /// Mean and slope (m/m) removed (the mean by the detrend, the slope by the end matching of a
    /// non-periodic record; 0 where nothing was removed), in output height sign.
    pub removed_trend: [f64; 2],
    /// The record was taken as periodic (used as it is) rather than end-matched.
    pub periodic: bool,
    /// The periodicity test's figure: `|z_last - z_first|` over the rms sample-to-sample step
    /// (after a closing duplicate sample was dropped); periodic when at most
    /// [`super::clean::PERIODIC_STEPS`] with `periodic = "auto"`.
    pub end_mismatch: f64,
    /// The last sample repeated the first (a closed record, `x` from 0 to the period inclusive)
    /// and was dropped: the period is then the record length.
    pub closed: bool,
}

/// Parsed columns before cleaning. `z` is NaN where missing; `x`, `z` in metres, `z` as read
/// (depth not yet negated).
#[derive(Debug, Clone)]
pub(crate) struct RawData {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub line: Vec<u32>,
    pub format: FileFormat,
    pub units: Units,
    pub depth: bool,
    pub ascending: bool,
}

/// Smallest number of points a profile may have after loading.
pub const MIN_POINTS: usize = 4;
