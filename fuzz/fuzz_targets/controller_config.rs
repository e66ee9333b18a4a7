//! Fuzz target `controller_config`: see `fuzz_harness::controller_config`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::controller_config(data));
