//! Conservation checks of the integrator: a coasting vacuum orbit (energy, angular momentum,
//! Kepler period) and a torque-free tumbling body (angular momentum, kinetic energy).

use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use zulu_msgs::{ActuatorCommand, Flag};
use zulu_plant::analytic_vehicle::{zulu_like, LinearAero, LinearMass};
use zulu_plant::dynamics::{self, inertia_tensor, StepInput};
use zulu_plant::env::earth::WGS84_A_FT;
use zulu_plant::env::gravity::{potential_ft2_s2, MU_FT3_S2};
use zulu_plant::plant::initial_state;
use zulu_plant::vehicle_model::{Damping, MassProps, VehicleModel};
use zulu_plant::{Model, Plant, PlantConfig, PlantState};

/// The Zulu-like vehicle with every aero coefficient and damping derivative zero: vacuum.
fn vacuum_vehicle() -> VehicleModel {
    let mut v = zulu_like();
    for s in v.stages.iter_mut() {
        s.aero = Arc::new(LinearAero::default());
        s.damping = Damping::default();
    }
    v
}

fn specific_energy(model: &Model, s: &PlantState) -> f64 {
    0.5 * s.body.v_eci_ft_s.norm_squared()
        + potential_ft2_s2(&s.body.r_eci_ft, model.config.gravity_j2)
}

/// An inclined, eccentric (e ~ 0.1) orbit from a 400 km perigee, integrated for one Kepler
/// period with 1 s RK4 steps of the pure core: energy and angular momentum drift < 1e-9, and
/// the vehicle is back where it started (the period is Kepler's).
#[test]
fn kepler_orbit_conserves_energy_and_momentum_and_has_the_kepler_period() {
    let mut v = vacuum_vehicle();
    let alt_ft = 400_000.0 / 0.3048;
    let r0 = WGS84_A_FT + alt_ft; // at the equator the geodetic height is radial
    let v_circ = (MU_FT3_S2 / r0).sqrt();
    v.release.alt_ft = alt_ft;
    v.release.speed_ft_s = 1.05 * v_circ;
    v.release.gamma_rad = 0.0;
    v.release.heading_rad = 40f64.to_radians();
    let config = PlantConfig {
        gravity_j2: false,
        earth_rotation: false,
        ..Default::default()
    };
    let model = Model::new(v, config).unwrap();
    let s0 = initial_state(&model);
    let a = 1.0 / (2.0 / r0 - (1.05 * v_circ).powi(2) / MU_FT3_S2);
    let period = std::f64::consts::TAU * (a.powi(3) / MU_FT3_S2).sqrt();
    let e0 = specific_energy(&model, &s0);
    let h0 = s0.body.r_eci_ft.cross(&s0.body.v_eci_ft_s);
    let input = StepInput::default();
    let mut s = s0;
    let n = period.floor() as usize;
    for _ in 0..n {
        s = dynamics::step(&model, &s, &input, 1.0);
    }
    s = dynamics::step(&model, &s, &input, period - n as f64);
    let de = ((specific_energy(&model, &s) - e0) / e0).abs();
    let h = s.body.r_eci_ft.cross(&s.body.v_eci_ft_s);
    let dh = (h - h0).norm() / h0.norm();
    let dr = (s.body.r_eci_ft - s0.body.r_eci_ft).norm() / r0;
    eprintln!("Kepler orbit, period {period:.3} s: energy drift {de:.2e}, angular momentum drift {dh:.2e}, closure {dr:.2e}");
    assert!(de < 1e-9, "energy drift {de:e} per orbit");
    assert!(dh < 1e-9, "angular momentum drift {dh:e} per orbit");
    assert!(
        dr < 1e-7,
        "not back at the start after a Kepler period: {dr:e} (period {period} s)"
    );
    // And not back a little earlier or later: 10 s off is a clear miss.
    let early = dynamics::step(&model, &s, &input, -10.0);
    assert!((early.body.r_eci_ft - s0.body.r_eci_ft).norm() / r0 > 1e-4);
    assert_eq!(s.body.mass_slug, s0.body.mass_slug);
}

/// With J2 the orbit is no longer Keplerian but energy and the polar component of the angular
/// momentum are still conserved (J2 is axisymmetric and time-invariant in ECI).
#[test]
fn j2_orbit_conserves_energy_and_polar_momentum() {
    let mut v = vacuum_vehicle();
    v.release.alt_ft = 300_000.0 / 0.3048;
    v.release.speed_ft_s = 25_300.0;
    v.release.gamma_rad = 0.5f64.to_radians();
    v.release.heading_rad = 10f64.to_radians();
    let config = PlantConfig {
        gravity_j2: true,
        earth_rotation: false,
        ..Default::default()
    };
    let model = Model::new(v, config).unwrap();
    let mut s = initial_state(&model);
    let e0 = specific_energy(&model, &s);
    let hz0 = s.body.r_eci_ft.cross(&s.body.v_eci_ft_s).z;
    for _ in 0..5400 {
        s = dynamics::step(&model, &s, &StepInput::default(), 1.0);
    }
    let de = ((specific_energy(&model, &s) - e0) / e0).abs();
    let dhz = ((s.body.r_eci_ft.cross(&s.body.v_eci_ft_s).z - hz0) / hz0).abs();
    eprintln!("J2 orbit, 5400 s: energy drift {de:.2e}, polar angular momentum drift {dhz:.2e}");
    assert!(de < 1e-9, "energy drift {de:e}");
    assert!(dhz < 1e-9, "polar angular momentum drift {dhz:e}");
}

