//! Small shared widgets: validated number fields with units, log-axis helpers, colour maps.

use eframe::egui;
use std::collections::HashSet;

use egui::{Color32, Rect, RichText, Sense, Stroke, Ui, pos2, vec2};
use egui_plot::{AxisHints, GridInput, GridMark, HoverPosition, LineStyle, Plot};

/// Colour of validation and error messages.
pub const ERROR_COLOR: Color32 = Color32::from_rgb(220, 60, 50);
/// Colour of warnings and of the stale mark.
pub const WARN_COLOR: Color32 = Color32::from_rgb(230, 170, 40);

/// A number the user types, shown in a display unit, stored in SI.
///
/// The field keeps the text as typed; `value()` is `Some` only while the text parses and lies in
/// `[min, max]`. The message under the field says what is wrong, with the unit.
#[derive(Debug, Clone)]
pub struct NumField {
    /// Label shown before the field; also its accessibility label.
    pub label: &'static str,
    /// Unit shown after the field (the display unit).
    pub unit: &'static str,
    /// SI value of one display unit (e.g. 1e3 for kPa, 1e-3 for mm, 1 for m/s).
    pub scale: f64,
    /// Allowed SI range, inclusive.
    pub min: f64,
    pub max: f64,
    pub text: String,
    /// Width of the text box (points): wide enough for the numbers the field holds.
    pub width: f32,
    error: Option<String>,
}

impl NumField {
    pub fn new(
        label: &'static str,
        unit: &'static str,
        scale: f64,
        range: (f64, f64),
        si: f64,
    ) -> Self {
        let mut f = NumField {
            label,
            unit,
            scale,
            min: range.0,
            max: range.1,
            text: String::new(),
            width: 80.0,
            error: None,
        };
        f.set_si(si);
        f
    }

    /// The same field with a text box `width` points wide.
    pub fn wide(mut self, width: f32) -> Self {
        self.width = width;
        self
    }

    /// Set the SI value (rewrites the text).
    pub fn set_si(&mut self, si: f64) {
        self.text = format_number(si / self.scale);
        self.validate();
    }

    /// The SI value, when the text is valid.
    pub fn value(&self) -> Option<f64> {
        if self.error.is_some() {
            None
        } else {
            parse_number(&self.text).map(|v| v * self.scale)
        }
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    fn validate(&mut self) {
        self.error = match parse_number(&self.text) {
            None => Some(format!(
                "{}: '{}' is not a number (in {})",
                self.label,
                self.text.trim(),
                self.unit
            )),
            Some(v) => {
                let si = v * self.scale;
                if si < self.min || si > self.max {
                    Some(format!(
                        "{}: must be between {} and {} {}, got {}",
                        self.label,
                        format_number(self.min / self.scale),
                        format_number(self.max / self.scale),
                        self.unit,
                        self.text.trim()
                    ))
                } else {
                    None
                }
            }
        };
    }

    /// Show label, text box, unit and (if any) the message; returns true when the value changed.
    pub fn ui(&mut self, ui: &mut Ui) -> bool {
        let mut changed = false;
        ui.horizontal(|ui| {
            let label = ui.label(self.label);
            let edit = egui::TextEdit::singleline(&mut self.text).desired_width(self.width);
            let r = ui.add(edit).labelled_by(label.id);
            ui.label(self.unit);
            if r.changed() {
                self.validate();
                changed = true;
            }
        });
        if let Some(e) = &self.error {
            ui.label(RichText::new(e).color(ERROR_COLOR).small());
        }
        changed
    }
}

/// Parse a number as typed: accepts `1e-3`, `0.001`, surrounding blanks, a decimal comma.
pub fn parse_number(text: &str) -> Option<f64> {
    let t = text.trim().replace(',', ".");
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A compact, round-trippable number for display.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:e}")
    }
}

/// `v` with `digits` significant digits, for read-only display (`15.96`, `0.2723`, `4.013e4`).
pub fn sig(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.prec$e}", prec = digits.saturating_sub(1))
    }
}

/// Pixels per value step that egui_plot's [`GridInput::base_step_size`] stands for (its default
/// `grid_spacing` minimum, which no plot here changes).
const GRID_PX: f64 = 8.0;

