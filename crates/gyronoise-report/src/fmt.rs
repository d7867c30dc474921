//! HTML number formatting and escaping, on the library's number formats
//! ([`gyronoise::fmt`]).

pub use gyronoise::fmt::{num, push_sci, sci, short};

/// Whether [`num`] writes `v` in scientific notation.
pub(crate) fn is_sci(v: f64) -> bool {
    v != 0.0 && v.is_finite() && !(-3..6).contains(&(v.abs().log10().floor() as i32))
}

/// `v` in scientific notation as HTML with `sig` significant digits, whatever its size.
pub(crate) fn sci_forced_html(v: f64, sig: usize) -> String {
    if !v.is_finite() || v == 0.0 || is_sci(v) {
        return sci_html(v, sig);
    }
    let s = sci(v, sig.max(1));
    let (m, e) = s
        .split_once('e')
        .expect("scientific format has an exponent");
    let e = e
        .strip_prefix('-')
        .map_or(e.to_string(), |e| format!("−{e}"));
    format!("{}×10<sup>{e}</sup>", m.replace('-', "−"))
}

/// Like [`num`] but an en dash for `None` or a non-finite value.
pub(crate) fn opt(v: Option<f64>, sig: usize) -> String {
    match v {
        Some(v) if v.is_finite() => num(v, sig),
        _ => "–".into(),
    }
}

/// Scientific notation as HTML: `1.23×10<sup>−4</sup>`, plain for 1e-3 ..< 1e6.
pub(crate) fn sci_html(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return esc(&format!("{v}"));
    }
    html_number(&num(v, sig))
}

/// Like [`sci_html`] without trailing zeros (see [`short`]): `4.74×10<sup>14</sup>`.
pub(crate) fn short_html(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return esc(&format!("{v}"));
    }
    html_number(&short(v, sig))
}

/// A number as [`num`] writes it, in HTML: superscript exponent, true minus signs.
fn html_number(s: &str) -> String {
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let exp = exp.trim_start_matches('+');
            let exp = exp
                .strip_prefix('-')
                .map_or(exp.to_string(), |e| format!("−{e}"));
            let mantissa = mantissa.replace('-', "−");
            format!("{mantissa}×10<sup>{exp}</sup>")
        }
        None => s.replace('-', "−"),
    }
}

/// Escapes text for HTML element content and double-quoted attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(sci_html(-0.000123456, 3), "−1.23×10<sup>−4</sup>");
        assert_eq!(sci_html(2.5e7, 2), "2.5×10<sup>7</sup>");
        assert_eq!(short_html(4.74e14, 6), "4.74×10<sup>14</sup>");
        assert_eq!(opt(None, 3), "–");
        assert_eq!(sci_forced_html(0.0011, 2), "1.1×10<sup>−3</sup>");
        assert_eq!(sci_forced_html(2.5e-7, 2), "2.5×10<sup>−7</sup>");
        assert_eq!(opt(Some(f64::NAN), 3), "–");
    }

    #[test]
    fn escaping() {
        assert_eq!(
            esc(r#"<b a="x">'&'</b>"#),
            "&lt;b a=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/b&gt;"
        );
    }
}
