//! Every lesson of the Teaching menu, run through the real UI, says what its plots show: each
//! claim of its text is checked against the results it plots.
#![cfg(feature = "gui")]

mod gui_common;

use std::time::Duration;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gui_common::{app, harness, step_until};
use rfx::app::RfxApp;
use rfx::app::results::RunSeries;
use rfx::app::teaching::{self, Lesson};

/// Run `lesson` from the menu to its end; the runs of the lesson in order.
fn run_lesson(lesson: Lesson) -> Harness<'static, RfxApp> {
    let mut h = harness(app());
    h.run_steps(1);
    h.get_by_label("Teaching scenes").click();
    h.run_steps(2);
    h.get_by_label(lesson.title()).click();
    h.run_steps(1);
    assert!(
        step_until(&mut h, Duration::from_secs(180), |a| !a.is_running()
            && a.queue.is_empty()),
        "the lesson did not finish"
    );
    h.run_steps(3);
    {
        let app = h.state();
        assert!(app.last_error().is_none(), "{:?}", app.last_error());
        assert_eq!(app.results.history.len(), lesson.scenes().len());
    }
    // the explanation stays on screen beside the plots
    h.get_by_label(&lesson.explanation());
    h.get_by_label(lesson.look_at());
    h
}

fn runs(h: &Harness<'_, RfxApp>) -> Vec<RunSeries> {
    h.state().results.history.clone()
}

/// No friction coefficient above 1.5: none of the lessons' texts explains one.
fn no_mu_above_one_and_a_half(runs: &[RunSeries]) {
    for r in runs {
        for p in &r.points {
            assert!(
                p.mu_total <= 1.5,
                "{}: mu_total {} at {} m/s",
                r.label,
                p.mu_total,
                p.velocity
            );
        }
    }
}

/// The velocity of the largest `mu_hys` of a run.
fn peak(r: &RunSeries) -> f64 {
    r.points
        .iter()
        .max_by(|a, b| a.mu_hys.total_cmp(&b.mu_hys))
        .map(|p| p.velocity)
        .unwrap()
}

#[test]
fn why_hysteresis_peaks_shows_the_peaks_it_names_on_the_exact_curve() {
    let h = run_lesson(Lesson::HysteresisPeak);
    let runs = runs(&h);
    no_mu_above_one_and_a_half(&runs);
    let text = Lesson::HysteresisPeak.explanation();
    for (r, t) in runs.iter().zip(teaching::PEAK_TEMPERATURES) {
        // the peak the text names is within a factor 3 of the plotted one
        let named = teaching::peak_velocity(t);
        let plotted = peak(r);
        assert!(
            (plotted / named).max(named / plotted) < 3.0,
            "{}: plotted peak at {plotted} m/s, the text names {named} m/s",
            r.label
        );
        // an interior peak: friction falls on both sides
        assert!(
            r.points.first().unwrap().mu_hys
                < 0.2 * r.points.iter().map(|p| p.mu_hys).fold(0.0, f64::max)
        );
        assert!(
            r.points.last().unwrap().mu_hys
                < 0.2 * r.points.iter().map(|p| p.mu_hys).fold(0.0, f64::max)
        );
        // the overlay is the exact full-contact curve, and the computed points lie on it
        assert_eq!(r.theory.len(), r.points.len());
        for (p, th) in r.points.iter().zip(&r.theory) {
            let exact = th.mu_exact.expect("full contact at every velocity");
            assert!(
                (p.mu_hys / exact - 1.0).abs() < 0.02,
                "{}: mu_hys {} against exact {exact} at {} m/s",
                r.label,
                p.mu_hys,
                p.velocity
            );
        }
    }
    let app = h.state();
    let labels: Vec<String> = app
        .results
        .friction_curves()
        .into_iter()
        .map(|c| c.label)
        .collect();
    for t in ["20 °C", "0 °C"] {
        assert!(
            labels.contains(&format!("{t}: exact μ_hys (full contact)")),
            "{labels:?}"
        );
    }
    assert!(text.contains("0.16 m/s"), "{text}");
}

