//! The whole band's micro view, driven through the real explorer on a small two-scale
//! small-strain scene whose whole band is solved beside the chain: the "whole band" entry of
//! the block's scale selector draws the whole band's solution, labelled as one steady solve;
//! the span selector then draws it over the length of the finer scale's window, decimated
//! afresh over the element columns of that span only, centred on the highest contact pressure,
//! and the exports hold the span.
#![cfg(feature = "gui")]

mod gui_common;

use std::path::PathBuf;

use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use gui_common::{app, harness, run_to_end};
use rfx::app::RfxApp;
use rfx::app::micro_view::MAX_COLUMNS;
use rfx::scene::SceneFile;

/// Own parameters: a 16 mm self-affine line (2048 samples, H = 0.8, roll-off 4 mm), one 0.5 mm
/// cut-off (the finer scale's window 2 mm), down to 0.1 mm, one velocity (about 2.5 s).
fn two_scale_scene() -> SceneFile {
    let text = r#"
[surface]
kind = "self_affine"
hurst = 0.8
rms = 2.0e-5
length = 1.6e-2
points = 2048
roll_off = 4.0e-3
seed = 3

[scales]
cutoffs = [5.0e-4]
shortest_wavelength = 1.0e-4

[material]
preset = "filled_sbr"

[conditions]
pressure = 4.0e4
velocities = [1.0e-2]
temperature = 20.0
wet = false

[numerics]
model = "small_strain"
tolerance = 0.05
"#;
    toml::from_str(text).expect("test scene parses")
}

type H = egui_kittest::Harness<'static, RfxApp>;

/// Open the combo box whose shown value starts with `current` and click its entry `entry`.
fn pick(h: &mut H, current: &str, entry: &str) {
    h.get_by(|n| n.role() == Role::ComboBox && n.value().is_some_and(|v| v.starts_with(current)))
        .click();
    h.run_steps(2);
    h.get_by_label_contains(entry).click();
    h.run_steps(3);
}

#[test]
fn the_whole_band_is_drawn_over_the_window_and_over_the_finer_scales_window() {
    let mut a = app();
    a.set_doc(two_scale_scene(), PathBuf::from("whole_band.toml"));
    let mut h = harness(a);
    h.run_steps(1);
    run_to_end(&mut h);
    h.run_steps(1);
    let (window, fine_window, nx) = {
        let r = &h.state().results;
        assert_eq!(r.points.len(), 1, "{:?}", h.state().status);
        let p = &r.points[0];
        assert!(p.diagnostics.whole_band.is_some(), "whole band solved");
        let w = r
            .whole_band
            .get(&0)
            .expect("the whole band's fields reached the explorer");
        // the chain's views are as before: the finest scale shown first
        let v = r.shown_view().expect("a block view");
        assert!(!v.meta.whole_band);
        assert_eq!(v.meta.scale, 1);
        (
            p.scales[0].window_length,
            p.scales[1].window_length,
            w.full.get().result.mesh.nx,
        )
    };
    assert_eq!(window, 16e-3);
    assert_eq!(fine_window, 2e-3);
    // the whole band in the scale selector
    pick(&mut h, "scale 1:", "whole band (16 mm … 100 µm, one solve)");
    {
        let r = &h.state().results;
        assert!(r.whole_band_shown());
        let v = r.shown_view().expect("the whole band's view");
        assert!(v.meta.whole_band);
        assert!(!v.is_span());
        let (a, b) = v.x_range();
        assert!((b - a - window).abs() < 1e-12, "{a} .. {b}");
        assert_eq!(v.caption.as_deref(), Some("whole band, one steady solve"));
        // every element column drawn, or MAX_COLUMNS of them
        let (elements, _, pressure) = v.drawn_counts();
        let ny = v.result.mesh.ny;
        let cols = nx.min(MAX_COLUMNS);
        assert_eq!(elements, cols * ny.min(300));
        assert_eq!(v.group(), nx.div_ceil(cols));
        assert!(pressure > 0);
    }
    h.get_by_label_contains(
        "Block of the whole band, one steady solve, at v = 0.01 m/s over the whole 16 mm window",
    );
    // the span of the finer scale's window, centred on the highest pressure
    pick(&mut h, "whole window (16 mm)", "scale 1's window (2 mm)");
    let (x0, x1) = {
        let r = &h.state().results;
        assert_eq!(r.whole_band_span, Some(1));
        let v = r.shown_view().expect("the span view");
        assert!(v.meta.whole_band && v.is_span());
        let (x0, x1) = v.x_range();
        let dx = window / nx as f64;
        assert!(
            (x1 - x0 - fine_window).abs() <= dx * (1.0 + 1e-9),
            "span {x0} .. {x1}, element {dx}"
        );
        // the drawn columns are the span's element columns only
        let (i0, i1) = v.column_range().expect("structured block");
        assert_eq!(i1 - i0, ((x1 - x0) / dx).round() as usize);
        assert!((v.result.mesh.reference[i0][0] - x0).abs() < 1e-15);
        let (elements, _, _) = v.drawn_counts();
        let cols = (i1 - i0).min(MAX_COLUMNS);
        assert_eq!(elements, cols * v.result.mesh.ny.min(300));
        let (lo, hi) = v.drawn_x_extent();
        let slack = 0.1 * (x1 - x0);
        assert!(lo >= x0 - slack && hi <= x1 + slack, "drawn {lo} .. {hi}");
        // on the highest contact pressure (unless the window's end is nearer than half a span)
        let w = r.whole_band.get(&0).unwrap();
        let peak = w.peak_x();
        let centre = peak.clamp(0.5 * fine_window, window - 0.5 * fine_window);
        assert!(
            (0.5 * (x0 + x1) - centre).abs() <= dx,
            "centre {} peak {peak}",
            0.5 * (x0 + x1)
        );
        // the span's exports hold the span and say it is the whole band
        let tables = h.state().tables();
        let p = tables.iter().find(|t| t.name == "pressure").unwrap();
        let csv = p.to_csv();
        let rows: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert!(!rows.is_empty());
        assert!(rows.iter().all(|r| r[1] == "whole band"), "{csv:.400}");
        assert!(rows.iter().all(|r| {
            let x: f64 = r[3].parse().unwrap();
            x >= x0 && x <= x1
        }));
        (x0, x1)
    };
    h.get_by_label_contains(
        "Block of the whole band, one steady solve, at v = 0.01 m/s over 2 mm at x =",
    );
    // one span on: the next 2 mm (or the window's end)
    h.get_by_label("next span").click();
    h.run_steps(3);
    {
        let v = h.state().results.shown_view().unwrap();
        let (y0, y1) = v.x_range();
        let dx = window / nx as f64;
        let expect = (x1).min(window - fine_window);
        assert!((y0 - expect).abs() <= dx, "{y0} after {x0} .. {x1}");
        assert!((y1 - y0 - fine_window).abs() <= dx * (1.0 + 1e-9));
    }
    // back to the highest pressure, then to a scale of the chain
    h.get_by_label("at max p").click();
    h.run_steps(3);
    assert!((h.state().results.shown_view().unwrap().x_range().0 - x0).abs() < 1e-15);
    pick(&mut h, "whole band", "scale 2:");
    let v = h.state().results.shown_view().unwrap();
    assert!(!v.meta.whole_band);
    assert_eq!(v.meta.scale, 2);
}
