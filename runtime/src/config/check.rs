//! Range checks that name the key and what is allowed.

/// A value outside what its key allows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("key `{key}` = {value}: {allowed}")]
pub struct CheckError {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

impl CheckError {
    /// `value` is echoed bounded ([`super::bounded_echo`]): it may be user input (a path);
    /// so is `allowed`, which may carry a library's message quoting the value again (an
    /// iceoryx2 prefix error names the prefix).
    pub fn new(key: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Self {
            key: key.to_string(),
            value: super::bounded_echo(&value.to_string()),
            allowed: super::bounded_to(allowed, super::MAX_REASON_BYTES),
        }
    }
}

/// `Ok` when `lo <= v <= hi` (and finite), else an error naming `key`, the range and `unit`.
pub fn in_range(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), CheckError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(CheckError::new(
            key,
            v,
            format!("allowed {lo} ..= {hi} {unit}").trim_end(),
        ))
    }
}
