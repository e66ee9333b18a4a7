//! Fuzz target `plant_config`: see `fuzz_harness::plant_config`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::plant_config(data));
