//! CAPTIF stationary laser profiler files from ../shared/surfaces (when missing: failed if `CI`
//! is set, skipped with a message otherwise).

mod common;

use rfx::surface::{
    FileFormat, LoadOptions, PlateMode, load_profile_with_report, psd, surface_stats,
};

const STATIONS: [&str; 3] = [
    "captif_station_0.dat",
    "captif_station_1.dat",
    "captif_station_10.dat",
];

#[test]
fn captif_files_load_with_default_options() {
    for name in STATIONS {
        let Some(path) = common::captif_station(name) else {
            return;
        };
        let (p, rep) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
        let cut = rep.plates.expect("plates are looked for in CAPTIF files");
        let (start, end) = (cut.start.unwrap(), cut.end.unwrap());
        let st = surface_stats(&p);
        println!(
            "{name}: {} points, dx = {:.4} um, texture {:.3} mm .. {:.3} mm, dropouts {}, \
             longest gap {:.3} mm, trimmed {}, Rq {:.4} mm, Ra {:.4} mm, Rz {:.3} mm, \
             rms slope {:.3}, rms curvature {:.1} 1/m",
            p.points(),
            p.dx * 1e6,
            start * 1e3,
            end * 1e3,
            p.dropouts,
            rep.longest_gap * 1e3,
            rep.trimmed_missing,
            st.rq * 1e3,
            st.ra * 1e3,
            st.rz * 1e3,
            st.rms_slope,
            st.rms_curvature
        );
        assert_eq!(rep.format, FileFormat::Captif);
        assert!(rep.depth_column, "CAPTIF gives depth");
        assert!(
            !rep.resampled,
            "the 37.5 um grid is uniform up to the 1 um rounding of x"
        );
        // Spacing 37.5 um (the file prints x rounded to 1 um).
        assert!((p.dx - 37.5e-6).abs() < 0.05e-6, "dx = {}", p.dx);
        // Plates: a ~40 mm plate at each end of a ~1.91 m scan.
        assert!((0.055..0.075).contains(&start), "start cut {start}");
        assert!((1.86..1.885).contains(&end), "end cut {end}");
        assert!(p.dropouts > 1000, "texture drop-outs are reported");
        assert!(
            (p.dropouts as f64) < 0.1 * p.points() as f64,
            "and are a minority"
        );
        // The kept samples lie between the cut points and fill the range.
        assert!(rep.x_range[0] >= start && rep.x_range[1] <= end);
        assert_eq!(
            p.points(),
            ((rep.x_range[1] - rep.x_range[0]) / p.dx).round() as usize + 1
        );
        // Physics sanity: a chip seal's texture Rq of a few mm, PSD Parseval.
        assert!((1.0e-3..4.0e-3).contains(&st.rq), "rq {}", st.rq);
        let s = psd(&p);
        assert!((s.rms_height() / st.rq - 1.0).abs() < 1e-12);
    }
}

#[test]
fn station_0_cut_points_match_captif_processing() {
    // CAPTIF's own processing (captif-slp, find_plates with a 2 mm buffer) cuts station 0 at
    // 62.32 mm and 1870.351 mm. Our detector is different (robust sigma level, runs), so agree
    // within 0.1 mm.
    let Some(path) = common::captif_station("captif_station_0.dat") else {
        return;
    };
    let (_, rep) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
    let cut = rep.plates.unwrap();
    println!("station 0 cut: {:?}", cut);
    assert!((cut.start.unwrap() - 62.32e-3).abs() < 0.1e-3);
    assert!((cut.end.unwrap() - 1870.351e-3).abs() < 0.1e-3);
}

#[test]
fn plates_inflate_rq_when_kept() {
    for name in STATIONS {
        let Some(path) = common::captif_station(name) else {
            return;
        };
        let (tex, _) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
        // Keeping the plates needs the 38 mm drop-out runs on them bridged and ~10 % missing.
        let keep = LoadOptions {
            plates: PlateMode::Keep,
            max_gap: Some(0.1),
            max_missing_fraction: 0.5,
            ..LoadOptions::default()
        };
        let (all, rep) = load_profile_with_report(&path, &keep).unwrap();
        assert!(rep.plates.is_none());
        let (rq_t, rq_a) = (surface_stats(&tex).rq, surface_stats(&all).rq);
        println!(
            "{name}: Rq texture {:.3} mm, with plates {:.3} mm",
            rq_t * 1e3,
            rq_a * 1e3
        );
        assert!(rq_t < 0.8 * rq_a, "texture {rq_t} vs with plates {rq_a}");
        // With default gap limits a plate-inclusive load is refused, naming the gap.
        let refuse = LoadOptions {
            plates: PlateMode::Keep,
            max_missing_fraction: 0.5,
            ..LoadOptions::default()
        };
        let err = load_profile_with_report(&path, &refuse)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(name) && err.contains("line") && err.contains("max_gap"),
            "{err}"
        );
    }
}

#[test]
fn captif_window_selects_a_stretch() {
    let Some(path) = common::captif_station("captif_station_1.dat") else {
        return;
    };
    let opts = LoadOptions {
        window: Some([0.5, 0.2]),
        ..LoadOptions::default()
    };
    let (p, rep) = load_profile_with_report(&path, &opts).unwrap();
    assert!(rep.x_range[0] >= 0.5 && rep.x_range[1] < 0.7);
    assert!((p.len() - 0.2).abs() < 2.0 * p.dx, "len {}", p.len());
}
