//! Profile file loaders: two-column text (CSV, TSV, semicolon or whitespace separated) and the
//! CAPTIF stationary laser profiler `.dat` format.
//!
//! # Text layout accepted
//!
//! * Any number of header lines before the data: metadata (`Road Name<TAB>CAPTIF`), a line of
//!   column names (`x,z`, `x (mm),z (um)`, `Distance (mm)<TAB>Depth (mm)`) and a line of units
//!   (`mm,um`). A line is data when its first field is a number; every line before the first data
//!   line is header. Blank lines and lines starting with `#` or `%` are skipped anywhere.
//! * Separator: tab, semicolon, comma or runs of spaces, detected from the first data line (in that
//!   order of precedence). With a tab, semicolon or space separator a decimal comma (`0,125`) is
//!   accepted.
//! * Two columns `x, z`. A file with more columns needs either column names that identify the
//!   abscissa (`x`, `distance`, `position`) and the height (`z`, `y`, `height`, `depth`,
//!   `elevation`, `profile`), or [`LoadOptions::columns`].
//! * Units: [`LoadOptions::units`] if given; else a units line or units in the column names
//!   (`(mm)`, `[um]`); else metres.
//! * Sign: a height column named `depth...` holds depth below the sensor datum, so height =
//!   -depth. [`LoadOptions::invert`] flips the sign once more.
//! * Missing heights: `NaN`, `NA`, `N/A`, `null`, `none`, `-` or an empty field. They are
//!   drop-outs, filled by [`super::clean`]. A missing or non-finite `x` is an error.
//!
//! # CAPTIF `.dat`
//!
//! Recognised from its content (a line `*****DATA*****`), not from the extension: metadata lines,
//! the marker, the header `Data Point No:<TAB>Distance (mm)<TAB>Depth (mm)`, then three tab
//! separated columns. Distance and depth are in mm; height = -depth; drop-outs are `NaN`. Such
//! files have reference plates at both ends of the scan; with [`PlateMode::Auto`] (the default)
//! they are detected and cut ([`super::clean::detect_plates`]).
//!
//! The reader streams: it holds one line at a time (a reused byte buffer) and stores only the
//! parsed `x`, `z` and line number of each point.

use std::io::{BufRead, BufReader};
use std::path::Path;

use super::clean;
use super::options::RawData;
pub use super::options::{
    FileFormat, LengthUnit, LoadOptions, LoadReport, MIN_POINTS, Periodic, PlateMode, Units,
};
use super::{Profile, SurfaceError};

/// Loads a profile file (format detected from its content), cleans it ([`super::clean`]) and
/// returns a uniformly sampled [`Profile`] in metres that joins periodically: used as it is when
/// the record is periodic, end-matched when it is not ([`super::clean`], "Periodic and
/// non-periodic records").
pub fn load_profile(path: &Path, opts: &LoadOptions) -> Result<Profile, SurfaceError> {
    load_profile_with_report(path, opts).map(|(p, _)| p)
}

/// [`load_profile`] plus what was found and done.
pub fn load_profile_with_report(
    path: &Path,
    opts: &LoadOptions,
) -> Result<(Profile, LoadReport), SurfaceError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| SurfaceError::Io {
        path: name.clone(),
        source,
    })?;
    read_profile(BufReader::with_capacity(1 << 20, file), &name, opts)
}

/// Reads a profile from any buffered reader; `name` is used in messages and as the source.
pub fn read_profile<R: BufRead>(
    reader: R,
    name: &str,
    opts: &LoadOptions,
) -> Result<(Profile, LoadReport), SurfaceError> {
    let raw = parse(reader, name, opts)?;
    clean::prepare(raw, name, opts)
}

/// Header lines allowed before the first data line.
const MAX_HEADER_LINES: usize = 1000;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Delim {
    Byte(u8),
    Whitespace,
}

impl Delim {
    fn detect(line: &[u8]) -> Delim {
        for b in [b'\t', b';', b','] {
            if line.contains(&b) {
                return Delim::Byte(b);
            }
        }
        Delim::Whitespace
    }

