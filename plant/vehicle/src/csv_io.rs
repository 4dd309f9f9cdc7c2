//! Reading the data set's CSV tables: `#` comment lines (provenance), one header line that
//! must match exactly, numeric columns, optionally a trailing free-text `source` column.

use std::path::Path;

use crate::error::VehicleDataError;

/// One data row: its 1-based line number among the data records, the numeric values and the
/// `source` text (empty when the file has no `source` column).
#[derive(Debug, Clone)]
pub(crate) struct Row {
    pub line: usize,
    pub values: Vec<f64>,
    pub source: String,
}

/// The whole text of `path`; the error names it.
pub(crate) fn read_text(path: &Path) -> Result<String, VehicleDataError> {
    zulu_msgs::input_file::read_text(path).map_err(|source| VehicleDataError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The rows of a table's text (`path` names it in errors); its header must be exactly
/// `numeric` (plus `source` last if the file has it).
pub(crate) fn parse_rows(
    text: &str,
    path: &Path,
    numeric: &[&str],
) -> Result<Vec<Row>, VehicleDataError> {
    let csv_err = |e: csv::Error| VehicleDataError::Csv {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_owned)
        .collect();
    let has_source =
        header.len() == numeric.len() + 1 && header.last().map(String::as_str) == Some("source");
    let names_ok = header
        .iter()
        .take(numeric.len())
        .map(String::as_str)
        .eq(numeric.iter().copied());
    if !names_ok || !(header.len() == numeric.len() || has_source) {
        return Err(VehicleDataError::invalid(
            path,
            "header",
            format!(
                "expected `{}` (optionally `,source`), found `{}`",
                numeric.join(","),
                header.join(",")
            ),
        ));
    }
    let mut rows = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(csv_err)?;
        let mut values = Vec::with_capacity(numeric.len());
        for (j, name) in numeric.iter().enumerate() {
            let field = rec.get(j).unwrap_or("");
            let v: f64 = field.parse().map_err(|_| {
                VehicleDataError::invalid(
                    path,
                    format!("record {} column {name}", k + 1),
                    format!("`{field}` is not a number"),
                )
            })?;
            if !v.is_finite() {
                return Err(VehicleDataError::invalid(
                    path,
                    format!("record {} column {name}", k + 1),
                    "must be finite",
                ));
            }
            values.push(v);
        }
        let source = if has_source {
            rec.get(numeric.len()).unwrap_or("").to_owned()
        } else {
            String::new()
        };
        rows.push(Row {
            line: k + 1,
            values,
            source,
        });
    }
    if rows.is_empty() {
        return Err(VehicleDataError::invalid(
            path,
            "rows",
            "table has no data rows",
        ));
    }
    Ok(rows)
}
