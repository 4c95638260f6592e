//! Number parsing for the scene format: decimal integers and floats with an optional sign,
//! such as `+2`, `.5`, `-1e-3`. Floats take a fast exact path for the common short forms and fall
//! back to the standard library's correctly rounded parser otherwise.

/// Why a token is not an acceptable number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumError {
    /// It is not a number at all.
    NotANumber,
    /// It is not a whole number.
    NotAnInteger,
    /// `nan`, `inf` and the like.
    NonFinite,
    /// A finite decimal whose value does not fit.
    OutOfRange,
}

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a decimal float to the nearest `f32`.
pub fn parse_f32(s: &[u8]) -> Result<f32, NumError> {
    if let Some(v) = fast_f32(s) {
        return Ok(v);
    }
    slow_f32(s)
}

/// Clinger's fast path: a mantissa below 2^53 and a power of ten up to 22 give an exactly
/// rounded `f64` with one operation. Rounding that `f64` to `f32` is then exact unless it sits
/// on an `f32` rounding boundary, which is left to the slow path.
#[inline]
fn fast_f32(s: &[u8]) -> Option<f32> {
    let (neg, mut i) = match s.first()? {
        b'-' => (true, 1),
        b'+' => (false, 1),
        _ => (false, 0),
    };
    let mut mant: u64 = 0;
    let mut digits = 0u32;
    let mut exp: i32 = 0;
    let mut any = false;
    while i < s.len() && s[i].is_ascii_digit() {
        mant = mant.wrapping_mul(10).wrapping_add(u64::from(s[i] - b'0'));
        digits += 1;
        any = true;
        i += 1;
    }
    if i < s.len() && s[i] == b'.' {
        i += 1;
        while i < s.len() && s[i].is_ascii_digit() {
            mant = mant.wrapping_mul(10).wrapping_add(u64::from(s[i] - b'0'));
            digits += 1;
            exp -= 1;
            any = true;
            i += 1;
        }
    }
    // Past 15 digits the mantissa may have wrapped; it is not used then.
    if !any || digits > 15 {
        return None;
    }
    if i < s.len() {
        if s[i] != b'e' && s[i] != b'E' {
            return None;
        }
        i += 1;
        let eneg = match s.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i32 = 0;
        while i < s.len() && s[i].is_ascii_digit() && e < 1000 {
            e = e * 10 + i32::from(s[i] - b'0');
            i += 1;
        }
        if i == start || i != s.len() {
            return None;
        }
        exp += if eneg { -e } else { e };
    }
    if !(-22..=22).contains(&exp) {
        return None;
    }
    let m = mant as f64;
    let v = if exp >= 0 {
        m * POW10[exp as usize]
    } else {
        m / POW10[(-exp) as usize]
    };
    // An f64 whose low 29 bits are exactly the half-way pattern could round differently from
    // the true decimal; let the slow path decide those.
    if v.to_bits() & 0x1FFF_FFFF == 0x1000_0000 {
        return None;
    }
    let f = v as f32;
    if !f.is_finite() {
        return None;
    }
    Some(if neg { -f } else { f })
}

fn slow_f32(s: &[u8]) -> Result<f32, NumError> {
    let text = std::str::from_utf8(s).map_err(|_| NumError::NotANumber)?;
    let body = text.trim_start_matches(['+', '-']);
    if body.eq_ignore_ascii_case("nan")
        || body.eq_ignore_ascii_case("inf")
        || body.eq_ignore_ascii_case("infinity")
    {
        return Err(NumError::NonFinite);
    }
    // The standard parser also accepts those words; only digits, a point, signs and exponents
    // are numbers here.
    if !body
        .bytes()
        .all(|b| b.is_ascii_digit() || b".eE+-".contains(&b))
    {
        return Err(NumError::NotANumber);
    }
    let v: f32 = text.parse().map_err(|_| NumError::NotANumber)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(NumError::OutOfRange)
    }
}

/// Parses a decimal integer with an optional sign.
pub fn parse_int(s: &[u8]) -> Result<i64, NumError> {
    let (neg, digits) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    if digits.is_empty() {
        return Err(NumError::NotAnInteger);
    }
    // Up to 18 digits cannot overflow an i64: one pass, no checked arithmetic.
    let mut v: i64 = 0;
    for (k, &d) in digits.iter().enumerate() {
        let digit = d.wrapping_sub(b'0');
        if digit > 9 {
            return Err(NumError::NotAnInteger);
        }
        if k == 18 {
            return parse_long(digits, neg);
        }
        v = v * 10 + i64::from(digit);
    }
    Ok(if neg { -v } else { v })
}

/// The careful path for integers of 19 digits or more.
fn parse_long(digits: &[u8], neg: bool) -> Result<i64, NumError> {
    if !digits.iter().all(u8::is_ascii_digit) {
        return Err(NumError::NotAnInteger);
    }
    let mut v: i64 = 0;
    for &d in digits {
        v = v
            .checked_mul(10)
            .and_then(|v| v.checked_add(i64::from(d - b'0')))
            .ok_or(NumError::OutOfRange)?;
    }
    Ok(if neg { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_agrees_with_std_on_many_decimals() {
        let mut n = 0u64;
        for a in -2000i64..2000 {
            for scale in [1.0f64, 0.001, 0.37, 1234.5678, 1e-7] {
                let s = format!("{}", a as f64 * scale);
                let expect: f32 = s.parse().unwrap();
                assert_eq!(parse_f32(s.as_bytes()), Ok(expect), "{s}");
                n += 1;
            }
        }
        for s in [
            "0",
            "+2",
            ".5",
            "-0.0",
            "1.",
            "1e3",
            "1E-3",
            "-2.5e+2",
            "0.1",
            "3.4028235e38",
        ] {
            let expect: f32 = s.parse().unwrap();
            assert_eq!(
                parse_f32(s.as_bytes()).unwrap().to_bits(),
                expect.to_bits(),
                "{s}"
            );
        }
        assert!(n > 0);
    }

    #[test]
    fn long_and_extreme_decimals_use_the_exact_parser() {
        for s in [
            "0.1000000000000000055511151231257827",
            "1e-40",
            "123456789012345678901234567890",
            "7.0000005",
        ] {
            let expect: f32 = s.parse().unwrap();
            assert_eq!(parse_f32(s.as_bytes()), Ok(expect), "{s}");
        }
    }

    #[test]
    fn rejects_non_numbers_and_non_finite() {
        for s in ["", "-", ".", "x", "1x", "1..2", "e5", "1e", "0x10", "--1"] {
            assert!(parse_f32(s.as_bytes()).is_err(), "{s}");
        }
        assert_eq!(parse_f32(b"nan"), Err(NumError::NonFinite));
        assert_eq!(parse_f32(b"-inf"), Err(NumError::NonFinite));
        assert_eq!(parse_f32(b"Infinity"), Err(NumError::NonFinite));
        assert_eq!(parse_f32(b"1e39"), Err(NumError::OutOfRange));
    }

    #[test]
    fn integers() {
        assert_eq!(parse_int(b"+2"), Ok(2));
        assert_eq!(parse_int(b"-17"), Ok(-17));
        assert_eq!(parse_int(b"1.0"), Err(NumError::NotAnInteger));
        assert_eq!(parse_int(b""), Err(NumError::NotAnInteger));
        assert_eq!(
            parse_int(b"99999999999999999999"),
            Err(NumError::OutOfRange)
        );
    }
}
