//! Parsers for comma-separated numeric arguments; NaN and infinities are refused.

/// Parses exactly `N` comma-separated finite numbers, e.g. "1.5,-0.2".
pub fn numbers<const N: usize>(text: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, got {} in '{text}'",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (slot, part) in out.iter_mut().zip(&parts) {
        let v: f64 = part
            .parse()
            .map_err(|_| format!("'{part}' is not a number"))?;
        if !v.is_finite() {
            return Err(format!("'{part}' is not a finite number"));
        }
        *slot = v;
    }
    Ok(out)
}

/// "X,Y".
pub fn pair(text: &str) -> Result<[f64; 2], String> {
    numbers::<2>(text)
}

/// "X,Y,PHI".
pub fn triple(text: &str) -> Result<[f64; 3], String> {
    numbers::<3>(text)
}

/// A single finite, strictly positive number.
pub fn positive(text: &str) -> Result<f64, String> {
    let [v] = numbers::<1>(text)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("'{text}' must be positive"))
    }
}

/// A single finite number ≥ 0.
pub fn non_negative(text: &str) -> Result<f64, String> {
    let [v] = numbers::<1>(text)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("'{text}' must be at least 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        assert_eq!(pair("1, -2.5"), Ok([1.0, -2.5]));
        assert!(pair("1").is_err());
        assert!(triple("1,2,nan").unwrap_err().contains("finite"));
        assert!(pair("a,2").unwrap_err().contains("not a number"));
        assert!(positive("0").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(non_negative("-0.1").is_err());
    }
}
