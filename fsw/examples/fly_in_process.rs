//! Flies the FSW against the plant in one process, frame by frame (no bus), and checks the
//! result against the flight envelope of `docs/seed.md`. A design
//! tool for the GNC team (the end-to-end tests over the bus belong to `tests/`).
//!
//! `cargo run -p zulu_fsw --release --example fly_in_process [-- --ycg-ft 0.5 --wind --noise]`
//! Exit status 1 when a check fails.

use zulu_fsw::{FlightSoftware, FswConfig, FswParams};
use zulu_msgs::FlightPhase;
use zulu_plant::{Plant, PlantConfig};

struct Check {
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let ycg: f64 = args
        .iter()
        .position(|a| a == "--ycg-ft")
        .and_then(|i| args.get(i + 1))
        .map_or(0.0, |v| v.parse().expect("--ycg-ft"));
    let mut pc = PlantConfig::default();
    if flag("--wind") {
        pc.wind.shear.enabled = true;
        pc.wind.turbulence.enabled = true;
    }
    if flag("--noise") {
        let s = &mut pc.sensors;
        s.enabled = true;
        s.gyro_noise_rad_s = 2e-4;
        s.gyro_bias_rad_s = 2e-5;
        s.accel_noise_ft_s2 = 0.05;
        s.accel_bias_ft_s2 = 0.03;
        s.nav_attitude_noise_rad = 1e-4;
        s.nav_velocity_noise_ft_s = 0.3;
        s.nav_altitude_noise_ft = 10.0;
    }
    pc.dispersions.cg_offset_ft = [[0.0, ycg, 0.0]; 3];
    let cfg = FswConfig::default();
    let vehicle = zulu_vehicle::VehicleData::embedded().expect("plant/data");
    let mut plant = Plant::new(vehicle, pc, cfg.period_s()).expect("plant");
    let mut fsw = FlightSoftware::new(FswParams::embedded().expect("fsw/data"), cfg).expect("fsw");