/// Least distance between labelled ticks: x labels are wide, y labels one line high.
const X_LABEL_PX: f64 = 60.0;
const Y_LABEL_PX: f64 = 22.0;
/// Below these spacings egui_plot paints no tick label (and fades them in up to the second
/// value). The unlabelled marks of [`linear_marks`] and [`decade_marks_px`] are spaced closer
/// than the first, the labelled ones at least the second.
const X_LABEL_SPACING: (f32, f32) = (50.0, 56.0);
const Y_LABEL_SPACING: (f32, f32) = (18.0, 20.0);
/// No label closer than this to the plot's edge (half a label): it would spill over the edge
/// into the axis of the other direction or the heading above.
const X_END_PX: f64 = 16.0;
const Y_END_PX: f64 = 6.0;

/// The smallest of 1, 2, 5 times a power of ten that is at least `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let e = raw.log10().floor();
    let p = 10f64.powf(e);
    let m = raw / p;
    let n = if m <= 1.0 + 1e-9 {
        1.0
    } else if m <= 2.0 + 1e-9 {
        2.0
    } else if m <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    n * p
}

/// Marks of a linear axis: labelled ticks at a 1-2-5 step at least `label_px` apart, minor lines
/// between; ticks within `end_px` of either edge get no label. egui_plot paints a label only
/// where `step_size` times the pixel scale exceeds its label spacing, so the unlabelled marks
/// carry the minor step.
fn linear_marks(input: GridInput, label_px: f64, end_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || input.base_step_size <= 0.0 {
        return Vec::new();
    }
    let per_px = input.base_step_size / GRID_PX;
    let major = nice_step(per_px * label_px);
    let mantissa = (major / 10f64.powf(major.log10().floor())).round();
    let minor = if mantissa == 2.0 {
        major / 4.0
    } else {
        major / 5.0
    };
    let step = if (hi - lo) / minor > 2000.0 {
        major
    } else {
        minor
    };
    let (first, last) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    if last - first > 4000 {
        return Vec::new();
    }
    let margin = end_px * per_px;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            let is_major = ((v / major).round() * major - v).abs() < 1e-6 * major;
            let near_end = v - lo < margin || hi - v < margin;
            GridMark {
                value: v,
                step_size: if is_major && !near_end {
                    major
                } else {
                    step.min(major / 4.0)
                },
            }
        })
        .collect()
}

/// Linear x axis marks (see [`linear_marks`]).
pub fn linear_x_marks(input: GridInput) -> Vec<GridMark> {
    linear_marks(input, X_LABEL_PX, X_END_PX)
}

/// Linear y axis marks (see [`linear_marks`]).
pub fn linear_y_marks(input: GridInput) -> Vec<GridMark> {
    linear_marks(input, Y_LABEL_PX, Y_END_PX)
}

