//! Any text compiles or gives an error, and a compiled program evaluates, never panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let inputs = ["x".to_string(), "y".to_string(), "k".to_string()];
        if let Ok(program) = model::compile(&[text], &inputs) {
            let mut out = [0.0];
            program.eval(&[0.5, -1.5], &[2.0], &mut out);
        }
    }
});
