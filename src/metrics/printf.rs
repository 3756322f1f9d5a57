//! C `printf("%.Nf")` formatting, for output lines identical to evalglare's.

/// `%.{prec}f` as glibc prints it (`nan`, `-nan`, `inf`, `-inf` for non-finite values).
pub fn c_fixed(x: f64, prec: usize) -> String {
    if x.is_nan() {
        return if x.is_sign_negative() { "-nan".into() } else { "nan".into() };
    }
    if x.is_infinite() {
        return if x < 0.0 { "-inf".into() } else { "inf".into() };
    }
    format!("{x:.prec$}")
}

/// `%f`.
pub fn c_f(x: f64) -> String {
    c_fixed(x, 6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn like_glibc() {
        assert_eq!(c_f(0.5), "0.500000");
        assert_eq!(c_f(-0.0), "-0.000000");
        assert_eq!(c_f(1234.5678915), "1234.567892");
        assert_eq!(c_f(f64::NAN), "nan");
        assert_eq!(c_f(f64::NEG_INFINITY), "-inf");
        assert_eq!(c_fixed(0.04443734591, 10), "0.0444373459");
        // exact binary ties round to even, as glibc does
        assert_eq!(c_fixed(0.125, 2), "0.12");
        assert_eq!(c_fixed(2.5, 0), "2");
    }
}