/// A linear axis label: the mark's value with as many decimals as its step needs.
pub fn linear_label(mark: GridMark) -> String {
    let (v, s) = (mark.value, mark.step_size);
    if s <= 0.0 || !v.is_finite() {
        return String::new();
    }
    if v.abs() < 1e-9 * s {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&s) {
        // mantissa and exponent, with the digits the step resolves
        let e = v.abs().log10().floor();
        let digits = ((e - s.log10().floor()).max(0.0) as usize).min(6);
        let t = format!("{:.*e}", digits, v);
        return trim_exponent(&t);
    }
    let decimals = (-s.log10().floor()).max(0.0) as usize;
    let t = format!("{v:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// `2.50e6` -> `2.5e6`.
fn trim_exponent(t: &str) -> String {
    match t.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => t.to_string(),
    }
}

/// `step_size` of a labelled mark between decades (2 or 5 times a decade, where a decade is
/// wide enough): the formatter labels these and whole decades at a step of at least one.
const LABELLED_SUB: f64 = 0.25;

/// Format a log10 axis mark as the number it stands for (`1e-3`, `0.01`, `100`, `2`, `5e-4`);
/// only whole decades at a labelled step and the labelled marks between them carry a label.
pub fn log_axis_label(mark: GridMark) -> String {
    let v = mark.value;
    if mark.step_size >= 1.0 && (v - v.round()).abs() < 1e-9 {
        decade_text(v.round() as i32)
    } else if mark.step_size == LABELLED_SUB {
        let x = 10f64.powf(v);
        let e = x.log10().floor() as i32;
        let m = (x / 10f64.powi(e)).round();
        if (-2..=3).contains(&e) {
            format_number(m * 10f64.powi(e))
        } else {
            format!("{m}e{e}")
        }
    } else {
        String::new()
    }
}

/// `10^e` as a short label.
pub fn decade_text(e: i32) -> String {
    if (-2..=3).contains(&e) {
        format_number(10f64.powi(e))
    } else {
        format!("1e{e}")
    }
}

/// Marks of a log10 axis: whole decades, labelled every `k` decades (`k` in 1, 2, 5, 10, ...)
/// with labels at least `label_px` apart, thin lines at 2..9 times each decade when there is
/// room; no label within `end_px` of either edge.
fn decade_marks_px(input: GridInput, label_px: f64, end_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || input.base_step_size <= 0.0 {
        return Vec::new();
    }
    let per_px = input.base_step_size / GRID_PX;
    let decade_px = 1.0 / per_px;
    let k = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        .into_iter()
        .find(|k| k * decade_px >= label_px)
        .unwrap_or(200.0);
    let margin = end_px * per_px;
    let mut marks = Vec::new();
    let (first, last) = (lo.floor() as i64, hi.ceil() as i64);
    if last - first > 400 {
        return marks;
    }
    for d in first..=last {
        let v = d as f64;
        let major = (v / k).round() * k == v;
        let near_end = v - lo < margin || hi - v < margin;
        marks.push(GridMark {
            value: v,
            step_size: if major && !near_end {
                k
            } else if major {
                1e-3
            } else {
                // a decade between labelled ones (k > 1): a line, no label (half its spacing is
                // below egui_plot's label spacing, and the formatter labels steps >= 1 only)
                0.5
            },
        });
        if decade_px >= 60.0 {
            // 2 and 5 labelled where a decade holds four labels, 3 too where it holds seven
            let labelled = |m: usize| {
                (decade_px >= 4.0 * label_px && (m == 2 || m == 5))
                    || (decade_px >= 7.0 * label_px && m == 3)
            };
            for m in 2..10 {
                let x = v + (m as f64).log10();
                if x > lo && x < hi {
                    let near_end = x - lo < margin || hi - x < margin;
                    marks.push(GridMark {
                        value: x,
                        step_size: if labelled(m) && !near_end {
                            LABELLED_SUB
                        } else {
                            0.1
                        },
                    });
                }
            }
        }
    }
    marks
}

/// Log10 x axis marks (see [`decade_marks_px`]).
pub fn decade_x_marks(input: GridInput) -> Vec<GridMark> {
    decade_marks_px(input, X_LABEL_PX, X_END_PX)
}

/// Log10 y axis marks (see [`decade_marks_px`]).
pub fn decade_y_marks(input: GridInput) -> Vec<GridMark> {
    decade_marks_px(input, Y_LABEL_PX, Y_END_PX)
}

/// One axis of a plot: what it shows, its unit, and whether it is log10.
#[derive(Debug, Clone)]
pub struct Ax {
    /// Quantity as written in the read-out (`v`, `μ`, `q`).
    pub name: String,
    /// Unit, empty for a pure number.
    pub unit: String,
    /// The plotted values are log10 of the quantity.
    pub log: bool,
}

impl Ax {
    pub fn lin(name: &str, unit: &str) -> Ax {
        Ax {
            name: name.into(),
            unit: unit.into(),
            log: false,
        }
    }

    pub fn log(name: &str, unit: &str) -> Ax {
        Ax {
            log: true,
            ..Ax::lin(name, unit)
        }
    }

    /// The axis title: `v (m/s)`.
    pub fn title(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }

    /// The quantity at plotted coordinate `c`: `v = 1.23e-3 m/s`.
    pub fn value_text(&self, c: f64) -> String {
        let v = if self.log { 10f64.powf(c) } else { c };
        if self.unit.is_empty() {
            format!("{} = {}", self.name, sig(v, 4))
        } else {
            format!("{} = {} {}", self.name, sig(v, 4), self.unit)
        }
    }
}

/// A plot with the explorer's axes and navigation: 1-2-5 or decade ticks with real labels (none
/// spilling over the edges), the axis titles with units, a hover read-out of the nearest curve
/// point in the axes' own units, and no panning by the mouse wheel (a wheel over a plot scrolls
/// the panel it sits in; Ctrl + wheel zooms, drag pans, double-click or "reset view" restores).
pub fn plot(id: &str, x: &Ax, y: &Ax) -> Plot<'static> {
    let hints = |axis: AxisHints<'static>, a: &Ax, spacing: (f32, f32)| {
        let h = axis
            .label(a.title())
            .label_spacing(egui::Rangef::new(spacing.0, spacing.1));
        if a.log {
            h.formatter(|m, _| log_axis_label(m))
        } else {
            h.formatter(|m, _| linear_label(m))
        }
    };
    let mut p = Plot::new(id.to_string())
        .custom_x_axes(vec![hints(AxisHints::new_x(), x, X_LABEL_SPACING)])
        .custom_y_axes(vec![
            hints(AxisHints::new_y(), y, Y_LABEL_SPACING).min_thickness(36.0),
        ])
        .set_margin_fraction(vec2(0.06, 0.08))
        .allow_scroll(false)
        .allow_zoom(true)
        .allow_double_click_reset(true);
    p = if x.log {
        p.x_grid_spacer(decade_x_marks)
    } else {
        p.x_grid_spacer(linear_x_marks)
    };
    p = if y.log {
        p.y_grid_spacer(decade_y_marks)
    } else {
        p.y_grid_spacer(linear_y_marks)
    };
    let (x, y) = (x.clone(), y.clone());
    p.label_formatter(move |pos| Some(readout(pos, &x, &y)))
}

