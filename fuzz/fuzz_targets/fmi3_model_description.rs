//! Fuzz target `fmi3_model_description`: see `fuzz_harness::fmi3_model_description`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::fmi3_model_description(data));
