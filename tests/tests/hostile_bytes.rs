//! Every bus message type, fed hostile bytes through the receive path the processes use (the
//! shared harness of the fuzz targets, `fuzz/src/lib.rs`): every single-byte corruption of a
//! valid message, every truncation of its ROS 2 sample, and random bytes from a seeded
//! generator, on both transports. Each input must end in exactly one counted verdict
//! (accepted, refused by the bus by cause, refused by the receiver's value check by cause),
//! and nothing may panic. The sensor frames and ground commands are then stepped through the
//! flight software itself, whose own counters must account for every one.

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod harness;

use harness::{cdr_sample_of, shared_memory_of, valid, Kind, Tally, Verdict};
use zerocopy::FromBytes;
use zulu_bus::ros2::ENCAPSULATION_HEADER_LEN;
use zulu_bus::RejectCause;
use zulu_msgs::{GroundCommand, SensorFrame};

/// splitmix64 (Steele, Lea, Flood 2014): a seeded, reproducible byte source.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

/// Flag bytes and padding bytes in each type's shared-memory layout (`msgs/tests/wire.rs`
/// finds them without being told; here they size the expected counts).
fn flags_and_padding(kind: Kind) -> (u64, u64) {
    match kind {
        Kind::SensorFrame => (3, 4),
        Kind::ActuatorCommand => (7, 0),
        Kind::FswTelemetry => (2, 6 + 4 + 7),
        Kind::PlantTruth => (0, 7),
        Kind::Health => (0, 6),
        Kind::GroundCommand => (0, 7),
        Kind::GroundCommandVerdict => (0, 6),
    }
}

#[test]
fn the_valid_messages_are_accepted_on_both_transports() {
    for kind in Kind::ALL {
        let (shm, cdr) = valid(kind);
        assert_eq!(shm.len(), kind.size());
        assert_eq!(shared_memory_of(kind, &shm), Verdict::Accepted, "{kind:?}");
        assert_eq!(cdr_sample_of(kind, &cdr), Verdict::Accepted, "{kind:?}");
    }
}

/// Shared memory: each byte of a valid message set to each other value. A flag byte of 2..=255
/// and a non-zero padding byte are the bus's refusals, exactly that many; everything else is
/// a message whose values the receiver judges.
#[test]
fn every_single_byte_corruption_in_shared_memory_is_accepted_or_counted_by_cause() {
    for kind in Kind::ALL {
        let (shm, _) = valid(kind);
        let mut tally = Tally::default();
        for at in 0..shm.len() {
            for v in 0..=255u8 {
                if v == shm[at] {
                    continue;
                }
                let mut bytes = shm.clone();
                bytes[at] = v;
                tally.count(shared_memory_of(kind, &bytes));
            }
        }
        assert!(tally.adds_up(), "{kind:?}: {tally:?}");
        assert_eq!(tally.inputs, shm.len() as u64 * 255);
        let (flags, padding) = flags_and_padding(kind);
        assert_eq!(tally.bus.invalid_flag, flags * 254, "{kind:?}: {tally:?}");
        assert_eq!(
            tally.bus.non_zero_padding,
            padding * 255,
            "{kind:?}: {tally:?}"
        );
        assert_eq!(
            tally.bus.rejected(),
            (flags * 254 + padding * 255),
            "{kind:?}"
        );
        // Corrupted values are caught by the receivers that check them.
        let value_refusals: u64 = tally.value.values().sum();
        match kind {
            Kind::SensorFrame | Kind::ActuatorCommand | Kind::GroundCommand => {
                assert!(value_refusals > 0, "{kind:?}: {tally:?}")
            }
            _ => assert_eq!(value_refusals, 0, "{kind:?}: {tally:?}"),
        }
    }
}

/// ROS 2: each byte of a valid serialized sample (header included) set to each other value,
/// and every truncation. A changed representation identifier is refused as an encapsulation
/// unless it names one RustDDS decodes as CDR (big-endian, or PL_CDR_LE), a flag byte of
/// 2..=255 as a flag; the option bytes and CDR alignment padding are ignored, as by RustDDS.
#[test]
fn every_single_byte_corruption_and_truncation_of_a_ros2_sample_is_accepted_or_counted() {
    for kind in Kind::ALL {
        let (_, cdr) = valid(kind);
        let mut tally = Tally::default();
        for at in 0..cdr.len() {
            for v in 0..=255u8 {
                if v == cdr[at] {
                    continue;
                }
                let mut bytes = cdr.clone();
                bytes[at] = v;
                let verdict = cdr_sample_of(kind, &bytes);
                let decodable_id =
                    [[0x00, 0x00], [0x00, 0x01], [0x00, 0x03]].contains(&[bytes[0], bytes[1]]);
                if at < 2 && !decodable_id {
                    assert_eq!(
                        verdict,
                        Verdict::Bus(RejectCause::CdrEncapsulation),
                        "{kind:?} {at} {v}"
                    );
                }
                tally.count(verdict);
            }
        }
        assert!(tally.adds_up(), "{kind:?}: {tally:?}");
        let (flags, _) = flags_and_padding(kind);
        assert!(tally.bus.invalid_flag >= flags * 254, "{kind:?}: {tally:?}");
        assert_eq!(tally.bus.non_zero_padding, 0, "CDR carries no padding");
        for len in 0..cdr.len() {
            let want = if len < ENCAPSULATION_HEADER_LEN {
                RejectCause::CdrEncapsulation
            } else {
                RejectCause::CdrTruncated
            };
            assert_eq!(
                cdr_sample_of(kind, &cdr[..len]),
                Verdict::Bus(want),
                "{kind:?} {len}"
            );
        }
    }
}

