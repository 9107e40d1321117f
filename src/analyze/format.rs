//! Number and record formatting shared by the reports of `talus analyze`:
//! JSON objects, CSV fields and numbers for reading.

/// A JSON number: shortest round-trip scientific notation; `null` for NaN
/// and infinities, which JSON lacks.
pub fn json_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".to_string()
    }
}

/// A JSON string literal.
pub fn json_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON array of already formatted values.
pub fn json_array(items: impl IntoIterator<Item = String>) -> String {
    format!("[{}]", items.into_iter().collect::<Vec<_>>().join(", "))
}

/// A JSON object built field by field, in order.
#[derive(Debug, Default)]
pub struct JsonObject {
    fields: Vec<String>,
}

impl JsonObject {
    /// An empty object.
    pub fn new() -> Self {
        JsonObject::default()
    }

    /// Adds `"key": value` with `value` already formatted as JSON.
    pub fn raw(mut self, key: &str, value: String) -> Self {
        self.fields.push(format!("{}: {value}", json_str(key)));
        self
    }

    /// Adds a number.
    pub fn num(self, key: &str, v: f64) -> Self {
        self.raw(key, json_num(v))
    }

    /// Adds an integer.
    pub fn int(self, key: &str, v: impl std::fmt::Display) -> Self {
        self.raw(key, v.to_string())
    }

    /// Adds a string.
    pub fn str(self, key: &str, v: &str) -> Self {
        self.raw(key, json_str(v))
    }

    /// The object.
    pub fn finish(self) -> String {
        format!("{{{}}}", self.fields.join(", "))
    }
}

/// A CSV number: as [`json_num`], empty for NaN and infinities.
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
    fn numbers_and_objects() {
        assert_eq!(json_num(0.195), "1.95e-1");
        assert_eq!(json_num(f64::NAN), "null");
        assert_eq!(csv_num(f64::INFINITY), "");
        assert_eq!(text_num(0.19499999999999998), "0.195");
        assert_eq!(text_num(123.456789), "123.457");
        assert_eq!(text_num(2.5e-7), "2.50000e-7");
        assert_eq!(text_num(0.0), "0");
        assert_eq!(json_str("a\"b\\\n"), "\"a\\\"b\\\\\\u000a\"");
        let o = JsonObject::new()
            .num("x", 1.0)
            .int("n", 3)
            .str("s", "g")
            .raw("a", json_array([json_num(0.5)]))
            .finish();
        assert_eq!(o, "{\"x\": 1e0, \"n\": 3, \"s\": \"g\", \"a\": [5e-1]}");
    }
}
