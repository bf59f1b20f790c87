//! Escaping and number formatting: every string of the report goes through [`esc`], every
//! number through [`sig`] (or [`opt`]), so the HTML shows one style of number.

use std::fmt;

/// HTML-escapes `s` for text and attribute values (`& < > " '`). Cabin, mount, point and
/// source names are user input.
pub fn esc(s: &str) -> Escaped<'_> {
    Escaped(s)
}

pub struct Escaped<'a>(&'a str);

impl fmt::Display for Escaped<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut last = 0;
        for (i, c) in self.0.char_indices() {
            let rep = match c {
                '&' => "&amp;",
                '<' => "&lt;",
                '>' => "&gt;",
                '"' => "&quot;",
                '\'' => "&#39;",
                _ => continue,
            };
            f.write_str(&self.0[last..i])?;
            f.write_str(rep)?;
            last = i + c.len_utf8();
        }
        f.write_str(&self.0[last..])
    }
}

/// `x` to `digits` significant digits: fixed notation for 1e-3 ≤ |x| < 1e6, scientific
/// (`1.23e-5`) outside; `0` for zero. Trailing zeros are kept, so a column reads evenly.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        // Reports carry no NaN/∞ (analysis' invariant); say so rather than print garbage.
        return "—".into();
    }
    let digits = digits.max(1);
    let mag = x.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (digits as i32 - 1 - mag).max(0) as usize;
        let s = format!("{x:.decimals$}");
        // Rounding can carry into a new digit (9.9996 → "10.000"): one decimal fewer then.
        let carried = s
            .parse::<f64>()
            .is_ok_and(|r| r.abs() >= 10f64.powi(mag + 1));
        if carried && decimals > 0 {
            let d = decimals - 1;
            return format!("{x:.d$}");
        }
        s
    } else {
        let d = digits - 1;
        format!("{x:.d$e}")
    }
}

/// [`sig`] of an optional number; `—` for none.
pub fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "—".into(), |v| sig(v, digits))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(
            esc(r#"<script>alert("x") & 'y'</script>"#).to_string(),
            "&lt;script&gt;alert(&quot;x&quot;) &amp; &#39;y&#39;&lt;/script&gt;"
        );
        assert_eq!(esc("plain – ünïcode").to_string(), "plain – ünïcode");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(2.34567, 4), "2.346");
        assert_eq!(sig(0.012345, 3), "0.0123");
        assert_eq!(sig(1234.6, 4), "1235");
        assert_eq!(sig(123456.0, 3), "123456");
        assert_eq!(sig(1.5e-5, 3), "1.50e-5");
        assert_eq!(sig(2.5e7, 2), "2.5e7");
        assert_eq!(sig(-0.5, 2), "-0.50");
        assert_eq!(sig(9.9996, 4), "10.00");
        assert_eq!(sig(9.6, 4), "9.600");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(opt(None, 3), "—");
    }
}
