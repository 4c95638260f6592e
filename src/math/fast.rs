//! Elementary functions as plain arithmetic, without branches or library calls, so that a loop
//! over sixteen lanes that calls them vectorises, and every machine gets the same bits.

/// log₂ x for finite x ≥ `f32::MIN_POSITIVE`: the exponent from the bits, the mantissa
/// brought into [√½, √2) and its logarithm by the series of atanh (relative error near 1e-7).
#[inline(always)]
fn log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xFF) as i32 - 127;
    let m = f32::from_bits((bits & 0x007F_FFFF) | 0x3F80_0000);
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = if big { e + 1 } else { e };
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    // 2/ln 2 · (t + t³/3 + t⁵/5 + t⁷/7 + t⁹/9); |t| < 0.172, so the next term is below 1e-9.
    const C: f32 = 2.0 * std::f32::consts::LOG2_E;
    let series = t * (C + t2 * (C / 3.0 + t2 * (C / 5.0 + t2 * (C / 7.0 + t2 * (C / 9.0)))));
    e as f32 + series
}

/// 2^y for y in [-126, 127]: the nearest integer k to y as the exponent bits, 2^(y − k) by
/// its Taylor polynomial (|y − k| ≤ ½, so the error is near 1e-7 relative).
#[inline(always)]
fn exp2(y: f32) -> f32 {
    let y = y.clamp(-126.0, 127.0);
    let k = y as i32; // toward zero
    let f = y - k as f32; // in (-1, 1)
    let (k, f) = if f > 0.5 {
        (k + 1, f - 1.0)
    } else if f < -0.5 {
        (k - 1, f + 1.0)
    } else {
        (k, f)
    };
    // The coefficients (ln 2)^n / n!.
    let p = 1.0
        + f * (std::f32::consts::LN_2
            + f * (0.240_226_5
                + f * (5.550_411e-2
                    + f * (9.618_129e-3
                        + f * (1.333_355_8e-3 + f * (1.540_353e-4 + f * 1.525_273_4e-5))))));
    let k = k.clamp(-126, 127);
    p * f32::from_bits(((k + 127) as u32) << 23)
}

/// x^s for x ≥ 0 and s ≥ 0, as exp₂(s · log₂ x): relative error below 2e-6 + 1e-7 · |s log₂ x|
/// (the rounding of s · log₂ x itself; the value is tiny where that term counts); 0^s is 0
/// and x⁰ is 1, as `powf` gives them.
/// (For x a little above 1, as a dot product of unit vectors can be, slightly above 1.)
#[inline(always)]
pub fn pow(x: f32, s: f32) -> f32 {
    let v = exp2(s * log2(x.max(f32::MIN_POSITIVE)));
    if s == 0.0 {
        1.0
    } else if x < f32::MIN_POSITIVE {
        0.0
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against f64's powf over the ranges the BRDFs use (x in [0, 1], exponents from 0 to
    /// 10⁴): within the documented relative error, or 1e-30 absolute where the value is that
    /// small.
    #[test]
    fn pow_is_accurate() {
        for s in [0.0f32, 0.5, 1.0, 2.0, 7.3, 30.0, 100.0, 1000.0, 10_000.0] {
            for k in 0..=20_000 {
                let x = k as f32 / 20_000.0;
                let got = f64::from(pow(x, s));
                let want = f64::from(x).powf(f64::from(s));
                let y = if x > 0.0 {
                    (f64::from(s) * f64::from(x).log2()).abs()
                } else {
                    0.0
                };
                assert!(
                    (got - want).abs() <= (2e-6 + 1e-7 * y) * want + 1e-30,
                    "{x}^{s}: {got} vs {want}"
                );
            }
        }
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(0.0, 3.0), 0.0);
        assert_eq!(pow(1.0, 50.0), 1.0);
        assert!((pow(1.000_000_1, 30.0) - 1.000_003).abs() < 1e-6);
    }

    #[test]
    fn log2_and_exp2_are_accurate() {
        for k in 1..10_000 {
            let x = k as f32 / 997.0;
            let l = f64::from(log2(x));
            // Within about one unit in the last place of the result.
            let tol = 2e-7 + 1.2e-7 * l.abs();
            assert!((l - f64::from(x).log2()).abs() < tol, "log2 {x}: {l}");
            let y = k as f32 / 100.0 - 50.0;
            let e = f64::from(exp2(y));
            let want = 2f64.powf(f64::from(y));
            assert!((e - want).abs() < 3e-7 * want, "exp2 {y}: {e}");
        }
    }
}
