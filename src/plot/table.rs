//! CSV tables for `talus plot`, read by the csv crate: a header line of
//! column names, then rows of comma-separated fields (double quotes around
//! a field that holds a comma, `""` for a quote inside it), as `talus
//! analyze --csv` and Python's `csv` module write them. Spaces around
//! names and fields are trimmed; blank lines are skipped.

/// A CSV file read into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File name as given (for messages).
    pub path: String,
    /// Column names, from the header line.
    pub columns: Vec<String>,
    /// Data rows: (line number from 1, fields).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// A field as a number: empty, `nan` or `null` is NaN (a missing value,
/// which breaks a line); anything else must parse as a float.
pub fn parse_value(field: &str) -> Option<f64> {
    match field.trim() {
        "" | "nan" | "NaN" | "null" => Some(f64::NAN),
        v => v.parse().ok(),
    }
}

impl Table {
    /// Parses `text`, the contents of `path`.
    pub fn parse(path: &str, text: &str) -> Result<Table, String> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut columns: Option<Vec<String>> = None;
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| format!("{path}: {e}"))?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            // A line of spaces is one empty field: blank, skipped.
            if record.len() == 1 && record[0].is_empty() {
                continue;
            }
            let fields: Vec<String> = record.iter().map(str::to_string).collect();
            match &columns {
                None => columns = Some(fields),
                Some(c) if c.len() != fields.len() => {
                    return Err(format!(
                        "{path}:{line}: {} fields, but the header names {} columns",
                        fields.len(),
                        c.len()
                    ))
                }
                Some(_) => rows.push((line, fields)),
            }
        }
        let Some(columns) = columns else {
            return Err(format!("'{path}' is empty: a CSV file needs a header line"));
        };
        Ok(Table {
            path: path.to_string(),
            columns,
            rows,
        })
    }

    /// Reads and parses the file `path`.
    pub fn read(path: &str) -> Result<Table, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read the CSV file '{path}': {e}"))?;
        Table::parse(path, &text)
    }

    /// The index of column `name`; the error lists the columns.
    pub fn column(&self, name: &str) -> Result<usize, String> {
        self.columns.iter().position(|c| c == name).ok_or_else(|| {
            format!(
                "'{}' has no column '{name}'; its columns are: {}",
                self.path,
                self.columns.join(", ")
            )
        })
    }

    /// The (x, y) points of the rows whose `filters` columns hold the given
    /// values (all of them), in file order.
    pub fn points(
        &self,
        x: &str,
        y: &str,
        filters: &[(String, String)],
    ) -> Result<Vec<(f64, f64)>, String> {
        let (ix, iy) = (self.column(x)?, self.column(y)?);
        let tests = filters
            .iter()
            .map(|(c, v)| Ok((self.column(c)?, v.as_str())))
            .collect::<Result<Vec<_>, String>>()?;
        let mut out = Vec::new();
        for (line, fields) in &self.rows {
            if !tests.iter().all(|&(c, v)| fields[c] == v) {
                continue;
            }
            let num = |i: usize| {
                parse_value(&fields[i]).ok_or_else(|| {
                    format!(
                        "{}:{line}: column '{}' holds '{}', not a number",
                        self.path, self.columns[i], fields[i]
                    )
                })
            };
            out.push((num(ix)?, num(iy)?));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_values_and_filters() {
        let q = Table::parse("q.csv", "a,b,c\n1,\"b,c\",\"d\"\"e\"\n").expect("quoted");
        assert_eq!(q.rows, [(2, vec!["1".into(), "b,c".into(), "d\"e".into()])]);
        assert!(parse_value("").is_some_and(f64::is_nan));
        assert_eq!(parse_value(" 2.5e-1 "), Some(0.25));
        assert_eq!(parse_value("x"), None);
        let t = Table::parse(
            "t.csv",
            " m, a ,r\ngrit,1,0.5\n\n  \nglass,2,\ngrit,4,2e0\n",
        )
        .expect("table");
        assert_eq!(t.columns, ["m", "a", "r"]);
        assert_eq!(t.rows.len(), 3);
        // Line numbers count the blank lines.
        assert_eq!(t.rows[2].0, 6);
        let grit = [("m".to_string(), "grit".to_string())];
        assert_eq!(
            t.points("a", "r", &grit).expect("grit"),
            [(1.0, 0.5), (4.0, 2.0)]
        );
        let all = t.points("a", "r", &[]).expect("all");
        assert!(all[1].1.is_nan());
        let e = t.points("a", "q", &[]).unwrap_err();
        assert_eq!(e, "'t.csv' has no column 'q'; its columns are: m, a, r");
        let e = t.points("m", "a", &[]).unwrap_err();
        assert_eq!(e, "t.csv:2: column 'm' holds 'grit', not a number");
        let e = t.points("a", "r", &[("m".to_string(), "sand".to_string())]);
        assert_eq!(e, Ok(vec![]));
        let e = Table::parse("u.csv", "a,b\n1,2,3\n").unwrap_err();
        assert_eq!(e, "u.csv:2: 3 fields, but the header names 2 columns");
        assert!(Table::parse("e.csv", "\n\n").is_err());
    }
}
