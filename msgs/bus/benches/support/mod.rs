//! What the bus's bench binaries share (`benches/round_trip.rs` and, by `#[path]`,
//! `examples/ros2_round_trip.rs`): the command line, the busy-poll with its loud timeout,
//! and the order statistics they print.

#![allow(dead_code)]

use std::time::{Duration, Instant};

/// `--name value` from the command line (cargo bench also passes `--bench`, ignored).
pub fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name} {v}: not a number"))
        })
        .unwrap_or(default)
}

/// Order statistics of a set of timings, in microseconds.
#[derive(Debug, Clone, Copy)]
pub struct Stats {
    pub median_us: f64,
    pub p99_us: f64,
    pub p999_us: f64,
    pub max_us: f64,
}

/// Nearest-rank percentiles, as harness/src/flight/percentiles.rs computes them for timing.json.
pub fn stats(mut samples: Vec<Duration>) -> Stats {
    assert!(!samples.is_empty(), "stats of no samples");
    samples.sort();
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    let at = |q: f64| {
        let rank = ((samples.len() as f64) * q).ceil() as usize;
        us(samples[rank.clamp(1, samples.len()) - 1])
    };
    Stats {
        median_us: at(0.5),
        p99_us: at(0.99),
        p999_us: at(0.999),
        max_us: us(*samples.last().expect("at least one sample")),
    }
}

/// Busy-polls `f` until it yields, for at most 5 s (a lost sample fails the bench loudly).
pub fn poll<T>(what: &str, mut f: impl FnMut() -> Option<T>) -> T {
    let start = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "no {what} within 5 s"
        );
        std::hint::spin_loop();
    }
}

/// The message of a sample; a refused one fails the bench loudly (its peer sends only
/// valid messages).
pub fn valid<M>(r: zulu_bus::Received<M>) -> M {
    match r {
        zulu_bus::Received::Message(m) => m,
        zulu_bus::Received::Rejected(why) => panic!("a valid message was refused: {why:?}"),
    }
}
