//! Percentiles of a timing distribution (nearest rank).

/// p50, p99, p99.9 and max of a sample (us).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub p999: f64,
    pub max: f64,
    pub count: usize,
}

/// Nearest-rank percentiles of `v` (empty: all zero).
///
/// ```
/// let p = zulu_harness::flight::percentiles::percentiles((1..=1000).map(|x| x as f64).collect());
/// assert_eq!((p.p50, p.p99, p.p999, p.max), (500.0, 990.0, 999.0, 1000.0));
/// ```
pub fn percentiles(mut v: Vec<f64>) -> Percentiles {
    if v.is_empty() {
        return Percentiles::default();
    }
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    Percentiles {
        p50: rank(0.5),
        p99: rank(0.99),
        p999: rank(0.999),
        max: v[v.len() - 1],
        count: v.len(),
    }
}