/// A body with three different principal moments and products of inertia, spun up near its
/// intermediate axis (it tumbles), flown through the Plant API (10 ms frames, 1 ms RK4
/// substeps) in vacuum with no thrust: inertial angular momentum and rotational kinetic
/// energy are conserved, while the body rates change a lot.
#[test]
fn torque_free_tumbling_body_conserves_angular_momentum() {
    let mut v = vacuum_vehicle();
    let props = MassProps {
        mass_slug: 12_800.0,
        inertia_slug_ft2: [2.0e5, 1.8e6, 2.2e6, 1.0e4, -3.0e4, 2.0e4],
        cg_ft: [-228.19, 0.0, 0.005],
    };
    v.mass = Arc::new(LinearMass {
        light: props,
        heavy: props,
    });
    v.release.alt_ft = 2.0e6;
    v.release.omega_body_rad_s = [0.05, 0.8, 0.03];
    let mut plant = Plant::from_model(v, PlantConfig::default(), 0.01).unwrap();
    let j = inertia_tensor(&props.inertia_slug_ft2);
    let momentum = |s: &PlantState| {
        let q = UnitQuaternion::new_unchecked(s.body.q_body_to_eci);
        q * (j * s.body.omega_body_rad_s)
    };
    let energy = |s: &PlantState| 0.5 * s.body.omega_body_rad_s.dot(&(j * s.body.omega_body_rad_s));
    let h0 = momentum(plant.state());
    let t0 = energy(plant.state());
    let w0 = plant.state().body.omega_body_rad_s;
    let cmd = ActuatorCommand {
        gimbal_pitch_cmd_rad: [0.7f64.to_radians(); 3],
        ..Default::default()
    };
    let mut max_rate_change: f64 = 0.0;
    for _ in 0..3000 {
        plant.step_frame(&cmd).unwrap();
        let s = plant.state();
        let dh = (momentum(s) - h0).norm() / h0.norm();
        assert!(dh < 1e-9, "angular momentum drift {dh:e} at t = {}", s.t_s);
        max_rate_change = max_rate_change.max((s.body.omega_body_rad_s - w0).norm());
    }
    let dt = ((energy(plant.state()) - t0) / t0).abs();
    let dh = (momentum(plant.state()) - h0).norm() / h0.norm();
    eprintln!("torque-free tumble, 30 s at 1 ms: |H| drift {dh:.2e}, kinetic energy drift {dt:.2e}, max rate change {max_rate_change:.3} rad/s");
    assert!(dt < 1e-9, "kinetic energy drift {dt:e}");
    assert!(
        max_rate_change > 0.3,
        "the body did not tumble: {max_rate_change}"
    );
    assert!((plant.time_s() - 30.0).abs() < 1e-12);
    let q = plant.state().body.q_body_to_eci;
    assert!((q.norm() - 1.0).abs() < 1e-12);
    let _ = Vector3::<f64>::zeros();
}

/// The variable-mass term of the seed's rigid body (`J w' = M - w x Jw - J' w`): a body
/// spinning about its axis of symmetry while its core engine burns, thrust along the axis
/// through the CG (no moment), keeps `Ixx p` constant while Ixx shrinks with the mass, so
/// the roll rate rises in proportion.
#[test]
fn spin_with_mass_flow_keeps_ixx_p() {
    let mut v = vacuum_vehicle();
    let light = MassProps {
        mass_slug: 459.0,
        inertia_slug_ft2: [2.0e3, 3.0e4, 3.0e4, 0.0, 0.0, 0.0],
        cg_ft: [-190.0, 0.0, 0.0],
    };
    let heavy = MassProps {
        mass_slug: 12_800.0,
        inertia_slug_ft2: [2.2e5, 2.4e6, 2.4e6, 0.0, 0.0, 0.0],
        cg_ft: [-228.19, 0.0, 0.0],
    };
    let table = LinearMass { light, heavy };
    v.mass = Arc::new(table);
    v.stages[0].engines = [None, None, None];
    let core = v.stages[1].engines[2].as_mut().unwrap();
    core.mount_pitch_rad = 0.0;
    core.gimbal_ft = [-244.6, 0.0, 0.0];
    v.release.alt_ft = 2.0e6;
    v.release.omega_body_rad_s = [1.0, 0.0, 0.0];
    let mut plant = Plant::from_model(v, PlantConfig::default(), 0.01).unwrap();
    let cmd = ActuatorCommand {
        ignite_stage2: Flag::TRUE,
        ..Default::default()
    };
    let ixx =
        |m: f64| zulu_plant::vehicle_model::MassLookup::at_mass(&table, m).inertia_slug_ft2[0];
    let l0 = ixx(plant.state().body.mass_slug) * plant.state().body.omega_body_rad_s.x;
    for _ in 0..1000 {
        plant.step_frame(&cmd).unwrap();
    }
    let s = plant.state();
    assert!(
        s.body.mass_slug < 12_800.0 - 400.0,
        "the engine did not burn: {}",
        s.body.mass_slug
    );
    let l = ixx(s.body.mass_slug) * s.body.omega_body_rad_s.x;
    let drift = ((l - l0) / l0).abs();
    eprintln!(
        "spin with mass flow, 10 s: Ixx p drift {drift:.2e}, p {:.5} rad/s",
        s.body.omega_body_rad_s.x
    );
    assert!(drift < 1e-9, "Ixx p drift {drift:e}");
    assert!(
        s.body.omega_body_rad_s.x > 1.03,
        "p {}",
        s.body.omega_body_rad_s.x
    );
    assert!(s.body.omega_body_rad_s.y.abs() < 1e-12 && s.body.omega_body_rad_s.z.abs() < 1e-12);
}
