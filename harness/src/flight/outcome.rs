//! How a flight ended, as a mission: `summary.json`'s `outcome` and `zulu fly`'s exit code.
//!
//! [`classify`] is the one place that decides it, from [`OutcomeFacts`] the launcher gathers
//! from the processes' stats and the merged records. The first that applies, in this order:
//!
//! 1. `aborted` (exit 1): the run failed: a process failed or was killed, `zulu` was
//!    interrupted, a record, stats file or output is missing or does not pair up, a timing
//!    budget was broken. Nothing about the mission can be told from such a run.
//! 2. `ground_impact` (exit 6): the last recorded altitude is below ground (the plant ends the
//!    flight at the first frame below it). It is what ended the flight, whatever came before.
//! 3. `loss_of_control` (exit 5): the FSW was in safe mode the ground did not command: at
//!    least one recorded cycle with `safe_mode` set and no ground hold, or a peer-loss entry
//!    in its stats. In safe mode the FSW has given up control (gimbals to the mount, RCS
//!    off), so the vehicle flew uncontrolled for that time, whatever it reached after.
//! 4. `orbit` (exit 0): the FSW commanded cutoff and the perigee of the state at the first
//!    cutoff is at or above `run.orbit_perigee_floor_km`.
//! 5. `suborbital` (exit 3): cutoff commanded, the perigee below the floor (or not a number).
//! 6. `burnout_before_target` (exit 4): no cutoff was commanded: the last stage burned out,
//!    or `run.duration_s` ended the flight first.

use serde::Serialize;

/// A flight's outcome (serialized in snake_case: `"burnout_before_target"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Orbit,
    Suborbital,
    BurnoutBeforeTarget,
    LossOfControl,
    GroundImpact,
    Aborted,
}

impl Outcome {
    /// Every outcome, in exit-code order.
    pub const ALL: [Outcome; 6] = [
        Outcome::Orbit,
        Outcome::Aborted,
        Outcome::Suborbital,
        Outcome::BurnoutBeforeTarget,
        Outcome::LossOfControl,
        Outcome::GroundImpact,
    ];

