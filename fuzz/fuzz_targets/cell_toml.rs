//! The cell as TOML: parse, then validate; bad input is an error, never a panic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(cell) = planner::cell::Cell::from_toml_str(text) {
            let _ = cell.validate();
        }
    }
});