#[test]
fn wet_vs_dry_shows_the_same_hysteresis_and_explains_its_adhesion() {
    let h = run_lesson(Lesson::WetDry);
    let runs = runs(&h);
    no_mu_above_one_and_a_half(&runs);
    let (dry, wet) = (&runs[0], &runs[1]);
    assert_eq!((dry.wet, wet.wet), (false, true));
    for (d, w) in dry.points.iter().zip(&wet.points) {
        assert!(
            (d.mu_hys / w.mu_hys - 1.0).abs() < 1e-9,
            "the hysteresis is the same: {} against {}",
            d.mu_hys,
            w.mu_hys
        );
        assert_eq!(w.mu_adh, 0.0);
        assert!(d.mu_adh > 0.0);
    }
    // "with 4 MPa, mu_adh would be 16 times larger, about 10"
    let scale = teaching::FILLED_SBR_TAU0 / teaching::LESSON_TAU0;
    let largest = scale * dry.points.iter().map(|p| p.mu_adh).fold(0.0, f64::max);
    assert!((5.0..20.0).contains(&largest), "{largest}");
    // "a quarter to two thirds of the surface in contact"
    for p in &dry.points {
        assert!(
            (0.2..0.7).contains(&p.contact_area_ratio),
            "{}",
            p.contact_area_ratio
        );
    }
    // both the hysteresis and the total are readable: the axis turns logarithmic
    let app = h.state();
    let curves = app.results.friction_curves();
    assert!(app.results.friction_log(&curves));
}

#[test]
fn three_compounds_label_every_curve_and_rank_as_the_text_says() {
    let h = run_lesson(Lesson::Compounds);
    let runs = runs(&h);
    no_mu_above_one_and_a_half(&runs);
    let by = |name: &str| runs.iter().find(|r| r.label == name).unwrap();
    let (soft, sbr, tg) = (by("soft_tread"), by("filled_sbr"), by("high_tg_tread"));
    let n = soft.points.len();
    for i in 0..n {
        // soft_tread lowest at every velocity
        assert!(soft.points[i].mu_hys < sbr.points[i].mu_hys);
        assert!(soft.points[i].mu_hys < tg.points[i].mu_hys);
    }
    // high_tg_tread grips best at low speed, peaks inside the sweep near 1 mm/s
    assert!(tg.points[0].mu_hys > sbr.points[0].mu_hys);
    let p = peak(tg);
    assert!(p > tg.points[0].velocity && p < tg.points[n - 1].velocity);
    assert!((p / 1e-3).max(1e-3 / p) < 3.0, "{p}");
    // its area falls from about a quarter to a few percent
    assert!(tg.points[0].contact_area_ratio > 0.15);
    assert!(tg.points[n - 1].contact_area_ratio < 0.08);
    // filled_sbr and soft_tread still rise at 0.1 m/s, where filled_sbr overtakes
    for r in [soft, sbr] {
        assert!(r.points.windows(2).all(|w| w[1].mu_hys > w[0].mu_hys));
    }
    assert!(sbr.points[n - 1].mu_hys > tg.points[n - 1].mu_hys);
    // every curve is labelled with its compound and quantity, one colour per compound
    let app = h.state();
    let curves = app.results.friction_curves();
    for c in &curves {
        assert!(
            ["soft_tread: ", "filled_sbr: ", "high_tg_tread: "]
                .iter()
                .any(|p| c.label.starts_with(p)),
            "{}",
            c.label
        );
        assert!(c.label.contains("μ_hys"), "{}", c.label);
    }
    let colour = |name: &str| {
        curves
            .iter()
            .find(|c| c.label == format!("{name}: μ_hys"))
            .unwrap()
            .color
    };
    let cs = [
        colour("soft_tread"),
        colour("filled_sbr"),
        colour("high_tg_tread"),
    ];
    assert!(cs[0] != cs[1] && cs[1] != cs[2] && cs[0] != cs[2]);
    // the theory curve of each compound is in the compound's colour, not a colour of its own
    for name in ["soft_tread", "filled_sbr", "high_tg_tread"] {
        let th = curves
            .iter()
            .find(|c| c.label == format!("{name}: Persson 1D μ_hys"))
            .unwrap();
        assert_eq!(th.color, colour(name));
    }
}

#[test]
fn the_cut_off_lesson_adds_hysteresis_and_shrinks_the_area_at_every_velocity() {
    let h = run_lesson(Lesson::Cutoff);
    let runs = runs(&h);
    no_mu_above_one_and_a_half(&runs);
    assert_eq!(runs.len(), 3);
    for k in 1..3 {
        for (finer, coarser) in runs[k].points.iter().zip(&runs[k - 1].points) {
            assert!(
                finer.mu_hys > coarser.mu_hys,
                "{} at {}",
                runs[k].label,
                finer.velocity
            );
            assert!(finer.contact_area_ratio < coarser.contact_area_ratio);
        }
    }
    // the lesson's figures are on screen beside its text
    let mut h = h;
    h.run_steps(1);
    h.get_by_label("λmin = 62.5 µm");
}
