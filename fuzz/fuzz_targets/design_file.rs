//! Fuzz target for design files (TOML) and the studio's request bodies (JSON):
//! `cargo +nightly fuzz run design_file` (from `fuzz/`). Parsing and validation must never panic; a parsed
//! document small enough is also turned into its design file.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(s) = std::str::from_utf8(data) {
        let _ = toml::from_str::<seigyo_report::design::File>(s);
        if let Ok(doc) = serde_json::from_str::<seigyo_studio::model::Doc>(s) {
            let _ = seigyo_studio::model::validate(&doc);
            let _ = seigyo_studio::compute::to_file(&doc, false);
        }
    }
});
