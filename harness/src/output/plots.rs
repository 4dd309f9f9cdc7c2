//! `plots/*.png`: the seed's simulation figures 3.21-3.31 (seed section 3.2, lines ~1300-1380)
//! redrawn from one run's `flight.csv`, one PNG per figure, titled with the seed's caption and
//! labelled with units, so they can be laid beside the seed's. Colours follow the seed where
//! its text names them (Fig. 3.21: gamma blue, alpha green, beta red).

use std::path::Path;

use plotters::prelude::*;

use super::chart_style::{draw_axes, draw_legend, line_swatch};
use super::flight_table::FlightTable;
pub use crate::error::PlotError;

/// Standard gravity for weight = mass * g0 (ft/s^2; the seed's weights are in lb).
const G0_FT_S2: f64 = 32.174;

/// One line: legend, x column, y column, scale applied to y.
struct Line {
    legend: &'static str,
    x: &'static str,
    y: &'static str,
    scale: f64,
    color: RGBColor,
}

struct Panel {
    x_label: &'static str,
    y_label: &'static str,
    lines: Vec<Line>,
}

struct Figure {
    file: &'static str,
    title: &'static str,
    panels: Vec<Panel>,
}

const BLUE_: RGBColor = RGBColor(0, 70, 200);
const GREEN_: RGBColor = RGBColor(0, 150, 0);
const RED_: RGBColor = RGBColor(210, 0, 0);
const BLACK_: RGBColor = RGBColor(0, 0, 0);
const MAGENTA_: RGBColor = RGBColor(170, 0, 170);

fn line(
    legend: &'static str,
    x: &'static str,
    y: &'static str,
    scale: f64,
    color: RGBColor,
) -> Line {
    Line {
        legend,
        x,
        y,
        scale,
        color,
    }
}

fn vs_time(
    y_label: &'static str,
    lines: Vec<(&'static str, &'static str, f64, RGBColor)>,
) -> Panel {
    Panel {
        x_label: "time since release (s)",
        y_label,
        lines: lines
            .into_iter()
            .map(|(l, y, s, c)| line(l, "t_s", y, s, c))
            .collect(),
    }
}

