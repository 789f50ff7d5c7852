//! The shipped sample profiles are what the generator makes from the documented parameters.

use std::path::Path;

use rfx::surface::generate::sample_surfaces;
use rfx::surface::{LoadOptions, load_profile_with_report, psd, self_affine, surface_stats};

#[test]
fn sample_surfaces_match_their_generator() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_surfaces");
    for (name, params) in sample_surfaces() {
        let path = dir.join(name);
        let meta = std::fs::metadata(&path).unwrap();
        assert!(meta.len() < 1_000_000, "{name} is {} bytes", meta.len());
        let (p, rep) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
        assert!(!rep.resampled && p.dropouts == 0);
        assert!(
            rep.periodic,
            "{name}: the samples are periodic and used as they are"
        );
        assert_eq!(p.points(), params.points);
        assert!((p.dx - params.length / params.points as f64).abs() < 1e-6 * p.dx);
        let g = self_affine(&params).unwrap();
        // The loader uses a periodic file as it is; the file holds 7 significant digits.
        let scale = g.z.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let worst =
            p.z.iter()
                .zip(&g.z)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        assert!(worst < 1e-6 * scale, "{name}: worst deviation {worst}");
        let s = surface_stats(&p);
        assert!(
            (s.rq / params.rms_height - 1.0).abs() < 1e-6,
            "{name}: rq {}",
            s.rq
        );
        // The self-affine range has the documented Hurst exponent.
        let f = psd(&p)
            .power_law_fit(
                2.0 * std::f64::consts::PI / params.rolloff,
                2.0 * std::f64::consts::PI / params.short_cutoff,
            )
            .unwrap();
        assert!(
            (f.hurst() - params.hurst).abs() < 0.02,
            "{name}: H {}",
            f.hurst()
        );
    }
}
