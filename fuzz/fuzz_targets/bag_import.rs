#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| forcegen_fuzz::bag_import(data));
