//! Labelled curves: what a results plot draws and what its CSV holds, built once per frame from
//! the same list, so that an export holds exactly the curves on the screen, each with its label.
//!
//! A curve is a list of points in the quantities' own units (velocity in m/s, friction as a
//! number). The plot maps them to its axes (log10 where the axis is logarithmic; a value that a
//! log axis cannot show, zero or negative, is not drawn and the plot says so, the export keeps
//! it). Points of a computed result carry their status, drawn as the marker's shape so that it
//! reads without colour: a filled circle for `ok`, a triangle for `warning`, a cross in a ring
//! for `not_converged`.

use std::collections::{HashMap, HashSet};

use eframe::egui::Color32;
use egui_plot::{Line, MarkerShape, PlotPoints, PlotUi, Points};

use super::export::{Cell, Table};
use super::widgets::{Dash, HoverKey, LegendEntry, hover_key};
use crate::results::Status;

/// One point of a curve.
#[derive(Debug, Clone)]
pub struct CurvePoint {
    pub x: f64,
    pub y: f64,
    /// The status of a computed point; `None` for analytic curves.
    pub status: Option<Status>,
    /// What the hover read-out says about the point (its error budget); `None`: the plot's
    /// default read-out.
    pub hover: Option<String>,
}

/// A labelled curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// The legend label, also the `curve` column of the export.
    pub label: String,
    /// The quantity, as the export names it (`mu_hys`, `contact_area_ratio`).
    pub quantity: String,
    /// The run the curve belongs to (its label), for the export.
    pub run: String,
    pub color: Color32,
    pub dash: Dash,
    /// Line width; 0: no line, the points drawn as open squares (measured data).
    pub width: f32,
    /// Draw a status marker at every point.
    pub markers: bool,
    /// Radius of the status markers (points).
    pub marker_radius: f32,
    /// Draw the line as a wide translucent band (a reference the computed points lie on).
    pub band: bool,
    pub points: Vec<CurvePoint>,
}

impl Curve {
    /// The legend entry of the curve.
    pub fn legend_entry(&self) -> LegendEntry {
        LegendEntry {
            label: self.label.clone(),
            color: self.color,
            dash: self.dash,
            width: self.width,
            marker: self.markers,
        }
    }
}

/// Map a value to a plot axis: log10 on a log axis; `None` where the axis cannot show it.
pub fn to_axis(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        None
    } else if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

/// Curves as drawn on one plot.
pub struct Prepared {
    items: Vec<PreparedCurve>,
    /// Hover texts by (curve, plotted x, plotted y).
    pub hover: HashMap<HoverKey, String>,
    /// Points that the axes cannot show (zero or negative on a log axis).
    pub not_drawn: usize,
    /// Plotted coordinates of every drawn point (for the plot's bounds).
    pub extent: Vec<[f64; 2]>,
}

struct PreparedCurve {
    label: String,
    color: Color32,
    dash: Dash,
    width: f32,
    radius: f32,
    band: bool,
    line: Vec<[f64; 2]>,
    markers: Vec<(Status, [f64; 2])>,
}

/// Map `curves` to the axes (`xlog`, `ylog`), leaving out the `hidden` ones.
pub fn prepare(curves: &[Curve], xlog: bool, ylog: bool, hidden: &HashSet<String>) -> Prepared {
    let mut out = Prepared {
        items: Vec::new(),
        hover: HashMap::new(),
        not_drawn: 0,
        extent: Vec::new(),
    };
    for c in curves.iter().filter(|c| !hidden.contains(&c.label)) {
        let mut item = PreparedCurve {
            label: c.label.clone(),
            color: c.color,
            dash: c.dash,
            width: c.width,
            radius: c.marker_radius,
            band: c.band,
            line: Vec::new(),
            markers: Vec::new(),
        };
        for p in &c.points {
            let (Some(x), Some(y)) = (to_axis(p.x, xlog), to_axis(p.y, ylog)) else {
                if p.x.is_finite() && p.y.is_finite() {
                    out.not_drawn += 1;
                }
                continue;
            };
            item.line.push([x, y]);
            out.extent.push([x, y]);
            if let Some(h) = &p.hover {
                out.hover.insert(hover_key(&c.label, x, y), h.clone());
            }
            if c.markers {
                item.markers.push((p.status.unwrap_or_default(), [x, y]));
            }
        }
        out.items.push(item);
    }
    out
}