fn figures() -> Vec<Figure> {
    let klb = 1e-3;
    vec![
        Figure {
            file: "fig3_21_gamma_alpha_beta.png",
            title: "Fig. 3.21  Flight Path Angle, Angle of Attack, and Angle of Sideslip",
            panels: vec![vs_time(
                "angle (deg)",
                vec![
                    ("gamma (deg)", "gamma_deg", 1.0, BLUE_),
                    ("alpha (deg)", "alpha_deg", 1.0, GREEN_),
                    ("beta (deg)", "beta_deg", 1.0, RED_),
                ],
            )],
        },
        Figure {
            file: "fig3_22_euler_angles_rates.png",
            title: "Fig. 3.22  Vehicle Euler Angles and Body Rates",
            panels: vec![
                vs_time(
                    "Euler angle (deg)",
                    vec![
                        ("phi (deg)", "phi_deg", 1.0, BLUE_),
                        ("theta (deg)", "theta_deg", 1.0, GREEN_),
                        ("psi (deg)", "psi_deg", 1.0, RED_),
                    ],
                ),
                vs_time(
                    "body rate (deg/s)",
                    vec![
                        ("p (deg/s)", "p_deg_s", 1.0, BLUE_),
                        ("q (deg/s)", "q_deg_s", 1.0, GREEN_),
                        ("r (deg/s)", "r_deg_s", 1.0, RED_),
                    ],
                ),
            ],
        },
        Figure {
            file: "fig3_23_altitude.png",
            title: "Fig. 3.23  Altitude versus Time from Release to Orbit Insertion",
            panels: vec![vs_time(
                "altitude (kft)",
                vec![("altitude (kft)", "alt_ft", 1e-3, BLUE_)],
            )],
        },
        Figure {
            file: "fig3_24_altitude_downrange.png",
            title: "Fig. 3.24  Altitude versus Down-Range Distance in Nautical Miles",
            panels: vec![Panel {
                x_label: "downrange (nmi)",
                y_label: "altitude (kft)",
                lines: vec![line(
                    "altitude (kft)",
                    "downrange_nmi",
                    "alt_ft",
                    1e-3,
                    BLUE_,
                )],
            }],
        },
        Figure {
            file: "fig3_25_speed_accelerations.png",
            title: "Fig. 3.25  Air Speed and Accelerations during the 3 Stages",
            panels: vec![
                vs_time(
                    "speed (ft/s)",
                    vec![
                        ("earth-relative speed (ft/s)", "vel_ft_s", 1.0, BLUE_),
                        ("inertial speed (ft/s)", "vel_inertial_ft_s", 1.0, GREEN_),
                    ],
                ),
                vs_time(
                    "specific force, body (ft/s^2)",
                    vec![
                        ("ax (ft/s^2)", "accel_x_ft_s2", 1.0, BLUE_),
                        ("ay (ft/s^2)", "accel_y_ft_s2", 1.0, GREEN_),
                        ("az (ft/s^2)", "accel_z_ft_s2", 1.0, RED_),
                    ],
                ),
            ],
        },
        Figure {
            file: "fig3_26_thrusts.png",
            title: "Fig. 3.26  TVC Engines and RCS Thrusts versus Time",
            panels: vec![
                vs_time(
                    "engine thrust (klbf)",
                    vec![
                        ("engine 1, stage 1 (klbf)", "thrust1_lbf", klb, BLUE_),
                        ("engine 2, stage 1 (klbf)", "thrust2_lbf", klb, GREEN_),
                        (
                            "engine 3: stage 2, then stage 3 (klbf)",
                            "thrust3_lbf",
                            klb,
                            RED_,
                        ),
                    ],
                ),
                vs_time(
                    "RCS jet thrust along +z body (lbf)",
                    vec![
                        ("RCS jet 1 (lbf)", "rcs1_lbf", 1.0, BLUE_),
                        ("RCS jet 2 (lbf)", "rcs2_lbf", 1.0, RED_),
                    ],
                ),
            ],
        },
        Figure {
            file: "fig3_27_gimbal_deflections.png",
            title: "Fig. 3.27  TVC Gimbal Deflections during First, Second and Third Stages",
            panels: vec![
                vs_time(
                    "pitch gimbal dy (deg)",
                    vec![
                        ("dy engine 1, stage 1 (deg)", "dy1_deg", 1.0, GREEN_),
                        ("dy engine 2, stage 1 (deg)", "dy2_deg", 1.0, BLUE_),
                        ("dy engine 3, stages 2 and 3 (deg)", "dy3_deg", 1.0, RED_),
                    ],
                ),
                vs_time(
                    "yaw gimbal dz (deg)",
                    vec![
                        ("dz engine 1, stage 1 (deg)", "dz1_deg", 1.0, GREEN_),
                        ("dz engine 2, stage 1 (deg)", "dz2_deg", 1.0, BLUE_),
                        ("dz engine 3, stages 2 and 3 (deg)", "dz3_deg", 1.0, RED_),
                    ],
                ),
            ],
        },
        Figure {
            file: "fig3_28_qbar_qalpha.png",
            title: "Fig. 3.28  Dynamic Pressure and Q-alpha",
            panels: vec![
                vs_time(
                    "dynamic pressure (psf)",
                    vec![("qbar (psf)", "qbar_psf", 1.0, BLUE_)],
                ),
                vs_time(
                    "Q-alpha (psf deg)",
                    vec![("Q-alpha (psf deg)", "qalpha_psf_deg", 1.0, RED_)],
                ),
            ],
        },
        Figure {
            file: "fig3_29_heading_maneuver.png",
            title: "Fig. 3.29  Two Degrees Maneuver to Change the Flight Direction",
            panels: vec![
                vs_time(
                    "flight direction (deg from north)",
                    vec![("heading (deg)", "heading_deg", 1.0, BLUE_)],
                ),
                vs_time(
                    "position (deg)",
                    vec![
                        ("latitude (deg)", "lat_deg", 1.0, GREEN_),
                        ("longitude (deg)", "lon_deg", 1.0, RED_),
                    ],
                ),
                Panel {
                    x_label: "downrange (nmi)",
                    y_label: "crossrange (nmi)",
                    lines: vec![line(
                        "crossrange (nmi)",
                        "downrange_nmi",
                        "crossrange_nmi",
                        1.0,
                        MAGENTA_,
                    )],
                },
            ],
        },
        Figure {
            file: "fig3_30_inertias.png",
            title: "Fig. 3.30  Variations of the Moments of Inertia versus Time",
            panels: vec![vs_time(
                "moment of inertia (slug ft^2)",
                vec![
                    ("Ixx (slug ft^2)", "ixx_slug_ft2", 1.0, BLUE_),
                    ("Iyy (slug ft^2)", "iyy_slug_ft2", 1.0, GREEN_),
                    ("Izz (slug ft^2)", "izz_slug_ft2", 1.0, RED_),
                ],
            )],
        },
        Figure {
            file: "fig3_31_weight_cg.png",
            title: "Fig. 3.31  Vehicle Weight and CG Variation versus Time",
            panels: vec![
                vs_time(
                    "weight (klb)",
                    vec![("weight = m g0 (klb)", "mass_slug", G0_FT_S2 * 1e-3, BLUE_)],
                ),
                vs_time(
                    "X_CG, vehicle axes (ft)",
                    vec![("Xcg (ft, negative aft of the nose)", "xcg_ft", 1.0, BLACK_)],
                ),
            ],
        },
    ]
}

