//! The bus messages in shared memory: their layout is the one the iceoryx2 services were
//! created with before flags and padding became explicit (sizes and field offsets pinned
//! here), and [`WireCheck`] refuses exactly the bytes that are not a message, found here
//! without being told: a byte whose change leaves the message's serde value unchanged is
//! padding; a byte whose change turns a `bool` of the serde value into a number is a flag.

use std::mem::{align_of, offset_of, size_of};

use serde::{de::DeserializeOwned, Serialize};
use serde_json::Value;
use zerocopy::{FromBytes, Immutable, IntoBytes};
use zulu_msgs::{
    ActuatorCommand, FswTelemetry, GroundCommand, GroundCommandVerdict, Health, PlantTruth,
    SensorFrame, Time, WireCheck, WireFault,
};

#[test]
fn the_shared_memory_layout_is_the_one_of_the_bool_messages() {
    // (size, align) and offsets as they were with `bool` fields and implicit padding.
    assert_eq!(
        (size_of::<ActuatorCommand>(), align_of::<ActuatorCommand>()),
        (88, 8)
    );
    assert_eq!(offset_of!(ActuatorCommand, rcs_throttle), 64);
    assert_eq!(offset_of!(ActuatorCommand, ignite_stage1), 80);
    assert_eq!(offset_of!(ActuatorCommand, cutoff), 85);
    assert_eq!(offset_of!(ActuatorCommand, phase), 86);
    assert_eq!(offset_of!(ActuatorCommand, safe_mode), 87);

    assert_eq!(
        (size_of::<SensorFrame>(), align_of::<SensorFrame>()),
        (208, 8)
    );
    assert_eq!(offset_of!(SensorFrame, gimbal_yaw_rad), 176);
    assert_eq!(offset_of!(SensorFrame, engine_on), 200);
    assert_eq!(offset_of!(SensorFrame, stage), 203);

    assert_eq!(
        (size_of::<FswTelemetry>(), align_of::<FswTelemetry>()),
        (312, 8)
    );
    assert_eq!(offset_of!(FswTelemetry, phase), 16);
    assert_eq!(offset_of!(FswTelemetry, safe_mode), 17);
    assert_eq!(offset_of!(FswTelemetry, alpha_est_rad), 24);
    assert_eq!(offset_of!(FswTelemetry, consecutive_bad), 160);
    assert_eq!(offset_of!(FswTelemetry, overruns), 168);
    assert_eq!(offset_of!(FswTelemetry, ground_rejected_stale), 296);
    assert_eq!(offset_of!(FswTelemetry, ground_safe_hold), 304);

    assert_eq!(
        (size_of::<GroundCommand>(), align_of::<GroundCommand>()),
        (32, 8)
    );
    assert_eq!(offset_of!(GroundCommand, code), 16);
    assert_eq!(offset_of!(GroundCommand, heading_change_rad), 24);

    assert_eq!(size_of::<GroundCommandVerdict>(), 32);
    assert_eq!(offset_of!(GroundCommandVerdict, command_code), 24);
    assert_eq!(offset_of!(GroundCommandVerdict, code), 25);

    assert_eq!((size_of::<Health>(), align_of::<Health>()), (72, 8));
    assert_eq!(offset_of!(Health, state), 25);
    assert_eq!(offset_of!(Health, peer_last_seq), 32);
    assert_eq!(offset_of!(Health, peer_recoveries), 64);

    assert_eq!(
        (size_of::<PlantTruth>(), align_of::<PlantTruth>()),
        (456, 8)
    );
    assert_eq!(offset_of!(PlantTruth, stage), 16);
    assert_eq!(offset_of!(PlantTruth, pos_eci_ft), 24);
    assert_eq!(offset_of!(PlantTruth, wind_ned_ft_s), 432);

    assert_eq!((size_of::<Time>(), align_of::<Time>()), (8, 4));
}

/// `T::default()` with every number distinct and every bool true (through its serde value).
fn distinct<T: Serialize + DeserializeOwned + Default>() -> T {
    fn fill(v: &mut Value, k: &mut u64) {
        match v {
            Value::Number(n) => {
                *k += 1;
                *v = if n.is_f64() {
                    serde_json::json!(*k as f64 * 1.25 + 0.123_456_789)
                } else {
                    serde_json::json!(*k % 200 + 1)
                };
            }
            Value::Bool(b) => *b = true,
            Value::Array(items) => items.iter_mut().for_each(|i| fill(i, k)),
            Value::Object(map) => map.values_mut().for_each(|i| fill(i, k)),
            _ => {}
        }
    }
    let mut value = serde_json::to_value(T::default()).unwrap();
    fill(&mut value, &mut 0);
    serde_json::from_value(value).unwrap()
}