    /// Its name in `summary.json` and the final line.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Orbit => "orbit",
            Outcome::Suborbital => "suborbital",
            Outcome::BurnoutBeforeTarget => "burnout_before_target",
            Outcome::LossOfControl => "loss_of_control",
            Outcome::GroundImpact => "ground_impact",
            Outcome::Aborted => "aborted",
        }
    }

    /// `zulu fly`'s exit code: 0 only for `orbit`; 1 `aborted` is the code of a run that
    /// failed or could not start, 2 (a refused config) is no outcome: nothing flew.
    pub fn exit_code(self) -> u8 {
        match self {
            Outcome::Orbit => 0,
            Outcome::Aborted => 1,
            Outcome::Suborbital => 3,
            Outcome::BurnoutBeforeTarget => 4,
            Outcome::LossOfControl => 5,
            Outcome::GroundImpact => 6,
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What [`classify`] decides from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutcomeFacts {
    /// The run failed (any launcher `Problem`: process, signal, stats, records, outputs,
    /// timing budget).
    pub failed: bool,
    /// The last recorded altitude (ft): below 0, the plant ended the flight at the ground.
    pub final_alt_ft: f64,
    /// Recorded FSW cycles in safe mode without a ground hold.
    pub unordered_safe_mode_cycles: u64,
    /// Safe-mode entries of the FSW on a lost plant (`fsw_stats.json`).
    pub peer_loss_entries: u64,
    /// Perigee of the state at the first commanded cutoff (km); `None`: no cutoff.
    pub cutoff_perigee_km: Option<f64>,
    /// `run.orbit_perigee_floor_km`.
    pub perigee_floor_km: f64,
}

/// The outcome of the flight `f` describes (order and definitions: the module docs).
///
/// ```
/// use zulu_harness::flight::outcome::{classify, Outcome, OutcomeFacts};
/// let nominal = OutcomeFacts {
///     failed: false,
///     final_alt_ft: 600_000.0,
///     unordered_safe_mode_cycles: 0,
///     peer_loss_entries: 0,
///     cutoff_perigee_km: Some(185.0),
///     perigee_floor_km: 150.0,
/// };
/// assert_eq!(classify(&nominal), Outcome::Orbit);
/// ```
pub fn classify(f: &OutcomeFacts) -> Outcome {
    if f.failed {
        Outcome::Aborted
    } else if f.final_alt_ft < 0.0 {
        Outcome::GroundImpact
    } else if f.unordered_safe_mode_cycles > 0 || f.peer_loss_entries > 0 {
        Outcome::LossOfControl
    } else {
        match f.cutoff_perigee_km {
            // A NaN perigee is no orbit: the comparison is false.
            Some(p) if p >= f.perigee_floor_km => Outcome::Orbit,
            Some(_) => Outcome::Suborbital,
            None => Outcome::BurnoutBeforeTarget,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> OutcomeFacts {
        OutcomeFacts {
            failed: false,
            final_alt_ft: 610_000.0,
            unordered_safe_mode_cycles: 0,
            peer_loss_entries: 0,
            cutoff_perigee_km: Some(185.0),
            perigee_floor_km: 150.0,
        }
    }

    #[test]
    fn a_cutoff_at_or_above_the_floor_is_orbit_and_below_it_suborbital() {
        assert_eq!(classify(&nominal()), Outcome::Orbit);
        let at = |p: f64| {
            classify(&OutcomeFacts {
                cutoff_perigee_km: Some(p),
                ..nominal()
            })
        };
        assert_eq!(at(150.0), Outcome::Orbit, "the floor itself is orbit");
        assert_eq!(at(150.0 + 1e-9), Outcome::Orbit);
        assert_eq!(at(150.0 - 1e-9), Outcome::Suborbital);
        assert_eq!(at(-3000.0), Outcome::Suborbital, "perigee inside the Earth");
        assert_eq!(at(f64::NAN), Outcome::Suborbital, "NaN is never orbit");
        assert_eq!(at(f64::INFINITY), Outcome::Orbit);
        // Floor 0 (the lowest allowed): a perigee just under the surface is still not orbit.
        let floor0 = |p: f64| {
            classify(&OutcomeFacts {
                cutoff_perigee_km: Some(p),
                perigee_floor_km: 0.0,
                ..nominal()
            })
        };
        assert_eq!(floor0(0.0), Outcome::Orbit);
        assert_eq!(floor0(-1e-9), Outcome::Suborbital);
        // The nominal perigee under a floor set above it.
        let high = OutcomeFacts {
            perigee_floor_km: 400.0,
            ..nominal()
        };
        assert_eq!(classify(&high), Outcome::Suborbital);
    }

    #[test]
    fn no_cutoff_is_burnout_before_target() {
        let f = OutcomeFacts {
            cutoff_perigee_km: None,
            final_alt_ft: 1500.0,
            ..nominal()
        };
        assert_eq!(classify(&f), Outcome::BurnoutBeforeTarget);
        // At ground level exactly (alt 0 ft, the release pad): not below ground.
        let pad = OutcomeFacts {
            final_alt_ft: 0.0,
            ..f
        };
        assert_eq!(classify(&pad), Outcome::BurnoutBeforeTarget);
    }

    #[test]
    fn below_ground_is_ground_impact_before_anything_but_a_failed_run() {
        for cutoff in [None, Some(185.0), Some(-50.0)] {
            for safe in [0, 7] {
                let f = OutcomeFacts {
                    final_alt_ft: -1e-9,
                    cutoff_perigee_km: cutoff,
                    unordered_safe_mode_cycles: safe,
                    ..nominal()
                };
                assert_eq!(classify(&f), Outcome::GroundImpact, "{f:?}");
                let failed = OutcomeFacts { failed: true, ..f };
                assert_eq!(classify(&failed), Outcome::Aborted, "{f:?}");
            }
        }
    }

    #[test]
    fn unordered_safe_mode_is_loss_of_control_even_after_an_orbit_cutoff() {
        let one_cycle = OutcomeFacts {
            unordered_safe_mode_cycles: 1,
            ..nominal()
        };
        assert_eq!(classify(&one_cycle), Outcome::LossOfControl);
        let peer_loss = OutcomeFacts {
            peer_loss_entries: 1,
            cutoff_perigee_km: None,
            ..nominal()
        };
        assert_eq!(classify(&peer_loss), Outcome::LossOfControl);
        // Ground-commanded safe mode is not counted here (the launcher subtracts it): none
        // left, the mission is judged by its cutoff.
        assert_eq!(
            classify(&OutcomeFacts {
                unordered_safe_mode_cycles: 0,
                ..nominal()
            }),
            Outcome::Orbit
        );
    }

    #[test]
    fn a_failed_run_is_aborted_whatever_it_reached() {
        let f = OutcomeFacts {
            failed: true,
            ..nominal()
        };
        assert_eq!(classify(&f), Outcome::Aborted);
    }

    #[test]
    fn codes_are_distinct_zero_only_for_orbit_and_names_match_serde() {
        let codes: Vec<u8> = Outcome::ALL.iter().map(|o| o.exit_code()).collect();
        assert_eq!(codes, [0, 1, 3, 4, 5, 6]);
        for o in Outcome::ALL {
            assert_eq!(serde_json::to_value(o).unwrap(), o.name());
            assert_eq!(o.exit_code() == 0, o == Outcome::Orbit);
            // 2 is the refused config: no outcome has it.
            assert_ne!(o.exit_code(), 2);
        }
    }
}
