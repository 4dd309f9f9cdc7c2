//! Histograms of a real-time run's timing distributions (docs/timing.md), cyclictest style: one PNG
//! per distribution, counts on a log scale so the rare slow cycles that budgets are about
//! stay visible next to the tens of thousands of ordinary ones.
//!
//! The samples are the ones `timing.json` summarises ([`TimingSamples`], read once from the
//! processes' timing records by [`crate::flight::timing::timing_samples`]).

use std::path::Path;

use plotters::prelude::*;

use crate::config::TimingConfig;
pub use crate::error::PlotError;
use crate::flight::percentiles::{percentiles, Percentiles};
use crate::flight::timing::TimingSamples;
use crate::output::chart_style::{draw_axes, draw_legend, line_swatch};

/// Bins per histogram: fine enough to separate a 1 us median from a 10 us tail on a
/// 0..max axis, coarse enough that each bar is several pixels wide.
const BINS: usize = 120;

/// One distribution to draw.
struct Distribution<'a> {
    /// File name in the run's output folder.
    file: &'static str,
    title: &'static str,
    x_label: &'static str,
    samples_us: &'a [f64],
    /// The budget drawn as a red line, when the config holds one for this distribution.
    budget_us: Option<(f64, &'static str)>,
}

/// The PNG files [`write_timing_histograms`] produces, in order.
pub const HISTOGRAM_FILES: [&str; 3] = [
    "timing_release_jitter_us.png",
    "timing_fsw_compute_us.png",
    "timing_sensor_to_command_us.png",
];

fn distributions<'a>(s: &'a TimingSamples, b: &TimingConfig) -> Vec<Distribution<'a>> {
    vec![
        Distribution {
            file: HISTOGRAM_FILES[0],
            title: "FSW release jitter (actual wake-up - scheduled absolute release)",
            x_label: "release jitter (us)",
            samples_us: &s.release_jitter_us,
            budget_us: Some((b.jitter_budget_us, "jitter budget (p99.9)")),
        },
        Distribution {
            file: HISTOGRAM_FILES[1],
            title: "FSW compute time (sensor frame taken - command sent)",
            x_label: "compute time (us)",
            samples_us: &s.fsw_compute_us,
            budget_us: Some((b.compute_budget_us, "compute budget (max)")),
        },
        Distribution {
            file: HISTOGRAM_FILES[2],
            title: "Sensor-to-command latency (plant publish - plant receipt, CLOCK_MONOTONIC)",
            x_label: "sensor-to-command latency (us)",
            samples_us: &s.sensor_to_command_us,
            budget_us: None,
        },
    ]
}

/// Draws one histogram PNG per timing distribution of the run in `dir`, into `dir`; returns
/// the file names written.
pub fn write_timing_histograms(
    dir: &Path,
    samples: &TimingSamples,
    budgets: &TimingConfig,
) -> Result<Vec<String>, PlotError> {
    let mut written = Vec::new();
    for d in distributions(samples, budgets) {
        draw(&d, &dir.join(d.file))?;
        written.push(d.file.to_string());
    }
    Ok(written)
}

/// Bin counts of `v` over `0..hi` (a value at `hi` goes into the last bin).
fn histogram(v: &[f64], hi: f64) -> Vec<u64> {
    let mut counts = vec![0u64; BINS];
    let w = hi / BINS as f64;
    for &x in v {
        let i = ((x.max(0.0) / w) as usize).min(BINS - 1);
        counts[i] += 1;
    }
    counts
}

fn draw(d: &Distribution, path: &Path) -> Result<(), PlotError> {
    let err = |source| PlotError::Draw {
        path: path.to_path_buf(),
        source,
    };
    let p: Percentiles = percentiles(d.samples_us.to_vec());
    // The axis spans the whole sample (the max is the point of a timing plot) and the
    // budget line when it is near enough to be read against the data.
    let mut hi = p.max.max(1.0);
    if let Some((b, _)) = d.budget_us {
        if b <= 4.0 * hi {
            hi = hi.max(b);
        }
    }
    let hi = hi * 1.05;
    let counts = histogram(d.samples_us, hi);
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let w = hi / BINS as f64;

    let root = BitMapBackend::new(path, (1400, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let caption = format!(
        "{} cycles   p50 {:.1} us   p99 {:.1} us   p99.9 {:.1} us   max {:.1} us",
        p.count, p.p50, p.p99, p.p999, p.max
    );
    let root = root.titled(d.title, ("sans-serif", 28)).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .caption(caption, ("sans-serif", 22))
        .x_label_area_size(60)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..hi, (0.8..top * 2.0).log_scale())
        .map_err(err)?;
    draw_axes(&mut chart, d.x_label, "cycles per bin (log scale)", 18).map_err(err)?;
    let bar = RGBColor(40, 90, 170);
    chart
        .draw_series(
            counts
                .iter()
                .enumerate()
                .filter(|(_, &c)| c > 0)
                .map(|(i, &c)| {
                    let x0 = i as f64 * w;
                    Rectangle::new([(x0, 0.8), (x0 + w, c as f64)], bar.filled())
                }),
        )
        .map_err(err)?
        .label(format!("cycles, bin width {w:.2} us"))
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], bar.filled()));
    let marks = [
        ("p50", p.p50, RGBColor(0, 150, 0)),
        ("p99", p.p99, RGBColor(230, 140, 0)),
        ("p99.9", p.p999, RGBColor(150, 0, 150)),
    ];
    for (name, x, color) in marks {
        chart
            .draw_series(LineSeries::new(
                vec![(x, 0.8), (x, top * 2.0)],
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("{name} = {x:.1} us"))
            .legend(line_swatch(color));
    }
    if let Some((b, name)) = d.budget_us.filter(|(b, _)| *b <= hi) {
        chart
            .draw_series(LineSeries::new(
                vec![(b, 0.8), (b, top * 2.0)],
                RED.stroke_width(3),
            ))
            .map_err(err)?
            .label(format!("{name} = {b:.0} us"))
            .legend(line_swatch(RED));
    }
    draw_legend(&mut chart, 18).map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_bins_cover_zero_to_hi_and_keep_every_sample() {
        let v = [0.0, 0.05, 5.04, 9.99, 10.0, 50.0, -1.0];
        let c = histogram(&v, 10.0);
        assert_eq!(c.iter().sum::<u64>(), v.len() as u64);
        assert_eq!(c[0], 3); // 0.0, 0.05 and the clamped -1.0
        assert_eq!(c[BINS - 1], 3); // 9.99, 10.0 and the clamped 50.0
        assert_eq!(c[BINS / 2], 1); // 5.04
    }
}