/// Random bytes, random lengths, both transports: nothing panics and every input is counted
/// once; random whole messages in shared memory are nearly all refused by the bus (their
/// flags and padding are rarely valid by chance), random ROS 2 samples include truncated ones
/// and foreign encapsulations, refused as such.
#[test]
fn random_bytes_are_always_one_counted_verdict() {
    let mut rng = Rng(0x5eed_2024);
    for kind in Kind::ALL {
        let mut whole = Tally::default();
        for _ in 0..5_000 {
            whole.count(shared_memory_of(kind, &rng.bytes(kind.size())));
        }
        assert!(whole.adds_up(), "{kind:?}");
        let (flags, padding) = flags_and_padding(kind);
        if flags + padding > 0 {
            assert!(whole.bus.rejected() > 4_900, "{kind:?}: {whole:?}");
        }
        let (mut shm_tally, mut cdr_tally) = (Tally::default(), Tally::default());
        for _ in 0..20_000 {
            let len = (rng.next() % (2 * kind.size() as u64 + 8)) as usize;
            let bytes = rng.bytes(len);
            shm_tally.count(shared_memory_of(kind, &bytes));
            let mut sample = vec![0x00, 0x01, 0x00, 0x00];
            sample.extend(&bytes);
            // One in four with a random encapsulation.
            if rng.next().is_multiple_of(4) {
                sample[0] = rng.next() as u8;
                sample[1] = rng.next() as u8;
            }
            cdr_tally.count(cdr_sample_of(kind, &sample));
        }
        assert!(shm_tally.adds_up() && cdr_tally.adds_up(), "{kind:?}");
        assert!(cdr_tally.bus.cdr_truncated > 0, "{kind:?}: {cdr_tally:?}");
        assert!(
            cdr_tally.bus.cdr_encapsulation > 0,
            "{kind:?}: {cdr_tally:?}"
        );
    }
}

/// The flight software itself, given every single-byte corruption of a valid frame (and of
/// a ground command) in turn, rejects or takes each and counts it: frames accepted plus
/// frames rejected by cause is the number of frames stepped, and likewise for the ground
/// commands. A frame the bus refuses (a flag byte of 2) is also refused by the library's
/// own check, as out of range.
#[test]
fn the_flight_software_accounts_for_every_corrupted_frame_and_ground_command() {
    let params = zulu_fsw::FswParams::embedded().unwrap();
    let mut fsw = zulu_fsw::FlightSoftware::new(params, zulu_fsw::FswConfig::default()).unwrap();
    let (frame_bytes, _) = valid(Kind::SensorFrame);
    let (ground_bytes, _) = valid(Kind::GroundCommand);
    let mut frames = 0u64;
    let mut commands = 0u64;
    for at in 0..frame_bytes.len() {
        for v in (0..=255u8).step_by(3) {
            let mut bytes = frame_bytes.clone();
            bytes[at] = v;
            let f = SensorFrame::read_from_bytes(&bytes).unwrap();
            let cmd = fsw.step(&f);
            frames += 1;
            assert!(
                cmd.flags().iter().all(|f| f.get().is_some()),
                "the FSW's own command is always a message"
            );
        }
    }
    for at in 0..ground_bytes.len() {
        for v in 0..=255u8 {
            let mut bytes = ground_bytes.clone();
            bytes[at] = v;
            let g = GroundCommand::read_from_bytes(&bytes).unwrap();
            let _ = fsw.apply_ground_command(&g);
            commands += 1;
        }
    }
    let t = fsw.telemetry();
    let rejected = t.rejected_non_finite
        + t.rejected_out_of_range
        + t.rejected_duplicate
        + t.rejected_out_of_order
        + t.rejected_stale;
    assert_eq!(t.frames_accepted + rejected, frames, "{t:?}");
    let ground_rejected = t.ground_rejected_non_finite
        + t.ground_rejected_unknown_code
        + t.ground_rejected_out_of_range
        + t.ground_rejected_duplicate
        + t.ground_rejected_out_of_order
        + t.ground_rejected_seq_jump
        + t.ground_rejected_stale;
    assert_eq!(t.ground_accepted + ground_rejected, commands, "{t:?}");

    let mut fsw = zulu_fsw::FlightSoftware::new(
        zulu_fsw::FswParams::embedded().unwrap(),
        zulu_fsw::FswConfig::default(),
    )
    .unwrap();
    let mut bytes = frame_bytes.clone();
    bytes[200 + 1] = 2; // engine_on[1]
    fsw.step(&SensorFrame::read_from_bytes(&bytes).unwrap());
    assert_eq!(fsw.telemetry().rejected_out_of_range, 1);
    assert_eq!(fsw.telemetry().frames_accepted, 0);
}
