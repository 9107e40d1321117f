//! TEMPORARY stand-in.
pub fn format_number(_f: &str, v: f64) -> Result<String, String> {
    Ok(format!("{v}"))
}
pub fn format_g15(v: f64) -> String {
    format!("{v}")
}
pub fn format_g20(v: f64) -> String {
    format!("{v}")
}
