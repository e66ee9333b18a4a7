//! Fuzz target `input_table`: see `fuzz_harness::input_table`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::input_table(data));
