//! Any text loads as a model file or gives an error naming the file, never panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = model::ModelProblem::parse(text, "fuzz.toml", "fuzz") {
            assert!(e.to_string().starts_with("fuzz.toml: "));
        }
    }
});
