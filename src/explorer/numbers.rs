//! The explorer's number formats, shared by its state (the knobs' texts) and its drawing.

/// "0" for zero and Rust's own text for NaN and ±∞, the cases every number format here
/// shares; `None` for any other value.
pub fn special(v: f64) -> Option<String> {
    if v == 0.0 {
        Some("0".into())
    } else if !v.is_finite() {
        Some(format!("{v}"))
    } else {
        None
    }
}

/// A number in few characters: plain when moderate, else scientific.
pub fn num(v: f64) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.3e}")
    }
}
