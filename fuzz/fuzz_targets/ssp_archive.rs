//! Fuzz target `ssp_archive`: see `fuzz_harness::ssp_archive`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::ssp_archive(data));
