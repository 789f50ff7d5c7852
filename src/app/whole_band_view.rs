//! The whole band's micro view: the whole band of a multi-scale small-strain scene solved in one
//! steady solve on the coarsest window (`multiscale::PointResult::whole_band_fields`), drawn as
//! the chain's scales are (deformed block coloured by dissipation, road, `p(x)`), over the whole
//! window or over a span as long as a finer scale's window, so that the whole band's contact
//! pressure and dissipation can be set beside that scale's own block.
//!
//! The choice made: a span is a new [`MicroView`] decimated afresh over the element columns in
//! it ([`MicroView::new_span`]), built only when the span (its length or place) changes, never
//! per frame. It is placed centred on the whole band's highest contact pressure (where the
//! finer scale's representative pressure is exceeded most) unless the user moves it with the
//! slider or steps it by one span; it is kept inside the window (not wrapped round the period).
//!
//! The steady solver keeps the block of a wide face as the low-pass of its solution on at most
//! `solver::steady_fields::DRAW_COLUMNS` columns, while `p(x)` is kept at every surface node:
//! the view says so when the block has fewer columns than the face has nodes.

use std::sync::Arc;

use eframe::egui;
use egui::Ui;

use super::micro_view::{LazyView, MicroMeta, MicroView};
use super::widgets::fmt_len;
use crate::solver::MicroResult;

/// A finer scale's window, offered as a span of the whole band's view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanChoice {
    /// Scale number (1 = finest).
    pub scale: usize,
    /// Its FE window length (m).
    pub length: f64,
}

/// The whole band of one velocity point: the view of the whole window and, once asked for,
/// the view of a span.
pub struct WholeBandView {
    /// The whole window's view, drawn when first shown.
    pub full: LazyView,
    /// The span drawn: (its choice, its start x (m), its view).
    span: Option<(SpanChoice, f64, MicroView)>,
    /// Centre of the span (m) the user moved it to; `None`: on the highest contact pressure.
    pub centre: Option<f64>,
    /// The band's longest and shortest wavelengths (m), for the labels.
    pub band: (f64, f64),
}

impl WholeBandView {
    /// The whole band's result of a point at `velocity` and nominal pressure `pressure` (the
    /// window of scale `scale`, the coarsest), its band `longest .. shortest` (m).
    pub fn new(
        result: Arc<MicroResult>,
        velocity: f64,
        scale: usize,
        pressure: f64,
        band: (f64, f64),
    ) -> WholeBandView {
        let meta = MicroMeta {
            velocity,
            scale,
            pressure,
            whole_band: true,
        };
        let full = LazyView::new(result, meta).with_caption("whole band, one steady solve");
        WholeBandView {
            full,
            span: None,
            centre: None,
            band,
        }
    }

    /// "whole band (8 mm … 100 µm, one solve)".
    pub fn entry_label(&self) -> String {
        format!(
            "whole band ({} … {}, one solve)",
            fmt_len(self.band.0),
            fmt_len(self.band.1)
        )
    }

    /// x of the highest contact pressure of the whole band (m); the window's middle without
    /// contact.
    pub fn peak_x(&self) -> f64 {
        let p = &self.full.result().pressure;
        match p
            .iter()
            .filter(|q| q.1.is_finite())
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            Some(q) if q.1 > 0.0 => q.0,
            _ => {
                let (a, b) = self.full.get().x_range();
                0.5 * (a + b)
            }
        }
    }

    /// Start x (m) of a span of `length` centred on [`WholeBandView::centre`] (else the
    /// highest pressure), inside the window.
    pub fn span_start(&self, length: f64) -> f64 {
        let (a, b) = self.full.get().x_range();
        let c = self.centre.unwrap_or_else(|| self.peak_x());
        (c - 0.5 * length).clamp(a, (b - length).max(a))
    }

    /// The view to draw: the whole window (`None`) or the span `choice`, rebuilt only when
    /// its length or place changed.
    pub fn view(&mut self, choice: Option<SpanChoice>) -> &mut MicroView {
        let Some(choice) = choice else {
            return self.full.get_mut();
        };
        let start = self.span_start(choice.length);
        let fresh = self
            .span
            .as_ref()
            .is_some_and(|(c, s, _)| *c == choice && *s == start);
        if !fresh {
            let mut v = MicroView::new_span(
                self.full.get().result.clone(),
                self.full.meta(),
                start,
                choice.length,
            );
            let (x0, x1) = v.x_range();
            v.caption = Some(format!(
                "whole band, one steady solve, over {} at x = {} … {}",
                fmt_len(x1 - x0),
                fmt_len(x0),
                fmt_len(x1)
            ));
            self.span = Some((choice, start, v));
        }
        &mut self.span.as_mut().expect("just built").2
    }

    /// The view drawn last for `choice` (the whole window while no span was built).
    pub fn shown(&self, choice: Option<SpanChoice>) -> &MicroView {
        match (&self.span, choice) {
            (Some((c, _, v)), Some(ch)) if *c == ch => v,
            _ => self.full.get(),
        }
    }

    /// The span's place controls: a slider of its centre over the window (mm), one span back
    /// and on, and back to the highest pressure.
    pub fn place_ui(&mut self, ui: &mut Ui, length: f64) {
        let (a, b) = self.full.get().x_range();
        if b - a <= length * (1.0 + 1e-9) {
            return;
        }
        let half = 0.5 * length;
        let start = self.span_start(length);
        let mut centre_mm = (start + half) * 1e3;
        let (lo, hi) = ((a + half) * 1e3, (b - half) * 1e3);
        let r = ui
            .add(
                egui::Slider::new(&mut centre_mm, lo..=hi)
                    .text("span centre x (mm)")
                    .max_decimals(3),
            )
            .on_hover_text("where the span sits in the whole band's window");
        if r.changed() {
            self.centre = Some(centre_mm * 1e-3);
        }
        if ui
            .add_enabled(start > a, egui::Button::new("previous span"))
            .on_hover_text("the span before this one")
            .clicked()
        {
            self.centre = Some((start - half).max(a + half));
        }
        if ui
            .add_enabled(start + length < b, egui::Button::new("next span"))
            .on_hover_text("the span after this one")
            .clicked()
        {
            self.centre = Some((start + length + half).min(b - half));
        }
        if ui
            .add_enabled(self.centre.is_some(), egui::Button::new("at max p"))
            .on_hover_text("centre the span on the whole band's highest contact pressure")
            .clicked()
        {
            self.centre = None;
        }
    }

    /// What the drawn block is made of, when the solver kept it coarser than the face: "block:
    /// the solver's low-pass on 4096 columns of its 32 000 surface nodes (4.9 µm each); p(x)
    /// at every node".
    pub fn resolution_note(&self) -> Option<String> {
        let full = self.full.get();
        let r = &full.result;
        let (nx, nodes) = (r.mesh.nx, r.pressure.len());
        if nx == 0 || nodes <= nx {
            return None;
        }
        let (a, b) = full.x_range();
        Some(format!(
            "block: the steady solver's low-pass on {nx} columns of its {nodes} surface nodes \
             ({} each); p(x) at every node",
            fmt_len((b - a) / nx as f64)
        ))
    }
}
