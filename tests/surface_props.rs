//! Property tests: the loader never panics, whatever it is fed.

use proptest::prelude::*;
use rfx::surface::{LoadOptions, read_profile, surface_stats};

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3f64..1e3).prop_map(|v| format!("{v}")),
        (0u32..1000).prop_map(|v| v.to_string()),
        Just("NaN".to_string()),
        Just("".to_string()),
        Just("inf".to_string()),
        Just("x".to_string()),
        Just("mm".to_string()),
        Just("*****DATA*****".to_string()),
        Just("Depth (mm)".to_string()),
        "[a-z0-9.,;\\- ]{0,6}",
    ]
}

fn sep() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just(","), Just("\t"), Just(";"), Just(" "), Just("  ")]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = read_profile(&bytes[..], "fuzz.bin", &LoadOptions::default());
    }

    #[test]
    fn random_tables_never_panic(
        rows in proptest::collection::vec(
            (proptest::collection::vec(token(), 1..4), sep()), 0..40),
        detrend in proptest::option::of(any::<bool>()),
        invert in any::<bool>(),
    ) {
        let text: String = rows
            .iter()
            .map(|(t, s)| t.join(s) + "\n")
            .collect();
        let opts = LoadOptions { detrend, invert, ..LoadOptions::default() };
        match read_profile(text.as_bytes(), "fuzz.csv", &opts) {
            Ok((p, _)) => {
                prop_assert!(p.points() >= 4);
                prop_assert!(p.dx > 0.0 && p.dx.is_finite());
                prop_assert!(p.z.iter().all(|v| v.is_finite()));
                let s = surface_stats(&p);
                prop_assert!(s.rq.is_finite());
            }
            Err(e) => prop_assert!(e.to_string().contains("fuzz.csv")),
        }
    }

    #[test]
    fn valid_profiles_with_random_gaps_load(
        zs in proptest::collection::vec(prop_oneof![
            4 => (-1.0f64..1.0).prop_map(Some),
            1 => Just(None)], 4..200),
    ) {
        let mut text = String::from("x,z\n");
        for (i, z) in zs.iter().enumerate() {
            text += &format!("{},{}\n", i as f64 * 1e-3, z.map_or("NaN".into(), |v| v.to_string()));
        }
        let opts = LoadOptions { max_gap: Some(1.0), max_missing_fraction: 1.0, ..LoadOptions::default() };
        let valid = zs.iter().filter(|z| z.is_some()).count();
        match read_profile(text.as_bytes(), "gaps.csv", &opts) {
            Ok((p, _)) => {
                prop_assert!(p.z.iter().all(|v| v.is_finite()));
                prop_assert!(p.dropouts <= zs.len() - valid);
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("gaps.csv") && msg.contains("line"), "{}", msg);
            }
        }
    }
}