    fn describe(self) -> &'static str {
        match self {
            Delim::Byte(b'\t') => "tab",
            Delim::Byte(b';') => "semicolon",
            Delim::Byte(b',') => "comma",
            Delim::Byte(_) => "separator",
            Delim::Whitespace => "spaces",
        }
    }

    /// Calls `f(index, field)` for each field (fields trimmed of spaces); returns the count.
    fn for_each<'a>(self, line: &'a [u8], mut f: impl FnMut(usize, &'a [u8])) -> usize {
        let mut n = 0;
        match self {
            Delim::Byte(d) => {
                for field in line.split(move |&b| b == d) {
                    f(n, field.trim_ascii());
                    n += 1;
                }
            }
            Delim::Whitespace => {
                for field in line
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|s| !s.is_empty())
                {
                    f(n, field);
                    n += 1;
                }
            }
        }
        n
    }

    fn fields(self, line: &str) -> Vec<String> {
        let mut v = Vec::new();
        self.for_each(line.as_bytes(), |_, s| {
            v.push(String::from_utf8_lossy(s).into_owned())
        });
        while v.last().is_some_and(|s| s.is_empty()) {
            v.pop();
        }
        v
    }
}

enum Num {
    Value(f64),
    Missing,
    Bad,
}

fn is_missing(f: &[u8]) -> bool {
    f.is_empty()
        || f == b"-"
        || f.eq_ignore_ascii_case(b"nan")
        || f.eq_ignore_ascii_case(b"-nan")
        || f.eq_ignore_ascii_case(b"na")
        || f.eq_ignore_ascii_case(b"n/a")
        || f.eq_ignore_ascii_case(b"null")
        || f.eq_ignore_ascii_case(b"none")
}

fn parse_num(f: &[u8], decimal_comma: bool) -> Num {
    if is_missing(f) {
        return Num::Missing;
    }
    let mut tmp = [0u8; 64];
    let bytes: &[u8] = if decimal_comma && f.contains(&b',') && f.len() <= tmp.len() {
        for (t, &b) in tmp.iter_mut().zip(f) {
            *t = if b == b',' { b'.' } else { b };
        }
        &tmp[..f.len()]
    } else {
        f
    };
    match std::str::from_utf8(bytes)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        Some(v) => Num::Value(v),
        None => Num::Bad,
    }
}

