//! The bytes of a message in iceoryx2 shared memory: `data[0]` picks the type, the rest are
//! its bytes; through the subscriber's check and the receiver's value check.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = zulu_fuzz::shared_memory(data);
});