/// The read-out at the pointer: the nearest curve's name and point, or the coordinates.
pub fn readout(pos: &HoverPosition<'_>, x: &Ax, y: &Ax) -> String {
    match pos {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => format!(
            "{plot_name}\n{}\n{}",
            x.value_text(position.x),
            y.value_text(position.y)
        ),
        HoverPosition::Elsewhere { position } => {
            format!("{}\n{}", x.value_text(position.x), y.value_text(position.y))
        }
    }
}

/// A plot with hover texts of its own for given points (`(curve name, x, y) -> text`, the
/// coordinates as plotted): the friction plot's points carry their error budget.
pub fn with_hover_texts(
    p: Plot<'static>,
    x: &Ax,
    y: &Ax,
    texts: std::collections::HashMap<HoverKey, String>,
) -> Plot<'static> {
    let (x, y) = (x.clone(), y.clone());
    p.label_formatter(move |pos| {
        if let HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } = pos
            && let Some(t) = texts.get(&hover_key(plot_name, position.x, position.y))
        {
            return Some(t.clone());
        }
        Some(readout(pos, &x, &y))
    })
}

/// Key of a hover text: curve name and the plotted coordinates' bits.
pub type HoverKey = (String, u64, u64);

pub fn hover_key(name: &str, x: f64, y: f64) -> HoverKey {
    (name.to_string(), x.to_bits(), y.to_bits())
}

/// Show `plot` (named `id`, unique in its panel) with a "reset view" button over its corner
/// while the view is zoomed or panned away from its automatic bounds (the button's tooltip says
/// how to navigate). The closure's value comes back as `inner.0`; `inner.1` says whether the
/// view was moved.
pub fn show_plot<'a, R>(
    ui: &mut Ui,
    id: &str,
    plot: Plot<'a>,
    build: impl FnOnce(&mut egui_plot::PlotUi<'a>) -> R + 'a,
) -> egui_plot::PlotResponse<(R, bool)> {
    let key = ui.make_persistent_id(("rfx_reset_view", id));
    let asked = ui
        .ctx()
        .data_mut(|d| d.remove_temp::<bool>(key))
        .unwrap_or(false);
    let plot = if asked { plot.reset() } else { plot };
    let resp = plot.show(ui, |pu| {
        let moved = !pu.auto_bounds().all();
        (build(pu), moved)
    });
    if resp.inner.1 {
        let r = resp.response.rect;
        let b = Rect::from_min_size(pos2(r.max.x - 84.0, r.min.y + 3.0), vec2(80.0, 18.0));
        let clicked = ui
            .put(b, egui::Button::new(RichText::new("reset view").small()))
            .on_hover_text(NAV_HINT)
            .clicked();
        if clicked {
            ui.ctx().data_mut(|d| d.insert_temp(key, true));
            ui.ctx().request_repaint();
        }
    }
    resp
}

/// How the plots are navigated.
pub const NAV_HINT: &str =
    "Ctrl + mouse wheel: zoom · drag: pan · double-click or \"reset view\": automatic bounds";

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

