//! Fuzz target `model_description`: see `fuzz_harness::model_description`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::model_description(data));