fn show(f: &[u8]) -> String {
    let s = String::from_utf8_lossy(f);
    if s.chars().count() > 40 {
        format!("{}...", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// Column layout fixed by the first data line.
struct Layout {
    delim: Delim,
    ncols: usize,
    xcol: usize,
    zcol: usize,
    trailing_delim: bool,
    decimal_comma: bool,
    xscale: f64,
    zscale: f64,
}

/// A column name with its units part removed, lower case: `"Depth (mm)"` -> `"depth"`.
fn base_name(name: &str) -> String {
    let mut s = name.to_lowercase();
    if let Some(i) = s.find(['(', '[']) {
        s.truncate(i);
    }
    s.trim().trim_end_matches(':').trim().to_string()
}

fn unit_in_name(name: &str) -> Option<LengthUnit> {
    let open = name.find(['(', '['])?;
    let close = name[open..].find([')', ']'])? + open;
    LengthUnit::parse(&name[open + 1..close])
}

fn is_x_name(b: &str) -> bool {
    b == "x" || b == "s" || b.contains("distance") || b.contains("position")
}

fn is_z_name(b: &str) -> bool {
    b == "z"
        || b == "y"
        || b == "h"
        || b.contains("height")
        || b.contains("depth")
        || b.contains("elevation")
        || b.contains("profile")
}

fn parse<R: BufRead>(
    mut reader: R,
    name: &str,
    opts: &LoadOptions,
) -> Result<RawData, SurfaceError> {
    let mut buf: Vec<u8> = Vec::with_capacity(256);
    let mut line_no = 0usize;
    let mut headers: Vec<String> = Vec::new();
    let mut captif = false;
    let mut layout: Option<Layout> = None;
    let mut depth = false;
    let mut units = Units::both(LengthUnit::M);
    let mut x: Vec<f64> = Vec::new();
    let mut z: Vec<f64> = Vec::new();
    let mut lines: Vec<u32> = Vec::new();
    let mut ascending = true;
    let mut bytes_seen = 0usize;

    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|source| SurfaceError::Io {
                path: name.to_string(),
                source,
            })?;
        if n == 0 {
            break;
        }
        bytes_seen += n;
        line_no += 1;
        let mut text: &[u8] = &buf;
        while let Some((&last, rest)) = text.split_last() {
            if last == b'\n' || last == b'\r' {
                text = rest;
            } else {
                break;
            }
        }
        if line_no == 1 && text.starts_with(&[0xEF, 0xBB, 0xBF]) {
            text = &text[3..];
        }
        if let Some(&b) = text
            .iter()
            .find(|&&b| b == 0 || b == 0x7f || (b < 0x20 && b != b'\t'))
        {
            return Err(SurfaceError::parse(
                name,
                line_no,
                format!("binary data (byte 0x{b:02x}): not a text profile file"),
            ));
        }
        let text = text.trim_ascii();
        if text.is_empty() || text[0] == b'#' || text[0] == b'%' {
            continue;
        }

        if layout.is_none() {
            let line = String::from_utf8_lossy(text).into_owned();
            if line.starts_with("*****DATA*****") {
                captif = true;
                headers.clear();
                continue;
            }
            let delim = Delim::detect(text);
            let mut first = None;
            let count = delim.for_each(text, |i, f| {
                if i == 0 {
                    first = Some(f);
                }
            });
            let numeric = first.is_some_and(|f| {
                matches!(
                    parse_num(f, !matches!(delim, Delim::Byte(b','))),
                    Num::Value(_)
                )
            });
            if !numeric {
                headers.push(line);
                if headers.len() > MAX_HEADER_LINES {
                    return Err(SurfaceError::parse(
                        name,
                        line_no,
                        format!(
                            "no numeric data in the first {MAX_HEADER_LINES} lines: expected \
                             two columns x, z"
                        ),
                    ));
                }
                continue;
            }
            let lay = make_layout(text, delim, count, &headers, name, line_no, opts)?;
            depth = lay.1;
            units = lay.2;
            layout = Some(lay.0);
        }
        let Some(lay) = layout.as_ref() else {
            continue;
        };

        let mut data = text;
        if lay.trailing_delim
            && let Delim::Byte(d) = lay.delim
            && data.last() == Some(&d)
        {
            data = &data[..data.len() - 1];
        }
        let mut xf: &[u8] = &[];
        let mut zf: &[u8] = &[];
        let count = lay.delim.for_each(data, |i, f| {
            if i == lay.xcol {
                xf = f;
            }
            if i == lay.zcol {
                zf = f;
            }
        });
        if count != lay.ncols {
            return Err(SurfaceError::parse(
                name,
                line_no,
                format!(
                    "wrong column count: {count} field(s) separated by {}, expected {} as in \
                     the first data line",
                    lay.delim.describe(),
                    lay.ncols
                ),
            ));
        }
        let xv = match parse_num(xf, lay.decimal_comma) {
            Num::Value(v) if v.is_finite() => v * lay.xscale,
            Num::Value(_) => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!("non-finite x '{}' in column {}", show(xf), lay.xcol + 1),
                ));
            }
            Num::Missing => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!("x is missing ('{}') in column {}", show(xf), lay.xcol + 1),
                ));
            }
            Num::Bad => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!("text '{}' in number column {} (x)", show(xf), lay.xcol + 1),
                ));
            }
        };
        let zv = match parse_num(zf, lay.decimal_comma) {
            Num::Value(v) if v.is_finite() => v * lay.zscale,
            Num::Value(_) => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!(
                        "infinite height '{}' in column {} (write NaN for a drop-out)",
                        show(zf),
                        lay.zcol + 1
                    ),
                ));
            }
            Num::Missing => f64::NAN,
            Num::Bad => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!(
                        "text '{}' in number column {} (height)",
                        show(zf),
                        lay.zcol + 1
                    ),
                ));
            }
        };
        if let Some(&prev) = x.last() {
            if xv == prev {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!(
                        "duplicate x = {} (the same as line {})",
                        show(xf),
                        lines.last().copied().unwrap_or(0)
                    ),
                ));
            }
            if xv < prev {
                ascending = false;
            }
        }
        x.push(xv);
        z.push(zv);
        lines.push(u32::try_from(line_no).unwrap_or(u32::MAX));
    }

    if bytes_seen == 0 {
        return Err(SurfaceError::parse(name, 1, "empty file"));
    }
    if layout.is_none() {
        return Err(SurfaceError::parse(
            name,
            line_no.max(1),
            "no data lines found: expected two columns x, z",
        ));
    }
    let first_line = lines.first().copied().unwrap_or(0) as usize;
    let last_line = lines.last().copied().unwrap_or(0) as usize;
    if x.len() < MIN_POINTS {
        let what = if x.len() == 1 {
            "only one data point".to_string()
        } else {
            format!("only {} data points", x.len())
        };
        return Err(SurfaceError::parse(
            name,
            last_line,
            format!("{what}: a profile needs at least {MIN_POINTS}"),
        ));
    }
    if z.iter().all(|v| v.is_nan()) {
        return Err(SurfaceError::parse(
            name,
            first_line,
            format!(
                "all {} heights (lines {first_line}-{last_line}) are missing (NaN)",
                z.len()
            ),
        ));
    }
    Ok(RawData {
        x,
        z,
        line: lines,
        format: if captif {
            FileFormat::Captif
        } else {
            FileFormat::Columns
        },
        units,
        depth,
        ascending,
    })
}