    let (mut gamma_min_4_8, mut theta_peak, mut alpha_peak, mut gamma_peak_20_30) =
        (f64::MAX, f64::MIN, f64::MIN, f64::MIN);
    let (mut qbar_max, mut t_qbar_max, mut alpha_at_maxq, mut qalpha_peak) =
        (0.0, 0.0, 0.0, 0.0f64);
    let (mut beta_max, mut gimbal_excess, mut alpha5) = (0.0f64, 0.0f64, f64::NAN);
    let mut at30 = [f64::NAN; 4];
    let (mut h91, mut at170) = (f64::NAN, [f64::NAN; 2]);
    let mut cutoff: Option<(f64, f64, f64, f64)> = None;
    let mut transitions = 0;
    let mount = 0.7f64.to_radians();
    for _ in 0..33_000u64 {
        let cmd = fsw.step(&plant.sensors());
        if fsw.transition_count() != transitions {
            transitions = fsw.transition_count();
            println!("{:?}", fsw.last_transition().unwrap());
        }
        let tr = plant.truth();
        let t = tr.stamp.as_secs_f64();
        let d = f64::to_degrees;
        if (4.0..=8.0).contains(&t) {
            gamma_min_4_8 = gamma_min_4_8.min(d(tr.gamma_rad));
        }
        if (t - 5.0).abs() < 1e-6 {
            alpha5 = d(tr.alpha_rad);
        }
        if t > 5.0 && t < 30.0 {
            theta_peak = theta_peak.max(d(tr.euler_rad[1]));
            alpha_peak = alpha_peak.max(d(tr.alpha_rad));
        }
        if (20.0..=30.0).contains(&t) {
            gamma_peak_20_30 = gamma_peak_20_30.max(d(tr.gamma_rad));
        }
        if (t - 30.0).abs() < 1e-6 {
            at30 = [
                tr.alt_ft / 1000.0,
                tr.vel_ft_s,
                tr.qbar_psf,
                d(tr.gamma_rad),
            ];
        }
        if tr.qbar_psf > qbar_max {
            (qbar_max, t_qbar_max, alpha_at_maxq) = (tr.qbar_psf, t, d(tr.alpha_rad));
        }
        qalpha_peak = qalpha_peak.max(tr.qalpha_psf_deg);
        if t > 6.0 && cutoff.is_none() {
            beta_max = beta_max.max(d(tr.beta_rad).abs());
        }
        if (t - 91.2).abs() < 1e-6 {
            h91 = tr.alt_ft / 1000.0;
        }
        if (t - 170.0).abs() < 1e-6 {
            at170 = [tr.alt_ft / 1000.0, tr.vel_ft_s];
        }
        for i in 0..3 {
            gimbal_excess =
                gimbal_excess.max((cmd.gimbal_pitch_cmd_rad[i] - mount).abs().to_degrees() - 5.0);
            gimbal_excess = gimbal_excess.max(cmd.gimbal_yaw_cmd_rad[i].abs().to_degrees() - 5.0);
        }
        if cmd.cutoff.is_set() && cutoff.is_none() {
            cutoff = Some((t, tr.alt_ft / 1000.0, d(tr.gamma_rad), d(tr.heading_rad)));
        }
        if let Err(e) = plant.step_frame(&cmd) {
            eprintln!("plant refused the command at t {t}: {e}");
            std::process::exit(1);
        }
        if cmd.phase == FlightPhase::Coast as u8 && t > 320.0 {
            break;
        }
    }
    let (tc, hc, gc, headc) = cutoff.unwrap_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN));
    let checks = [
        Check {
            name: "gamma min 4-8 s (deg)",
            value: gamma_min_4_8,
            lo: 23.3,
            hi: 26.3,
        },
        Check {
            name: "alpha at ignition 5 s (deg)",
            value: alpha5,
            lo: 21.0,
            hi: 27.0,
        },
        Check {
            name: "theta peak after ignition (deg)",
            value: theta_peak,
            lo: 83.0,
            hi: 90.0,
        },
        Check {
            name: "alpha peak after ignition (deg)",
            value: alpha_peak,
            lo: 52.0,
            hi: 64.0,
        },
        Check {
            name: "peak gamma 20-30 s (deg)",
            value: gamma_peak_20_30,
            lo: 57.0,
            hi: 61.0,
        },
        Check {
            name: "h at 30 s (kft)",
            value: at30[0],
            lo: 56.0,
            hi: 60.0,
        },
        Check {
            name: "V at 30 s (ft/s)",
            value: at30[1],
            lo: 1210.0,
            hi: 1330.0,
        },
        Check {
            name: "qbar at 30 s (psf)",
            value: at30[2],
            lo: 192.0,
            hi: 232.0,
        },
        Check {
            name: "gamma at 30 s (deg)",
            value: at30[3],
            lo: 54.9,
            hi: 60.9,
        },
        Check {
            name: "MaxQ (psf)",
            value: qbar_max,
            lo: 217.0,
            hi: 247.0,
        },
        Check {
            name: "MaxQ time (s)",
            value: t_qbar_max,
            lo: 35.0,
            hi: 41.0,
        },
        Check {
            name: "|alpha| at MaxQ (deg)",
            value: alpha_at_maxq.abs(),
            lo: 0.0,
            hi: 1.5,
        },
        Check {
            name: "peak Q-alpha (psf deg)",
            value: qalpha_peak,
            lo: 2200.0,
            hi: 3000.0,
        },
        Check {
            name: "h at 91.2 s (kft)",
            value: h91,
            lo: 170.0,
            hi: 190.0,
        },
        Check {
            name: "h at 170 s (kft)",
            value: at170[0],
            lo: 425.0,
            hi: 475.0,
        },
        Check {
            name: "V at 170 s (ft/s)",
            value: at170[1],
            lo: 12500.0,
            hi: 13500.0,
        },
        Check {
            name: "cutoff time (s)",
            value: tc,
            lo: 314.0,
            hi: 316.0,
        },
        Check {
            name: "h at cutoff (kft)",
            value: hc,
            lo: 815.0,
            hi: 865.0,
        },
        Check {
            name: "gamma at cutoff (deg)",
            value: gc,
            lo: -0.3,
            hi: 0.3,
        },
        Check {
            name: "heading at cutoff (deg)",
            value: headc,
            lo: 1.8,
            hi: 2.2,
        },
        Check {
            name: "max |beta| after ignition (deg)",
            value: beta_max,
            lo: 0.0,
            hi: 1.0,
        },
        Check {
            name: "gimbal beyond mount +/- 5 deg (deg)",
            value: gimbal_excess.max(0.0),
            lo: 0.0,
            hi: 1e-6,
        },
    ];
    let mut failed = 0;
    for c in &checks {
        let ok = c.value >= c.lo && c.value <= c.hi;
        failed += !ok as u32;
        println!(
            "{:<38} {:>10.3}   [{}, {}]   {}",
            c.name,
            c.value,
            c.lo,
            c.hi,
            if ok { "ok" } else { "FAIL" }
        );
    }
    println!("telemetry {:?}", fsw.telemetry());
    if failed > 0 {
        println!("{failed} check(s) outside the envelope");
        std::process::exit(1);
    }
}
