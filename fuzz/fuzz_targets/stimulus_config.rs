//! Fuzz target `stimulus_config`: see `fuzz_harness::stimulus_config`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::stimulus_config(data));
