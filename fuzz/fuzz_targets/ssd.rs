//! Fuzz target `ssd`: see `fuzz_harness::ssd`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::ssd(data));
