//! Fuzz target `fmu_state`: see `fuzz_harness::abi::fmu_state`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::abi::fmu_state(data));
