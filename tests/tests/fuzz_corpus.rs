//! The committed fuzz corpus (`fuzz/corpus/<target>/`), replayed on the stable toolchain
//! through the fuzz targets' own bodies (`fuzz/src/lib.rs`, included by path): CI without
//! nightly runs every seed and every input a fuzzing run kept. Each must give a verdict
//! without panicking, and the corpus must reach every kind of verdict it was seeded with.
//!
//! The seeds are written by `write_seed_corpus` (ignored; run it with `--ignored` after a
//! change of the message layouts), fuzzer finds are added with `cargo fuzz cmin`.

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod harness;

use std::path::{Path, PathBuf};

use harness::{cdr_sample, config_text, shared_memory, valid, ConfigVerdict, Kind, Tally, Verdict};
use zulu_bus::RejectCause;

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target)
}

fn replay(target: &str, run: fn(&[u8]) -> Option<Verdict>) -> Tally {
    let dir = corpus_dir(target);
    let mut tally = Tally::default();
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        match run(&data) {
            Some(v) => tally.count(v),
            None => assert!(data.is_empty(), "{}: no verdict", path.display()),
        }
    }
    assert!(tally.adds_up());
    tally
}

#[test]
fn the_shared_memory_corpus_replays_and_reaches_every_verdict() {
    let t = replay("shared_memory", shared_memory);
    assert!(t.inputs >= 30, "{t:?}");
    assert!(
        t.accepted > 0 && t.bus.invalid_flag > 0 && t.bus.non_zero_padding > 0,
        "{t:?}"
    );
    assert!(t.value.get("non_finite").is_some_and(|n| *n > 0), "{t:?}");
}

#[test]
fn the_cdr_sample_corpus_replays_and_reaches_every_verdict() {
    let t = replay("cdr_sample", cdr_sample);
    assert!(t.inputs >= 30, "{t:?}");
    assert!(t.accepted > 0, "{t:?}");
    for cause in [
        RejectCause::InvalidFlag,
        RejectCause::CdrTruncated,
        RejectCause::CdrEncapsulation,
    ] {
        assert!(t.bus.of(cause) > 0, "{cause:?}: {t:?}");
    }
    assert!(t.value.get("non_finite").is_some_and(|n| *n > 0), "{t:?}");
}

/// The config corpus: every shipped launch config and its hostile variants (unknown, wrong
/// and out-of-range keys, megabyte lines, keys and tables, `--set` overrides, bytes that are
/// no UTF-8). Each gives a verdict without panicking: accepted and taken by both processes,
/// or refused with a short error naming its source.
#[test]
fn the_config_corpus_replays_accepted_or_refused_with_a_short_named_error() {
    let dir = corpus_dir("config_text");
    let (mut accepted, mut refused) = (0, 0);
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        match config_text(&data) {
            ConfigVerdict::Accepted => accepted += 1,
            ConfigVerdict::Refused => refused += 1,
        }
    }
    assert!(
        accepted >= 6,
        "the shipped configs are accepted: {accepted}"
    );
    assert!(refused >= 20, "the hostile seeds are refused: {refused}");
}

/// Writes the seeds: per type, a valid message and its faults (flag bytes of 2 and 255, a
/// padding byte, a NaN, cut short, another encapsulation, garbage), each prefixed by the
/// type's selector byte.
#[test]
#[ignore = "writes fuzz/corpus; run by hand after a layout change"]
fn write_seed_corpus() {
    let write = |target: &str, name: String, kind: Kind, body: &[u8]| {
        let dir = corpus_dir(target);
        std::fs::create_dir_all(&dir).unwrap();
        let mut data = vec![kind.byte()];
        data.extend_from_slice(body);
        std::fs::write(dir.join(format!("seed_{name}")), data).unwrap();
    };
    for kind in Kind::ALL {
        let name = format!("{kind:?}").to_lowercase();
        let (shm, cdr) = valid(kind);
        write("shared_memory", format!("{name}_valid"), kind, &shm);
        write("cdr_sample", format!("{name}_valid"), kind, &cdr);
        write(
            "shared_memory",
            format!("{name}_short"),
            kind,
            &shm[..shm.len() / 2],
        );
        write(
            "cdr_sample",
            format!("{name}_truncated"),
            kind,
            &cdr[..cdr.len() / 2],
        );
        let mut xml = cdr.clone();
        xml[1] = 0x04;
        write("cdr_sample", format!("{name}_xml"), kind, &xml);
        let mut garbage = shm.clone();
        for (i, b) in garbage.iter_mut().enumerate() {
            *b = (i as u8).wrapping_mul(167).wrapping_add(13);
        }
        write("shared_memory", format!("{name}_garbage"), kind, &garbage);
        // Each byte whose change to 2 is refused as a flag, in both encodings.
        for (target, bytes, run) in [
            (
                "shared_memory",
                &shm,
                shared_memory as fn(&[u8]) -> Option<Verdict>,
            ),
            ("cdr_sample", &cdr, cdr_sample),
        ] {
            for at in 0..bytes.len() {
                for (v, tag) in [(2u8, "flag2"), (255, "flag255")] {
                    let mut b = bytes.clone();
                    b[at] = v;
                    let mut data = vec![kind.byte()];
                    data.extend_from_slice(&b);
                    if run(&data) == Some(Verdict::Bus(RejectCause::InvalidFlag)) {
                        write(target, format!("{name}_{tag}_at{at}"), kind, &b);
                    }
                }
                let mut b = bytes.clone();
                b[at] = 0x5a;
                let mut data = vec![kind.byte()];
                data.extend_from_slice(&b);
                if run(&data) == Some(Verdict::Bus(RejectCause::NonZeroPadding)) {
                    write(target, format!("{name}_padding_at{at}"), kind, &b);
                }
            }
        }
    }
    // NaN where each checking receiver refuses it (the first f64 after seq and stamp).
    for kind in [Kind::SensorFrame, Kind::ActuatorCommand] {
        let name = format!("{kind:?}").to_lowercase();
        let (mut shm, mut cdr) = valid(kind);
        shm[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
        cdr[4 + 16..4 + 24].copy_from_slice(&f64::NAN.to_le_bytes());
        write("shared_memory", format!("{name}_nan"), kind, &shm);
        write("cdr_sample", format!("{name}_nan"), kind, &cdr);
    }
    let (mut shm, mut cdr) = valid(Kind::GroundCommand);
    shm[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
    cdr[4 + 24..4 + 32].copy_from_slice(&f64::NAN.to_le_bytes());
    write(
        "shared_memory",
        "groundcommand_nan".into(),
        Kind::GroundCommand,
        &shm,
    );
    write(
        "cdr_sample",
        "groundcommand_nan".into(),
        Kind::GroundCommand,
        &cdr,
    );
}