/// Largest magnitude an axis reaches: a value beyond it (a diverged flight) is drawn at the
/// edge. Far beyond any quantity of `flight.csv`, and far from `f64::MAX`, where the span of
/// an axis overflows to infinity and the tick search never ends.
const AXIS_LIMIT: f64 = 1e30;

/// `v` held inside the axes ([`AXIS_LIMIT`]).
fn on_axis(v: f64) -> f64 {
    v.clamp(-AXIS_LIMIT, AXIS_LIMIT)
}

/// The axis range for data from `lo` to `hi`, with a margin: (-1, 1) without data (`lo >
/// hi`: no finite point), a band around a constant, never a span that is not finite or too
/// small for the ticks to step through.
fn pad(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return (-1.0, 1.0);
    }
    let (lo, hi) = (on_axis(lo), on_axis(hi));
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1.0) {
        let d = lo.abs().max(1.0) * 0.05;
        (lo - d, hi + d)
    } else {
        (lo - 0.05 * span, hi + 0.05 * span)
    }
}

/// Points drawn per line: enough for the 1200-px-wide figures, few enough to draw fast.
const MAX_POINTS: usize = 6000;

fn draw(table: &FlightTable, fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let err = |source| PlotError::Draw {
        path: path.to_path_buf(),
        source,
    };
    let height = 120 + 420 * fig.panels.len() as u32;
    let root = BitMapBackend::new(path, (1400, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(fig.title, ("sans-serif", 30)).map_err(err)?;
    let subtitle = "Zulu 6-DOF SIL, release to orbit insertion (zulu fly)";
    let areas = root.split_evenly((fig.panels.len(), 1));
    let n = table.len();
    let step = n.div_ceil(MAX_POINTS).max(1);
    for (k, (area, panel)) in areas.iter().zip(&fig.panels).enumerate() {
        let mut data = Vec::new();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for l in &panel.lines {
            let (xs, ys) = (table.col(l.x)?, table.col(l.y)?);
            let pts: Vec<(f64, f64)> = (0..n)
                .step_by(step)
                .chain(std::iter::once(n.saturating_sub(1)))
                .filter(|&i| i < n)
                .map(|i| (xs[i], ys[i] * l.scale))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|(x, y)| (on_axis(x), on_axis(y)))
                .collect();
            for &(x, y) in &pts {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
            data.push(pts);
        }
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = pad(y0, y1);
        let mut b = ChartBuilder::on(area);
        b.margin(14).x_label_area_size(50).y_label_area_size(90);
        if k == 0 {
            b.caption(subtitle, ("sans-serif", 18));
        }
        let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        draw_axes(&mut chart, panel.x_label, panel.y_label, 16).map_err(err)?;
        for (l, pts) in panel.lines.iter().zip(data) {
            let color = l.color;
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(err)?
                .label(l.legend)
                .legend(line_swatch(color));
        }
        draw_legend(&mut chart, 16).map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Draws every figure of seed section 3.2 into `out_dir`; returns the file names.
pub fn write_plots(table: &FlightTable, out_dir: &Path) -> Result<Vec<String>, PlotError> {
    std::fs::create_dir_all(out_dir).map_err(|source| PlotError::Dir {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    for fig in figures() {
        draw(table, &fig, &out_dir.join(fig.file))?;
        written.push(fig.file.to_string());
    }
    Ok(written)
}

/// The file names [`write_plots`] produces, in figure order (3.21 ... 3.31).
pub fn plot_files() -> Vec<&'static str> {
    figures().iter().map(|f| f.file).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: &[Vec<f64>]) -> FlightTable {
        let names = crate::flight::merge::FLIGHT_COLUMNS;
        let mut text = names.join(",");
        text.push('\n');
        for r in rows {
            let cells: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    if *n == "phase" {
                        "stage1".to_string()
                    } else {
                        format!("{:?}", r[i % r.len()])
                    }
                })
                .collect();
            text.push_str(&cells.join(","));
            text.push('\n');
        }
        FlightTable::parse(&text).unwrap()
    }

    /// Each degenerate table draws every figure (none hangs: the suite's time is the bound).
    #[test]
    fn degenerate_data_draws_every_figure() {
        let dir =
            std::env::temp_dir().join(format!("zulu_plots_degenerate_{}", std::process::id()));
        let cases: Vec<(&str, Vec<Vec<f64>>)> = vec![
            ("no rows", vec![]),
            ("one row", vec![vec![1.0]]),
            ("all NaN", vec![vec![f64::NAN]; 3]),
            ("constant", vec![vec![7.0]; 50]),
            ("constant huge", vec![vec![1e300]; 5]),
            (
                "f64 extremes",
                vec![vec![f64::MAX], vec![f64::MIN], vec![0.0]],
            ),
            (
                "infinities",
                vec![vec![f64::INFINITY], vec![f64::NEG_INFINITY], vec![1.0]],
            ),
            (
                "tiny span at a huge value",
                vec![vec![1e16], vec![1e16 + 2.0]],
            ),
        ];
        for (what, rows) in cases {
            let t = table(&rows);
            let out = dir.join(what.replace(' ', "_"));
            let files = write_plots(&t, &out).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(files.len(), plot_files().len(), "{what}");
            for f in files {
                assert!(out.join(&f).is_file(), "{what}: {f}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn axis_ranges_are_finite_and_ordered() {
        for (lo, hi) in [
            (f64::MAX, f64::MIN),
            (f64::MIN, f64::MAX),
            (f64::NAN, 1.0),
            (5.0, 5.0),
            (0.0, 0.0),
            (-1e300, 1e300),
            (1e16, 1e16 + 2.0),
        ] {
            let (a, b) = pad(lo, hi);
            assert!(
                a.is_finite() && b.is_finite() && a < b,
                "{lo} {hi}: {a} {b}"
            );
            assert!(
                (b - a).is_finite() && (b - a) > 1e-9 * a.abs().max(b.abs()),
                "{lo} {hi}"
            );
        }
    }
}