impl Dash {
    pub fn style(self) -> LineStyle {
        match self {
            Dash::Solid => LineStyle::Solid,
            Dash::Dashed => LineStyle::Dashed { length: 8.0 },
            Dash::Dotted => LineStyle::Dotted { spacing: 4.0 },
        }
    }
}

/// One entry of a legend drawn beside a plot.
#[derive(Debug, Clone)]
pub struct LegendEntry {
    pub label: String,
    pub color: Color32,
    pub dash: Dash,
    pub width: f32,
    pub marker: bool,
}

/// A legend beside (not over) a plot: a line sample and the label per entry; clicking an entry
/// hides or shows its curve. Returns the label clicked, if any.
pub fn legend(ui: &mut Ui, entries: &[LegendEntry], hidden: &HashSet<String>) -> Option<String> {
    let mut clicked = None;
    for e in entries {
        let off = hidden.contains(&e.label);
        let text = if off {
            RichText::new(&e.label).weak().strikethrough()
        } else {
            RichText::new(&e.label)
        };
        // long labels wrap onto a second line rather than being cut
        let galley = egui::WidgetText::from(text).into_galley(
            ui,
            Some(egui::TextWrapMode::Wrap),
            ui.available_width() - 34.0,
            egui::TextStyle::Body,
        );
        let h = (galley.size().y + 2.0).max(18.0);
        let (rect, resp) = ui.allocate_exact_size(vec2(ui.available_width(), h), Sense::click());
        let painter = ui.painter_at(rect);
        let c = if off {
            e.color.gamma_multiply(0.25)
        } else {
            e.color
        };
        let y = rect.min.y + 9.0;
        let (x0, x1) = (rect.min.x + 2.0, rect.min.x + 28.0);
        let stroke = Stroke::new(e.width.min(2.5), c);
        match e.dash {
            Dash::Solid => {
                painter.line_segment([pos2(x0, y), pos2(x1, y)], stroke);
            }
            Dash::Dashed => {
                for s in [x0, x0 + 10.0, x0 + 20.0] {
                    painter.line_segment([pos2(s, y), pos2((s + 6.0).min(x1), y)], stroke);
                }
            }
            Dash::Dotted => {
                let mut s = x0;
                while s <= x1 {
                    painter.circle_filled(pos2(s, y), 1.1, c);
                    s += 4.0;
                }
            }
        }
        if e.marker {
            painter.circle_filled(pos2((x0 + x1) / 2.0, y), 3.0, c);
        }
        painter.galley(
            pos2(x1 + 5.0, rect.min.y + 1.0),
            galley,
            ui.visuals().text_color(),
        );
        if resp
            .on_hover_text(format!("{} (click to hide or show)", e.label))
            .clicked()
        {
            clicked = Some(e.label.clone());
        }
    }
    clicked
}

/// The key to the status markers of computed points, drawn with the markers themselves: a
/// filled circle (ok), a triangle (warning), a cross in a ring (not converged).
pub fn status_key(ui: &mut Ui) {
    let (rect, resp) = ui.allocate_exact_size(vec2(ui.available_width(), 18.0), Sense::hover());
    let p = ui.painter_at(rect);
    let c = ui.visuals().weak_text_color();
    let font = egui::FontId::proportional(11.0);
    let y = rect.center().y;
    let mut x = rect.min.x + 6.0;
    p.circle_filled(pos2(x, y), 3.5, c);
    x += 7.0;
    x += p
        .text(pos2(x, y), egui::Align2::LEFT_CENTER, "ok", font.clone(), c)
        .width()
        + 10.0;
    let t = [
        pos2(x, y - 4.5),
        pos2(x - 4.5, y + 3.5),
        pos2(x + 4.5, y + 3.5),
    ];
    p.add(egui::Shape::convex_polygon(t.to_vec(), c, Stroke::NONE));
    x += 8.0;
    x += p
        .text(
            pos2(x, y),
            egui::Align2::LEFT_CENTER,
            "warning",
            font.clone(),
            c,
        )
        .width()
        + 12.0;
    p.circle_stroke(pos2(x, y), 5.5, Stroke::new(1.2, c));
    p.line_segment(
        [pos2(x - 3.5, y - 3.5), pos2(x + 3.5, y + 3.5)],
        Stroke::new(1.2, c),
    );
    p.line_segment(
        [pos2(x - 3.5, y + 3.5), pos2(x + 3.5, y - 3.5)],
        Stroke::new(1.2, c),
    );
    x += 9.0;
    p.text(
        pos2(x, y),
        egui::Align2::LEFT_CENTER,
        "not converged",
        font,
        c,
    );
    resp.on_hover_text(
        "The marker of each computed point is its status; hover a point for its error budget",
    );
}

