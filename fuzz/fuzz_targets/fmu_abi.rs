//! Fuzz target `fmu_abi`: see `fuzz_harness::abi::fmu_abi`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_harness::abi::fmu_abi(data));