/// Whether `now` has a number where `was` has a bool.
fn bool_became_number(was: &Value, now: &Value) -> bool {
    match (was, now) {
        (Value::Bool(_), Value::Number(_)) => true,
        (Value::Array(a), Value::Array(b)) => {
            a.iter().zip(b).any(|(x, y)| bool_became_number(x, y))
        }
        (Value::Object(a), Value::Object(b)) => a
            .iter()
            .any(|(k, x)| b.get(k).is_some_and(|y| bool_became_number(x, y))),
        _ => false,
    }
}

/// Per byte of `T`'s layout, what it is, found by changing it to every other value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Byte {
    Data,
    Flag,
    Padding,
}

/// Every single-byte change of a distinct `T`: checks each verdict of `WireCheck` against
/// the byte's nature found from the serde value, and returns the map.
fn classify_and_check<T>() -> Vec<Byte>
where
    T: Serialize + DeserializeOwned + Default + FromBytes + IntoBytes + Immutable + WireCheck,
{
    let base: T = distinct();
    assert_eq!(base.wire_check(), Ok(()));
    let bytes = base.as_bytes().to_vec();
    let json = serde_json::to_value(&base).unwrap();
    let mut map = vec![Byte::Data; bytes.len()];
    for at in 0..bytes.len() {
        for v in 0..=255u8 {
            if v == bytes[at] {
                continue;
            }
            let mut b = bytes.clone();
            b[at] = v;
            let m = T::read_from_bytes(&b).unwrap();
            let now = serde_json::to_value(&m).unwrap();
            let expected = if now == json {
                map[at] = Byte::Padding;
                Err(WireFault::NonZeroPadding)
            } else if bool_became_number(&json, &now) {
                map[at] = Byte::Flag;
                Err(WireFault::InvalidFlag)
            } else {
                Ok(())
            };
            assert_eq!(
                m.wire_check(),
                expected,
                "{}: byte {at} = {v}",
                std::any::type_name::<T>()
            );
        }
    }
    map
}

fn count(map: &[Byte], what: Byte) -> usize {
    map.iter().filter(|b| **b == what).count()
}

#[test]
fn wire_check_refuses_exactly_the_flag_and_padding_bytes_that_are_not_a_message() {
    let m = classify_and_check::<ActuatorCommand>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (7, 0));
    assert_eq!(m[80..86], [Byte::Flag; 6]);
    assert_eq!(m[87], Byte::Flag);
    let m = classify_and_check::<SensorFrame>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (3, 4));
    assert_eq!(
        m[200..208],
        [
            [Byte::Flag; 3].as_slice(),
            &[Byte::Data],
            &[Byte::Padding; 4]
        ]
        .concat()
    );
    let m = classify_and_check::<FswTelemetry>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (2, 17));
    let m = classify_and_check::<PlantTruth>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (0, 7));
    let m = classify_and_check::<Health>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (0, 6));
    let m = classify_and_check::<GroundCommand>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (0, 7));
    let m = classify_and_check::<GroundCommandVerdict>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (0, 6));
    let m = classify_and_check::<Time>();
    assert_eq!((count(&m, Byte::Flag), count(&m, Byte::Padding)), (0, 0));
}

/// Random whole messages (a seeded splitmix64): refused for a flag first, then for padding,
/// accepted otherwise, by the byte map of the single-byte test.
#[test]
fn random_messages_are_refused_by_their_first_fault() {
    fn run<T>(rng: &mut u64)
    where
        T: Serialize + DeserializeOwned + Default + FromBytes + IntoBytes + Immutable + WireCheck,
    {
        let map = classify_and_check::<T>();
        let mut next = || {
            *rng = rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = *rng;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        for i in 0..4000 {
            // A quarter with every flag valid and padding zero, a quarter with zero padding
            // only, the rest raw: each outcome is reached.
            let mut b: Vec<u8> = (0..map.len()).map(|_| next() as u8).collect();
            for (at, kind) in map.iter().enumerate() {
                match (kind, i % 4) {
                    (Byte::Flag, 0) => b[at] %= 2,
                    (Byte::Padding, 0 | 1) => b[at] = 0,
                    _ => {}
                }
            }
            let flag_bad = map.iter().zip(&b).any(|(k, v)| *k == Byte::Flag && *v > 1);
            let pad_bad = map
                .iter()
                .zip(&b)
                .any(|(k, v)| *k == Byte::Padding && *v != 0);
            let expected = if flag_bad {
                Err(WireFault::InvalidFlag)
            } else if pad_bad {
                Err(WireFault::NonZeroPadding)
            } else {
                Ok(())
            };
            assert_eq!(
                T::read_from_bytes(&b).unwrap().wire_check(),
                expected,
                "{b:?}"
            );
        }
    }
    let mut rng = 0x7a1u64;
    run::<ActuatorCommand>(&mut rng);
    run::<SensorFrame>(&mut rng);
    run::<FswTelemetry>(&mut rng);
    run::<PlantTruth>(&mut rng);
    run::<Health>(&mut rng);
    run::<GroundCommand>(&mut rng);
    run::<GroundCommandVerdict>(&mut rng);
}
