//! Numbers as every front end prints them (the CLI's tables, the HTML report, the Python
//! package's reprs): a compact general format with a given number of significant
//! digits, and a fast scientific formatter that writes exactly `std`'s bytes, tested
//! against `std` (its reference) here.

/// A number in a compact general format with `sig` significant digits: fixed notation
/// for magnitudes 1e-3 ..< 1e6, else scientific (`1.23e-4`).
pub fn num(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        let decimals = (sig as i32 - 1 - e).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        sci(v, sig.max(1))
    }
}

/// `v` as `format!("{v:.prec$e}")` with `prec = sig - 1` (`1.005928e0` for `sig = 7`),
/// the same bytes, about three times faster: the shortest round-trip digits (Ryū,
/// the `ryu` crate) rounded to `sig` digits. That is the correctly rounded result
/// except where an `sig + 1`-digit midpoint (`…5`) could lie between the shortest
/// digits and the exact binary value; it cannot when the shortest form has more than
/// `sig + 1` digits (the midpoint, shorter and inside the rounding interval, would be
/// the shortest form) nor when it has `sig + 1` digits not ending in 5 (a midpoint of
/// the same length and closer to the value would be chosen instead). The one
/// remaining case, `sig + 1` digits ending in 5, and zero, subnormal and non-finite
/// values and `sig` above 15, go to `std`'s exact formatting. A shortest form of at most `sig`
/// digits is padded with zeros: the value is within half an ulp (1.1e-16 relative) of
/// it, less than half a unit in the `sig`-th digit (5e-16 relative at `sig = 15`).
/// Tested against `std`.
pub fn sci(v: f64, sig: usize) -> String {
    let mut out = String::with_capacity(16);
    push_sci(&mut out, v, sig);
    out
}

/// [`sci`], appended to `out`.
pub fn push_sci(out: &mut String, v: f64, sig: usize) {
    use std::fmt::Write;
    let std_fmt = |out: &mut String| {
        write!(out, "{v:.prec$e}", prec = sig.saturating_sub(1)).expect("write to String");
    };
    if !v.is_normal() || !(1..=15).contains(&sig) {
        return std_fmt(out);
    }
    let mut buf = ryu::Buffer::new();
    let r = buf.format_finite(v).as_bytes();
    // One pass over Ryu's output (`-`, digits with at most one `.`, then `e` and a
    // signed exponent): the significant digits without leading or trailing zeros, the
    // position of the first in the digit string, the length of the integer part.
    let mut digits = [0u8; 24];
    let (mut n, mut seen, mut first, mut int_len) = (0usize, 0i32, None::<i32>, None::<i32>);
    let (mut exp, mut exp_neg, mut in_exp) = (0i32, false, false);
    for &c in r {
        match c {
            b'0'..=b'9' if in_exp => exp = exp * 10 + i32::from(c - b'0'),
            b'0'..=b'9' => {
                let d = c - b'0';
                if first.is_some() || d != 0 {
                    first.get_or_insert(seen);
                    if n < digits.len() {
                        digits[n] = d;
                        n += 1;
                    }
                }
                seen += 1;
            }
            b'.' => int_len = Some(seen),
            b'e' | b'E' => {
                int_len.get_or_insert(seen);
                in_exp = true;
            }
            b'-' if in_exp => exp_neg = true,
            _ => {}
        }
    }
    let Some(first) = first else {
        return std_fmt(out);
    };
    while n > 0 && digits[n - 1] == 0 {
        n -= 1;
    }
    if n == sig + 1 && digits[sig] == 5 {
        return std_fmt(out);
    }
    let exp = if exp_neg { -exp } else { exp };
    let mut e10 = exp + int_len.unwrap_or(seen) - 1 - first;
    let mut d = [0u8; 16];
    d[..n.min(sig)].copy_from_slice(&digits[..n.min(sig)]);
    if n > sig && digits[sig] >= 5 {
        // Round up, carrying through nines.
        let mut i = sig;
        loop {
            if i == 0 {
                // All nines: 10.00… → 1.00… and one more in the exponent.
                d[0] = 1;
                e10 += 1;
                break;
            }
            i -= 1;
            if d[i] == 9 {
                d[i] = 0;
            } else {
                d[i] += 1;
                break;
            }
        }
    }
    let mut o = [0u8; 32];
    let mut k = 0;
    let mut put = |b: u8| {
        o[k] = b;
        k += 1;
    };
    if v < 0.0 {
        put(b'-');
    }
    put(b'0' + d[0]);
    if sig > 1 {
        put(b'.');
        for &x in &d[1..sig] {
            put(b'0' + x);
        }
    }
    put(b'e');
    if e10 < 0 {
        put(b'-');
    }
    let e = e10.unsigned_abs();
    if e >= 100 {
        put(b'0' + (e / 100) as u8);
    }
    if e >= 10 {
        put(b'0' + (e / 10 % 10) as u8);
    }
    put(b'0' + (e % 10) as u8);
    out.push_str(std::str::from_utf8(&o[..k]).expect("ASCII digits"));
}

/// Like [`num`] without trailing zeros: `0.35`, `1`, not `0.3500`, `1.000` (for
/// values as the user typed them, such as currents and intensities).
pub fn short(v: f64, sig: usize) -> String {
    let s = num(v, sig);
    let trim = |m: &str| -> String {
        if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            m.to_string()
        }
    };
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim(m)),
        None => trim(&s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast scientific formatter gives std's bytes: random bit patterns, the
    /// midpoints it hands to std, carries, integers, powers of ten, subnormals.
    #[test]
    fn sci_is_std_exactly() {
        let mut vals: Vec<f64> = vec![
            1.0,
            -1.0,
            9.9999995,
            9.99999949,
            0.1,
            1e-7,
            123456.0,
            1e22,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            2.5,
            0.15,
            1.0000005,
            1.2345675e-3,
            999999.95,
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
        ];
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            vals.push(f64::from_bits(x));
            // Decimal midpoints at 7 and 8 digits, and their neighbours.
            let m = (x % 100_000_000) as f64 + 0.5;
            let e = ((x >> 40) % 40) as i32 - 20;
            let v = m * 10f64.powi(e);
            vals.extend([v, v.next_up(), v.next_down(), (x % 1_000_000_000) as f64]);
        }
        for v in vals {
            for sig in [1usize, 4, 7, 15, 16] {
                let want = format!("{v:.prec$e}", prec = sig - 1);
                assert_eq!(sci(v, sig), want, "{v:e} sig {sig}");
            }
        }
    }

    #[test]
    fn numbers() {
        assert_eq!(num(14.13291, 6), "14.1329");
        assert_eq!(num(0.000123456, 3), "1.23e-4");
        assert_eq!(short(0.35, 4), "0.35");
        assert_eq!(short(1.0, 4), "1");
        assert_eq!(short(1200.0, 4), "1200");
        assert_eq!(short(2208000.0, 6), "2.208e6");
    }
}
