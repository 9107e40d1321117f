//! The output formats of the reports of `talus analyze`: JSON written by
//! serde_json on one line ([`to_json`]), CSV written by the csv crate
//! ([`CsvTable`]), and numbers for reading ([`text_num`]).

use std::io;

use serde::Serialize;
use serde_json::ser::{Formatter, Serializer};
use serde_json::Value;

/// serde_json's compact form with a space after each `:` and `,`, and
/// numbers in shortest round-trip scientific notation (`1.95e-1`): the
/// layout `talus analyze --json` has always had. serde_json itself writes
/// NaN and infinities, which JSON lacks, as `null`.
struct OneLine;

impl Formatter for OneLine {
    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.begin_array_value(w, first)
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn write_f64<W: ?Sized + io::Write>(&mut self, w: &mut W, value: f64) -> io::Result<()> {
        write!(w, "{value:e}")
    }
}

/// `value` as JSON text on one line (no trailing newline).
pub fn to_json(value: &Value) -> Result<String, String> {
    let mut out = Vec::new();
    value
        .serialize(&mut Serializer::with_formatter(&mut out, OneLine))
        .map_err(|e| format!("cannot write JSON: {e}"))?;
    String::from_utf8(out).map_err(|e| format!("cannot write JSON: {e}"))
}

/// A table for CSV output: a header line of column names, then rows.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of formatted fields, as many as the header has columns.
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// An empty table with columns `header`.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        CsvTable {
            header: header.iter().map(|h| h.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }

    /// Adds a row of a binned profile: `frame, step, time_s`, the bin's
    /// position and value, and its particle count.
    pub fn push_bin(&mut self, frame: usize, step: i64, time: f64, bin: (f64, f64), count: usize) {
        self.push(vec![
            frame.to_string(),
            step.to_string(),
            csv_num(time),
            csv_num(bin.0),
            csv_num(bin.1),
            count.to_string(),
        ]);
    }

    /// The table as CSV text (fields quoted where they need it).
    pub fn write(&self) -> Result<String, String> {
        let fail = |e: csv::Error| format!("cannot write CSV: {e}");
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header).map_err(fail)?;
        for row in &self.rows {
            w.write_record(row).map_err(fail)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| format!("cannot write CSV: {e}"))?;
        String::from_utf8(bytes).map_err(|e| format!("cannot write CSV: {e}"))
    }
}

/// A CSV number: shortest round-trip scientific notation, as in the JSON;
/// empty for NaN and infinities.
pub fn csv_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// A number for reading: 6 significant digits, `-` for NaN.
pub fn text_num(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "-".into()
        } else {
            v.to_string()
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let exp = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&exp) {
        return format!("{v:.5e}");
    }
    let decimals = (5 - exp).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_json_and_csv() {
        assert_eq!(csv_num(0.195), "1.95e-1");
        assert_eq!(csv_num(f64::INFINITY), "");
        assert_eq!(text_num(0.19499999999999998), "0.195");
        assert_eq!(text_num(123.456789), "123.457");
        assert_eq!(text_num(2.5e-7), "2.50000e-7");
        assert_eq!(text_num(0.0), "0");
        let v = serde_json::json!({
            "x": 1.0, "n": 3, "s": "g\"\n", "a": [0.5, f64::NAN], "b": true, "o": {}
        });
        let text = to_json(&v).expect("json");
        assert_eq!(
            text,
            "{\"x\": 1e0, \"n\": 3, \"s\": \"g\\\"\\n\", \"a\": [5e-1, null], \"b\": true, \"o\": {}}"
        );
        // What it writes, serde_json reads back.
        let back: Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(back["a"][0], 0.5);
        let mut t = CsvTable::new(&["name", "x_m"]);
        t.push(vec!["a,b".into(), csv_num(0.01)]);
        t.push(vec!["say \"hi\"".into(), csv_num(f64::NAN)]);
        assert_eq!(
            t.write().expect("csv"),
            "name,x_m\n\"a,b\",1e-2\n\"say \"\"hi\"\"\",\n"
        );
    }
}
