//! Proof that the control cycle allocates nothing: a counting global allocator around
//! `FlightSoftware::step` over a whole flight profile, including rejected frames and safe
//! mode. Only the test's own thread is counted: the test harness's threads allocate when they
//! like (a loaded machine makes libtest's reporting overlap the counted window).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted (const-initialised, no destructor: safe
    /// to read from inside the allocator).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCS: AtomicU64 = AtomicU64::new(0);

fn counting() -> bool {
    COUNTING.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_never_allocates() {
    let mut fsw = common::fsw();
    // Frames built before counting starts (building them reads the guidance table).
    let mut frames: Vec<_> = (0..33_000u64).step_by(7).map(common::frame).collect();
    // Some bad ones: NaN, duplicate, and a run long enough for safe mode and recovery.
    frames[100].gyro_rate_rad_s[0] = f64::NAN;
    frames[200] = frames[199];
    for f in frames.iter_mut().skip(300).take(8) {
        f.accel_specific_force_ft_s2[0] = 1e9;
    }
    // step_by(7) means 0.07 s between frames: run at a config that accepts that gap.
    let cfg = zulu_fsw::FswConfig {
        rate_hz: 100,
        max_frame_gap_s: 0.5,
        ..Default::default()
    };
    let mut fsw2 = zulu_fsw::FlightSoftware::new(common::params(), cfg).unwrap();
    let mut sink = 0.0;
    COUNTING.with(|c| c.set(true));
    for f in &frames {
        let c = fsw.step(f);
        let c2 = fsw2.step(f);
        sink += c.gimbal_pitch_cmd_rad[0] + c2.rcs_throttle[0] + fsw.telemetry().alpha_est_rad;
    }
    for _ in 0..10 {
        sink += fsw.step_without_frame().gimbal_pitch_cmd_rad[0];
    }
    // Ground commands at a frame boundary: accepted ones (safe mode, release, heading) and
    // rejected ones (unknown code, duplicate).
    let now = fsw.telemetry().stamp;
    for (seq, code) in [(1u64, 1u8), (2, 2), (3, 3), (3, 3), (4, 77)] {
        let g = zulu_msgs::GroundCommand {
            seq,
            stamp: now,
            code,
            heading_change_rad: 0.01,
            ..Default::default()
        };
        sink += fsw.apply_ground_command(&g).is_ok() as u8 as f64;
    }
    COUNTING.with(|c| c.set(false));
    assert!(sink.is_finite());
    assert!(
        fsw2.telemetry().frames_accepted > 4000,
        "{:?}",
        fsw2.telemetry()
    );
    assert_eq!(fsw.telemetry().ground_accepted, 3);
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "the FSW cycle allocated");
}
