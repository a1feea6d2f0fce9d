//! How the figures and tables write numbers.

/// A tick's label: plain for 0.01 … 10⁴, else `2.5e-7` (`1e-8`, not `1.0e-8`).
pub fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&v.abs()) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}").replace(".0e", "e")
    }
}

/// A number for a table: `0` for zero, else 4 decimals and an exponent (`1.2345e3`).
pub fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.4e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_short() {
        assert_eq!(tick(2.5e-6), "2.5e-6");
        assert_eq!(tick(1e-8), "1e-8");
        assert_eq!(tick(0.075), "0.075");
        assert_eq!(tick(20.0), "20");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(1234.5), "1.2345e3");
    }
}
