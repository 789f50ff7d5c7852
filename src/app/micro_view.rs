//! The micro block: the deformed mesh coloured by dissipation density with a colour bar, the
//! road under it, and the contact pressure p(x) on the same x axis beneath.
//!
//! Drawn with one painter so that the block, the road and p(x) share their x mapping exactly.

use eframe::egui;
use egui::epaint::{Mesh, Vertex};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, Ui, Vec2, pos2};

use super::widgets::{colormap, format_number, sig};

/// What the view draws, in metres (the solver's reference frame: x along the road, y up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MicroView {
    /// Window length L (m): x runs over [0, L].
    pub length: f64,
    /// Deformed node positions (m).
    pub nodes: Vec<[f64; 2]>,
    /// Elements as four node indices, counter-clockwise.
    pub quads: Vec<[usize; 4]>,
    /// Dissipation density per element (W/m^3) at the instant drawn (the road and the contact
    /// pressure of the same state), same order as `quads`.
    pub dissipation: Vec<f64>,
    /// The road under the block at the time of the fields: (x, z) in m.
    pub road: Vec<[f64; 2]>,
    /// Contact pressure along the interface: (x m, p Pa).
    pub pressure: Vec<(f64, f64)>,
}

impl MicroView {
    /// Lowest height of the nodes and the road (m).
    fn lowest(&self) -> f64 {
        let lo = self
            .nodes
            .iter()
            .chain(&self.road)
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        if lo.is_finite() { lo } else { 0.0 }
    }

