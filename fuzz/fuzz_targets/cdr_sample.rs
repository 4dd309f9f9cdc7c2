//! A serialized ROS 2 sample (encapsulation header and CDR payload): `data[0]` picks the
//! type; through the ROS 2 subscriber's decoding and the receiver's value check.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = zulu_fuzz::cdr_sample(data);
});
