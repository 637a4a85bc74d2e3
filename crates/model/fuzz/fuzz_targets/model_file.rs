//! Any text loads as a model file or gives an error naming the file, never panicking;
//! also with its size `n` set from outside (as `FILE.toml:n=N` does), the value taken from
//! the first byte, so indexed files (`u[1..n]`) are fuzzed at many sizes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    if let Ok(text) = std::str::from_utf8(rest) {
        if let Err(e) = model::ModelProblem::parse(text, "fuzz.toml", "fuzz") {
            assert!(e.to_string().starts_with("fuzz.toml: "));
        }
        let sizes = [("n".to_string(), i64::from(first as i8))];
        if let Err(e) = model::ModelProblem::parse_sized(text, "fuzz.toml", "fuzz", &sizes) {
            assert!(e.to_string().starts_with("fuzz.toml: "));
        }
    }
});