    /// Draw into a rect `height` points high: block and road above, p(x) strip beneath. The
    /// block is drawn to true scale (equal x and y scales), from just below the road up as far as
    /// the rect allows: the boundary layer where the dissipation happens.
    pub fn ui(&self, ui: &mut Ui, height: f32) {
        let width = ui.available_width();
        let (rect, _) = ui.allocate_exact_size(Vec2::new(width, height), Sense::hover());
        let painter = ui.painter_at(rect);
        let bar_w = 70.0;
        let p_h = (height * 0.28).max(50.0);
        let plot = Rect::from_min_max(
            rect.min + Vec2::new(45.0, 4.0),
            pos2(rect.max.x - bar_w, rect.max.y - p_h - 18.0),
        );
        let p_rect = Rect::from_min_max(
            pos2(plot.min.x, plot.max.y + 16.0),
            pos2(plot.max.x, rect.max.y - 14.0),
        );
        painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
        let (x0, x1) = (0.0, self.length.max(1e-30));
        let sx = plot.width() as f64 / (x1 - x0);
        let sy = sx;
        let y_lo = self.lowest() - 0.02 * plot.height() as f64 / sy;
        let y_top = y_lo + plot.height() as f64 / sy;
        let to_screen = |p: [f64; 2]| -> Pos2 {
            pos2(
                plot.min.x + ((p[0] - x0) * sx) as f32,
                plot.max.y - ((p[1] - y_lo) * sy) as f32,
            )
        };
        let dmax = self
            .dissipation
            .iter()
            .cloned()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
        let mut mesh = Mesh::default();
        for (e, q) in self.quads.iter().enumerate() {
            let d = self.dissipation.get(e).copied().unwrap_or(0.0);
            let c = colormap(if dmax > 0.0 { d / dmax } else { 0.0 });
            let base = mesh.vertices.len() as u32;
            let mut inside = false;
            for &n in q {
                let p = self.nodes.get(n).copied().unwrap_or([0.0, 0.0]);
                inside |= p[1] <= y_top;
                mesh.vertices.push(Vertex {
                    pos: to_screen(p),
                    uv: egui::epaint::WHITE_UV,
                    color: c,
                });
            }
            if inside {
                mesh.add_triangle(base, base + 1, base + 2);
                mesh.add_triangle(base, base + 2, base + 3);
            } else {
                mesh.vertices.truncate(base as usize);
            }
        }
        let clip = ui.painter_at(plot);
        clip.add(Shape::mesh(mesh));
        // Element edges, thin, when they are big enough to see.
        if self.quads.len() < 6000 {
            let stroke = Stroke::new(0.5, Color32::from_black_alpha(70));
            for q in &self.quads {
                let pts: Vec<Pos2> = q
                    .iter()
                    .map(|&n| to_screen(self.nodes.get(n).copied().unwrap_or([0.0, 0.0])))
                    .collect();
                if pts.iter().all(|p| p.y >= plot.min.y) {
                    clip.add(Shape::closed_line(pts, stroke));
                }
            }
        }
        // The road, filled below.
        if self.road.len() > 1 {
            let line: Vec<Pos2> = self.road.iter().map(|p| to_screen(*p)).collect();
            clip.add(Shape::line(
                line,
                Stroke::new(2.0, Color32::from_rgb(200, 120, 60)),
            ));
        }
        // Axes labels.
        let text = ui.visuals().text_color();
        let font = FontId::proportional(11.0);
        painter.text(
            pos2(plot.min.x, plot.max.y + 2.0),
            Align2::LEFT_TOP,
            "0",
            font.clone(),
            text,
        );
        painter.text(
            pos2(plot.max.x, plot.max.y + 2.0),
            Align2::RIGHT_TOP,
            format!("x = {} mm", format_number(self.length * 1e3)),
            font.clone(),
            text,
        );
        painter.text(
            pos2(rect.min.x + 2.0, plot.min.y),
            Align2::LEFT_TOP,
            format!("{} µm\n(true scale)", sig((y_top - y_lo) * 1e6, 3)),
            font.clone(),
            text,
        );
        // Colour bar.
        let bar = Rect::from_min_max(
            pos2(plot.max.x + 10.0, plot.min.y),
            pos2(plot.max.x + 24.0, plot.max.y),
        );
        let steps = 32;
        for i in 0..steps {
            let t0 = i as f32 / steps as f32;
            let t1 = (i + 1) as f32 / steps as f32;
            let r = Rect::from_min_max(
                pos2(bar.min.x, bar.max.y - bar.height() * t1),
                pos2(bar.max.x, bar.max.y - bar.height() * t0),
            );
            painter.rect_filled(r, 0.0, colormap(((t0 + t1) / 2.0) as f64));
        }
        painter.text(
            pos2(bar.max.x + 3.0, bar.min.y),
            Align2::LEFT_TOP,
            sig(dmax, 3),
            font.clone(),
            text,
        );
        painter.text(
            pos2(bar.max.x + 3.0, bar.max.y),
            Align2::LEFT_BOTTOM,
            "0",
            font.clone(),
            text,
        );
        painter.text(
            pos2(bar.max.x + 3.0, bar.center().y),
            Align2::LEFT_CENTER,
            "W/m³",
            font.clone(),
            text,
        );
        // Pressure strip, same x mapping.
        painter.rect_stroke(
            p_rect,
            0.0,
            Stroke::new(0.5, Color32::GRAY),
            egui::StrokeKind::Inside,
        );
        let pmax = self
            .pressure
            .iter()
            .map(|p| p.1)
            .filter(|p| p.is_finite())
            .fold(0.0, f64::max);
        if pmax > 0.0 && self.pressure.len() > 1 {
            let pts: Vec<Pos2> = self
                .pressure
                .iter()
                .map(|(x, p)| {
                    pos2(
                        p_rect.min.x + ((x - x0) * sx) as f32,
                        p_rect.max.y - (p / pmax) as f32 * p_rect.height(),
                    )
                })
                .collect();
            painter.add(Shape::line(pts, Stroke::new(1.5, Color32::LIGHT_BLUE)));
        }
        painter.text(
            pos2(rect.min.x + 2.0, p_rect.min.y),
            Align2::LEFT_TOP,
            format!("p max\n{} MPa", sig(pmax * 1e-6, 3)),
            font.clone(),
            text,
        );
        painter.text(
            pos2(p_rect.center().x, p_rect.max.y + 1.0),
            Align2::CENTER_TOP,
            "contact pressure p(x)",
            font,
            text,
        );
    }
}

impl MicroView {
    /// The view of a finished micro run: its deformed mesh, dissipation and road at the end of the
    /// run, and the contact pressure.
    pub fn from_result(r: &crate::solver::MicroResult) -> MicroView {
        let m = &r.mesh;
        let (lo, hi) = m
            .reference
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[0]), b.max(p[0]))
            });
        MicroView {
            length: if hi > lo { hi - lo } else { 0.0 },
            nodes: m.nodes.clone(),
            quads: m.quads.clone(),
            // the instant the road and p(x) show (the period mean is nearly uniform along
            // each element row: every element sees the whole road pass); older results
            // without it fall back to the mean
            dissipation: if m.dissipation_now.len() == m.quads.len() {
                m.dissipation_now.clone()
            } else {
                m.dissipation.clone()
            },
            road: m.road.clone(),
            pressure: r.pressure.clone(),
        }
    }
}
