#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| forcegen_fuzz::savgol_resample(data));
