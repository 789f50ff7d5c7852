//! Profile reader (`rfx::surface::read_profile`) on arbitrary bytes: loading, cleaning and, when
//! that succeeds, the statistics and scale split that `rfx surface` computes. Any panic, hang or
//! huge allocation is a bug; errors are fine but must have a message.
#![no_main]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;
use rfx::surface::{LoadOptions, PlateMode, read_profile, surface_report};

fuzz_target!(|data: &[u8]| {
    // The defaults (what `rfx surface FILE` uses) and a setting that exercises the other
    // cleaning paths: plate cut on any file, spike filter, no detrend, inverted sign.
    let stress = LoadOptions {
        plates: PlateMode::Cut,
        spike_slope: Some(1.0),
        detrend: Some(false),
        periodic: rfx::surface::Periodic::No,
        invert: true,
        max_gap: Some(1e-3),
        ..LoadOptions::default()
    };
    for opts in [LoadOptions::default(), stress] {
        match read_profile(Cursor::new(data), "fuzz.csv", &opts) {
            Ok((profile, _report)) => {
                let half = profile.len() / 2.0;
                let _ = surface_report(&profile, &[], None);
                let _ = surface_report(&profile, &[half], None);
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
