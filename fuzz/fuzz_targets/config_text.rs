//! The text of a launch config (and `--set` overrides) through the launcher's parser and
//! checks, then each process's reading of the file the launcher writes for it.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = zulu_fuzz::config_text(data);
});
