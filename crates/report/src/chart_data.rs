//! The data behind a chart: the rows a [`crate::charts::Figure`] draws, written beside the
//! chart as `STEM.csv` by [`crate::charts::render`]. One row per drawn point, segment end,
//! bar or cell; column names carry their units (`depth_mm`, `error_percent`, `update_s`).

/// A table of the plotted values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChartData {
    /// Column names, with units.
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<String>>,
}

impl ChartData {
    /// An empty table with `columns`.
    pub fn new(columns: &[&str]) -> ChartData {
        ChartData { columns: columns.iter().map(|c| c.to_string()).collect(), rows: Vec::new() }
    }

    /// Appends a row.
    ///
    /// # Panics
    /// If the row's length differs from the number of columns (a chart's own bug).
    pub fn push(&mut self, row: Vec<String>) {
        assert_eq!(row.len(), self.columns.len(), "chart data row of {} values for {} columns", row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// Reads a chart's CSV as [`ChartData::to_csv`] writes it; the error says what is wrong
    /// (the caller names the file).
    pub fn read(path: &std::path::Path) -> Result<ChartData, String> {
        let mut r = csv::Reader::from_path(path).map_err(|e| format!("cannot read: {e}"))?;
        let columns: Vec<String> = r.headers().map_err(|e| format!("no header line: {e}"))?.iter().map(str::to_string).collect();
        let mut d = ChartData { columns, rows: Vec::new() };
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| format!("row {}: {e}", i + 1))?;
            if rec.len() != d.columns.len() {
                return Err(format!("row {}: {} fields for {} columns", i + 1, rec.len(), d.columns.len()));
            }
            d.rows.push(rec.iter().map(str::to_string).collect());
        }
        Ok(d)
    }

    /// The table as CSV (header line, then the rows; fields quoted where needed).
    pub fn to_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.columns).expect("in-memory CSV");
        for r in &self.rows {
            w.write_record(r).expect("in-memory CSV");
        }
        w.into_inner().expect("in-memory CSV")
    }
}

/// A number for a chart's CSV: `""` for none or non-finite, else the shortest text that reads
/// back to the same `f64`.
pub fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}

/// A number to 4 significant digits (the error maps' per-triangle values, where the colour
/// resolves far less).
pub fn sig4(x: f64) -> String {
    if !x.is_finite() {
        return String::new();
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = format!("{x:.3e}");
    let (mantissa, exponent) = e.split_once('e').expect("exponent form");
    let s = format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'));
    // Back to a plain decimal where that is as short.
    let v: f64 = s.parse().expect("formatted");
    let plain = format!("{v}");
    if plain.len() <= s.len() {
        plain
    } else {
        s
    }
}

/// A boolean as `true` / `false`.
pub fn flag(b: bool) -> String {
    if b { "true" } else { "false" }.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig4_rounds_to_four_digits() {
        assert_eq!(sig4(0.123456), "0.1235");
        assert_eq!(sig4(12346.0), "12350");
        assert_eq!(sig4(-0.00012346), "-1.235e-4");
        assert_eq!(sig4(1.0), "1");
        assert_eq!(sig4(0.0), "0");
        assert_eq!(sig4(3.2e-7), "3.2e-7");
    }

    #[test]
    fn csv_has_header_and_rows() {
        let mut d = ChartData::new(&["method", "x_s"]);
        d.push(vec!["a,b".into(), num(Some(0.5))]);
        d.push(vec!["c".into(), num(None)]);
        assert_eq!(String::from_utf8(d.to_csv()).unwrap(), "method,x_s\n\"a,b\",0.5\nc,\n");
    }
}
