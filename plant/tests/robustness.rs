//! No allocation per step, and no panic on any input.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::zulu_like;
use zulu_plant::config::GustConfig;
use zulu_plant::dynamics::{self, StepInput};
use zulu_plant::rng::Rng;
use zulu_plant::{Plant, PlantConfig};

/// Counts the allocations of the thread that is counting (the test harness runs the other
/// tests on other threads at the same time).
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Steps, sensors and truth, with every model feature on (winds, gusts, turbulence, noise,
/// dispersions) and on the real data set, allocate nothing.
#[test]
fn stepping_allocates_nothing() {
    let mut config = PlantConfig::default();
    config.wind.turbulence.enabled = true;
    config.wind.shear.enabled = true;
    config.wind.gusts.push(GustConfig {
        start_s: 0.5,
        duration_s: 2.0,
        peak_ned_ft_s: [5.0, 20.0, 0.0],
    });
    config.sensors.enabled = true;
    config.sensors.gyro_noise_rad_s = 1e-4;
    config.dispersions.thrust_scale = [1.01, 0.99, 1.0];
    let zulu = Plant::new(
        zulu_vehicle::VehicleData::embedded().unwrap(),
        config.clone(),
        0.01,
    )
    .unwrap();
    let analytic = Plant::from_model(zulu_like(), config, 0.01).unwrap();
    for mut p in [zulu, analytic] {
        let mount = 0.7f64.to_radians();
        let mut cmd = ActuatorCommand {
            gimbal_pitch_cmd_rad: [mount; 3],
            rcs_throttle: [0.2, -0.1],
            ..Default::default()
        };
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        for k in 0..700 {
            cmd.ignite_stage1 = Flag::new(k >= 500);
            cmd.gimbal_yaw_cmd_rad[0] = 0.01 * (k as f64 * 0.1).sin();
            p.step_frame(&cmd).unwrap();
            std::hint::black_box((p.sensors(), p.truth()));
        }
        let bad = ActuatorCommand {
            rcs_throttle: [f64::NAN, 0.0],
            ..cmd
        };
        assert!(p.step_frame(&bad).is_err());
        COUNTING.with(|c| c.set(false));
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after,
            before,
            "{} allocations in 700 frames",
            after - before
        );
    }
}

/// Random commands, in range and far out of it (NaN, infinities, huge values) and random
/// event levels: the plant returns Ok or a typed Err, never panics, and its state stays
/// finite. The pure core given a non-finite state returns a (non-finite) state, no panic.
#[test]
fn no_panic_on_any_input() {
    let mut p = Plant::from_model(zulu_like(), PlantConfig::default(), 0.01).unwrap();
    let mut rng = Rng::new(3);
    let wild = |rng: &mut Rng| -> f64 {
        match rng.next_u64() % 40 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1e300,
            3 => rng.gaussian() * 0.2,
            _ => 0.08 * (rng.uniform() - 0.5),
        }
    };
    let (mut ok, mut err) = (0, 0);
    for _ in 0..3000 {
        let mut c = ActuatorCommand::default();
        for k in 0..3 {
            c.gimbal_pitch_cmd_rad[k] = 0.7f64.to_radians() + wild(&mut rng);
            c.gimbal_yaw_cmd_rad[k] = wild(&mut rng);
        }
        for k in 0..2 {
            c.rcs_throttle[k] = if rng.uniform() < 0.8 {
                2.0 * rng.uniform() - 1.0
            } else {
                wild(&mut rng)
            };
        }
        let bits = rng.next_u64();
        c.ignite_stage1 = Flag::new(bits & 1 != 0);
        c.separate_stage1 = Flag::new(bits & 2 != 0 && bits & 64 != 0);
        c.ignite_stage2 = Flag::new(bits & 4 != 0);
        c.separate_stage2 = Flag::new(bits & 8 != 0 && bits & 128 != 0);
        c.ignite_stage3 = Flag::new(bits & 16 != 0);
        c.cutoff = Flag::new(bits & 32 != 0 && bits & 256 != 0);
        match p.step_frame(&c) {
            Ok(()) => ok += 1,
            Err(_) => err += 1,
        }
        assert!(p.state().is_finite());
        let _ = (p.sensors(), p.truth());
    }
    assert!(ok > 100 && err > 100, "ok {ok}, err {err}");

    let mut s = *p.state();
    s.body.r_eci_ft.x = f64::NAN;
    s.body.mass_slug = -5.0;
    let input = StepInput {
        gimbal_pitch_cmd_rad: [f64::NAN; 3],
        gimbal_yaw_cmd_rad: [1e300; 3],
        rcs_throttle: [f64::NAN; 2],
    };
    let next = dynamics::step(p.model(), &s, &input, f64::NAN);
    assert!(!next.is_finite());
    let _ = zulu_plant::sensors::truth(p.model(), &next);
    let _ = dynamics::step(p.model(), &s, &input, -1.0);
}