impl Prepared {
    /// Draw the curves into a plot.
    pub fn draw(self, pu: &mut PlotUi<'_>) {
        for c in self.items {
            if c.band && c.line.len() > 1 {
                pu.line(
                    Line::new(c.label.clone(), PlotPoints::new(c.line.clone()))
                        .color(c.color.gamma_multiply(0.35))
                        .width(c.width),
                );
            } else if c.width == 0.0 {
                // measured points: open squares, no line, no status
                pu.points(
                    Points::new(c.label.clone(), PlotPoints::new(c.line.clone()))
                        .color(c.color)
                        .shape(MarkerShape::Square)
                        .filled(false)
                        .radius(c.radius),
                );
                continue;
            } else if c.line.len() > 1 {
                pu.line(
                    Line::new(c.label.clone(), PlotPoints::new(c.line.clone()))
                        .color(c.color)
                        .width(c.width)
                        .style(c.dash.style()),
                );
            } else if c.line.len() == 1 && c.markers.is_empty() {
                pu.points(
                    Points::new(c.label.clone(), PlotPoints::new(c.line.clone()))
                        .color(c.color)
                        .radius(2.5),
                );
            }
            for status in [Status::Ok, Status::Warning, Status::NotConverged] {
                let pts: Vec<[f64; 2]> = c
                    .markers
                    .iter()
                    .filter(|(s, _)| *s == status)
                    .map(|(_, p)| *p)
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                match status {
                    Status::Ok => pu.points(
                        Points::new(c.label.clone(), PlotPoints::new(pts))
                            .color(c.color)
                            .shape(MarkerShape::Circle)
                            .filled(true)
                            .radius(c.radius),
                    ),
                    Status::Warning => pu.points(
                        Points::new(c.label.clone(), PlotPoints::new(pts))
                            .color(c.color)
                            .shape(MarkerShape::Up)
                            .filled(true)
                            .radius(c.radius + 2.0),
                    ),
                    Status::NotConverged => {
                        pu.points(
                            Points::new(c.label.clone(), PlotPoints::new(pts.clone()))
                                .color(NOT_CONVERGED)
                                .shape(MarkerShape::Circle)
                                .filled(false)
                                .radius(c.radius + 3.5),
                        );
                        pu.points(
                            Points::new(c.label.clone(), PlotPoints::new(pts))
                                .color(c.color)
                                .shape(MarkerShape::Cross)
                                .radius(c.radius + 2.5),
                        );
                    }
                }
            }
        }
    }
}

/// Ring colour of a point that did not converge.
pub const NOT_CONVERGED: Color32 = Color32::from_rgb(230, 60, 50);

/// The export of a plot's curves, long format: one row per point, with the curve's label, its
/// quantity and run, the coordinates in `x_column` and `y_column` and the point's status.
pub fn table(name: &str, x_column: &str, y_column: &str, curves: &[Curve]) -> Table {
    let mut t = Table::new(
        name,
        &["curve", "quantity", "run", x_column, y_column, "status"],
    );
    for c in curves {
        for p in &c.points {
            t.push_cells(vec![
                Cell::from(c.label.as_str()),
                Cell::from(c.quantity.as_str()),
                Cell::from(c.run.as_str()),
                Cell::Num(p.x),
                Cell::Num(p.y),
                Cell::from(p.status.map_or("", |s| s.as_str())),
            ]);
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(label: &str, ys: &[f64]) -> Curve {
        Curve {
            label: label.into(),
            quantity: "mu_hys".into(),
            run: "r".into(),
            color: Color32::WHITE,
            dash: Dash::Solid,
            width: 1.0,
            markers: true,
            marker_radius: 3.5,
            band: false,
            points: ys
                .iter()
                .enumerate()
                .map(|(i, y)| CurvePoint {
                    x: 10f64.powi(i as i32 - 3),
                    y: *y,
                    status: Some(Status::Ok),
                    hover: Some(format!("point {i}")),
                })
                .collect(),
        }
    }

    #[test]
    fn a_log_axis_leaves_out_what_it_cannot_show_and_says_how_many() {
        let c = [curve("a", &[0.0, 0.1, 1.0]), curve("b", &[0.5, -1.0, 2.0])];
        let p = prepare(&c, true, true, &HashSet::new());
        assert_eq!(p.not_drawn, 2);
        assert_eq!(p.extent.len(), 4);
        assert_eq!(
            p.hover.get(&hover_key("a", -2.0, 0.1f64.log10())),
            Some(&"point 1".to_string())
        );
        // hidden curves are not drawn, but stay in the export
        let hidden: HashSet<String> = ["b".to_string()].into();
        assert_eq!(prepare(&c, true, false, &hidden).extent.len(), 3);
        let t = table("mu_v_plot", "velocity_m_per_s", "mu", &c);
        assert_eq!(t.rows.len(), 6);
        assert_eq!(t.rows[3][0], Cell::Text("b".into()));
        assert_eq!(t.rows[4][4].num(), Some(-1.0));
    }
}