/// A length with a readable unit: `5 µm`, `62.5 µm`, `1 mm`, `0.25 m`.
pub fn fmt_len(m: f64) -> String {
    if !m.is_finite() {
        return format!("{m} m");
    }
    let a = m.abs();
    let (v, u) = if a == 0.0 {
        (0.0, "m")
    } else if a < 1e-6 {
        (m * 1e9, "nm")
    } else if a < 1e-3 {
        (m * 1e6, "µm")
    } else if a < 1.0 {
        (m * 1e3, "mm")
    } else {
        (m, "m")
    };
    format!("{} {u}", short(v))
}

/// A pressure with a readable unit: `200 kPa`, `1.5 MPa`.
pub fn fmt_pressure(pa: f64) -> String {
    let a = pa.abs();
    let (v, u) = if a >= 1e9 {
        (pa * 1e-9, "GPa")
    } else if a >= 1e6 {
        (pa * 1e-6, "MPa")
    } else if a >= 1e3 {
        (pa * 1e-3, "kPa")
    } else {
        (pa, "Pa")
    };
    format!("{} {u}", short(v))
}

/// Up to four significant digits, no trailing zeros (`5`, `62.5`, `0.2723`).
pub fn short(v: f64) -> String {
    let s = sig(v, 4);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        trim_exponent(&s)
    }
}

/// Make sure a plot of `points` has bounds of non-zero size: egui_plot refuses a degenerate box
/// (a single point, or a constant series), so widen each axis that has no extent.
pub fn non_degenerate<'a>(mut plot: Plot<'a>, points: &[[f64; 2]]) -> Plot<'a> {
    for axis in 0..2 {
        let (lo, hi) = points
            .iter()
            .map(|p| p[axis])
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo.is_finite() && hi - lo <= 1e-12 * lo.abs().max(1e-300) {
            let pad = if lo == 0.0 { 1e-3 } else { lo.abs() * 0.1 };
            plot = if axis == 0 {
                plot.include_x(lo - pad).include_x(hi + pad)
            } else {
                plot.include_y(lo - pad).include_y(hi + pad)
            };
        }
    }
    plot
}

/// Viridis-like perceptual colour map, `t` in [0, 1].
pub fn colormap(t: f64) -> Color32 {
    // Five control points of viridis, linearly interpolated.
    const C: [[f32; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } as f32
        * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f32;
    let c = |k: usize| C[i][k] + (C[i + 1][k] - C[i][k]) * f;
    Color32::from_rgb(c(0) as u8, c(1) as u8, c(2) as u8)
}

/// A headline with a tooltip.
pub fn heading(ui: &mut Ui, text: &str) {
    ui.add_space(4.0);
    ui.label(RichText::new(text).strong());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_parsing_and_range() {
        let mut f = NumField::new("Pressure p0", "kPa", 1e3, (1.0, 1e8), 2e5);
        assert_eq!(f.text, "200");
        assert_eq!(f.value(), Some(2e5));
        f.text = "abc".into();
        f.validate();
        assert!(f.value().is_none());
        assert!(f.error().unwrap().contains("kPa"));
        f.text = "-5".into();
        f.validate();
        assert!(f.error().unwrap().contains("between"));
        f.text = " 1,5e2 ".into();
        f.validate();
        assert_eq!(f.value(), Some(1.5e5));
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(15.956583, 4), "15.96");
        assert_eq!(sig(0.272328, 4), "0.2723");
        assert_eq!(sig(40127.635, 4), "40128");
        assert_eq!(sig(401276.35, 4), "4.013e5");
        assert_eq!(sig(2.0, 3), "2.00");
    }

    #[test]
    fn format_round_trips() {
        for v in [1e-9, 3.5e-6, 0.25, 1.0, 42.0, 123456.0, -2e7] {
            let s = format_number(v);
            let back: f64 = s.parse().unwrap();
            assert!((back - v).abs() <= 1e-6 * v.abs(), "{v} -> {s}");
        }
    }
}
