//! Fuzz target `converter_config`: see `fuzz_harness::converter_config`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::converter_config(data));
