//! The seed's FCS gain table (section 2.5, lines 1013-1046; `fsw/data/fcs_gains.csv`):
//! mixing-logic gains Kml1-3 and the pitch (4) and lateral (2x5) state-feedback gains versus
//! time, interpolated linearly and held after the last row.

use std::path::Path;

use crate::{FswError, TimeTable};

/// Column names of `fcs_gains.csv`, exactly the seed's header (line 1013).
pub const GAIN_COLUMNS: [&str; 18] = [
    "Time", "Kml1", "Kml2", "Kml3", "Kq_the", "Kq_q", "Kq_alf", "Kq_gmi", "Kp_phi", "Kp_p",
    "Kp_psi", "Kp_r", "Kp_bet", "Kr_phi", "Kr_p", "Kr_psi", "Kr_r", "Kr_bet",
];

/// The gains at one instant. Demands are angular accelerations (rad/s^2), states in rad,
/// rad/s and rad*s; the mixing gains are rad of gimbal per rad/s^2 of demand.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FcsGains {
    /// Roll mixing gain `Ixx/(T y_g)` (stage 1 differential pitch gimbal).
    pub kml_roll: f64,
    /// Pitch mixing gain `-Iyy/(T l_g)`.
    pub kml_pitch: f64,
    /// Yaw mixing gain `-Izz/(T l_g)`.
    pub kml_yaw: f64,
    /// Pitch state feedback on [theta error, q, alpha error, gamma-error integral].
    pub kq: [f64; 4],
    /// Roll-demand feedback on [phi error, p, psi error, r, beta].
    pub kp: [f64; 5],
    /// Yaw-demand feedback on [phi error, p, psi error, r, beta].
    pub kr: [f64; 5],
}

impl FcsGains {
    fn from_row(r: &[f64; 17]) -> Self {
        Self {
            kml_roll: r[0],
            kml_pitch: r[1],
            kml_yaw: r[2],
            kq: [r[3], r[4], r[5], r[6]],
            kp: [r[7], r[8], r[9], r[10], r[11]],
            kr: [r[12], r[13], r[14], r[15], r[16]],
        }
    }
}

/// The gain schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct GainTable {
    table: TimeTable<17>,
}

impl GainTable {
    /// Reads `fcs_gains.csv` (header must be the seed's).
    pub fn load(path: &Path) -> Result<Self, FswError> {
        Self::parse(path, &crate::time_table::read_text(path)?)
    }

    /// [`GainTable::load`] on the file's text; `origin` names it in errors.
    pub fn parse(origin: &Path, text: &str) -> Result<Self, FswError> {
        Ok(Self {
            table: TimeTable::parse_csv(origin, text, &GAIN_COLUMNS)?,
        })
    }

    /// A schedule from a table already built (tests, tools).
    pub fn from_table(table: TimeTable<17>) -> Self {
        Self { table }
    }

    /// The gains at `t_s` (linear between rows, held outside).
    pub fn at(&self, t_s: f64) -> FcsGains {
        FcsGains::from_row(&self.table.at(t_s))
    }

    pub fn table(&self) -> &TimeTable<17> {
        &self.table
    }
}