/// Fixes the columns, units and sign from the header lines and the first data line.
fn make_layout(
    text: &[u8],
    delim: Delim,
    count: usize,
    headers: &[String],
    name: &str,
    line_no: usize,
    opts: &LoadOptions,
) -> Result<(Layout, bool, Units), SurfaceError> {
    let trailing_delim = matches!(delim, Delim::Byte(d) if text.last() == Some(&d));
    let ncols = if trailing_delim { count - 1 } else { count };
    // With a separator other than the comma, a comma inside a number is a decimal comma.
    let decimal_comma = !matches!(delim, Delim::Byte(b','));

    // Header lines split like the data; a units line has only unit names.
    let mut unit_line: Option<Vec<LengthUnit>> = None;
    let mut names: Option<Vec<String>> = None;
    for h in headers.iter().rev() {
        let hd = Delim::detect(h.as_bytes());
        let fields = hd.fields(h);
        if fields.is_empty() {
            continue;
        }
        let parsed: Vec<Option<LengthUnit>> = fields.iter().map(|f| LengthUnit::parse(f)).collect();
        if unit_line.is_none() && parsed.iter().all(Option::is_some) {
            unit_line = Some(parsed.into_iter().flatten().collect());
            continue;
        }
        if names.is_none() && fields.len() == ncols {
            names = Some(fields);
        }
    }

    let (xcol, zcol) = if let Some([cx, cz]) = opts.columns {
        if cx >= ncols || cz >= ncols || cx == cz {
            return Err(SurfaceError::parse(
                name,
                line_no,
                format!(
                    "columns = [{cx}, {cz}] (zero-based) do not fit the {ncols} column(s) of \
                     the first data line"
                ),
            ));
        }
        (cx, cz)
    } else if ncols == 2 {
        (0, 1)
    } else {
        let found = names.as_ref().and_then(|n| {
            let b: Vec<String> = n.iter().map(|s| base_name(s)).collect();
            let xi = b.iter().position(|s| is_x_name(s))?;
            let zi = b
                .iter()
                .enumerate()
                .position(|(i, s)| i != xi && is_z_name(s))?;
            Some((xi, zi))
        });
        match found {
            Some(c) => c,
            None => {
                return Err(SurfaceError::parse(
                    name,
                    line_no,
                    format!(
                        "wrong column count: {ncols} field(s) separated by {}; expected two \
                         columns x, z (or column names such as x/distance and z/height/depth, \
                         or the `columns` option)",
                        delim.describe()
                    ),
                ));
            }
        }
    };

    let col_unit = |c: usize| -> Option<LengthUnit> {
        if let Some(u) = &unit_line {
            if u.len() == ncols {
                return u.get(c).copied();
            }
            if u.len() == 2 {
                return Some(if c == xcol { u[0] } else { u[1] });
            }
        }
        names.as_ref().and_then(|n| unit_in_name(&n[c]))
    };
    let units = opts.units.unwrap_or(Units {
        x: col_unit(xcol).unwrap_or(LengthUnit::M),
        z: col_unit(zcol).unwrap_or(LengthUnit::M),
    });
    let depth = names
        .as_ref()
        .is_some_and(|n| base_name(&n[zcol]).starts_with("depth"));
    Ok((
        Layout {
            delim,
            ncols,
            xcol,
            zcol,
            trailing_delim,
            decimal_comma,
            xscale: units.x.metres(),
            zscale: units.z.metres(),
        },
        depth,
        units,
    ))
}
