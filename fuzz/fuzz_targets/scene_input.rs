//! Arbitrary bytes as scene TOML and as `--set` overrides, through parsing and validation.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/support/fuzz_input.rs"]
mod fuzz_input;

fuzz_target!(|data: &[u8]| fuzz_input::check(data));
