//! The CSV side tables the adapters read beside a feed (aircraft types, flight plans): a
//! header names the columns, in any order and under any of their accepted names; a row that
//! cannot be read is an error naming its file and line.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{file}: {reason}")]
    Invalid { file: String, reason: String },
    #[error("{file}, line {line}: {reason}")]
    Row {
        file: String,
        line: u64,
        reason: String,
    },
}

/// One data row: its line in the file and the value of each asked column (trimmed; empty
/// when the row has no such cell or the header no such column).
pub struct Row {
    pub line: u64,
    pub values: Vec<String>,
}

/// The rows of `path`, with the values of `columns` (each a list of accepted header names,
/// matched case-insensitively); the first `required` columns must be in the header.
pub fn read(path: &Path, columns: &[&[&str]], required: usize) -> Result<Vec<Row>, TableError> {
    let file = path.display().to_string();
    let invalid = |reason: String| TableError::Invalid {
        file: file.clone(),
        reason,
    };
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| invalid(e.to_string()))?;
    let headers = reader
        .headers()
        .map_err(|e| invalid(e.to_string()))?
        .clone();
    let positions: Vec<Option<usize>> = columns
        .iter()
        .map(|names| {
            headers
                .iter()
                .position(|h| names.contains(&h.trim().to_ascii_lowercase().as_str()))
        })
        .collect();
    if let Some(missing) = positions[..required].iter().position(Option::is_none) {
        return Err(invalid(format!(
            "the header must name a `{}` column, found {:?}",
            columns[missing][0],
            headers.iter().collect::<Vec<_>>()
        )));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| TableError::Row {
            file: file.clone(),
            line: e.position().map_or(0, |p| p.line()),
            reason: e.to_string(),
        })?;
        let values = positions
            .iter()
            .map(|p| {
                p.and_then(|i| record.get(i))
                    .unwrap_or("")
                    .trim()
                    .to_owned()
            })
            .collect();
        rows.push(Row {
            line: record.position().map_or(0, |p| p.line()),
            values,
        });
    }
    Ok(rows)
}

/// The error for a bad cell of `row`.
pub fn bad_cell(path: &Path, row: &Row, reason: String) -> TableError {
    TableError::Row {
        file: path.display().to_string(),
        line: row.line,
        reason,
    }
}
