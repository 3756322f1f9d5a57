//! Material conversions a host needs to turn its own material settings into RADIANCE materials,
//! kept in the library so that every host converts alike.

use super::guard;
use super::status::FfiError;
use super::status::SolStatus;
use crate::scene::obj::transmissivity_from_transmittance;

/// Writes to `*out` the RADIANCE `glass` transmissivity that gives a pane the normal-incidence
/// visible transmittance `transmittance` a manufacturer quotes (clear glass, n = 1.52, RADIANCE's
/// conversion tn = (sqrt(0.8402528435 + 0.0072522239 T²) − 0.9166530661) / 0.0036261119 / T; a
/// 0.88 pane has transmissivity 0.958). Transmittance must be finite and in [0, T_max] where
/// T_max ≈ 0.9183 is the most such a pane transmits (transmissivity 1); otherwise
/// `SOL_STATUS_INVALID_ARGUMENT`.
///
/// # Safety
/// `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_glass_transmissivity(transmittance: f64, out: *mut f64) -> SolStatus {
    const F: &str = "sol_glass_transmissivity";
    guard(F, || {
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        if !(transmittance.is_finite() && transmittance >= 0.0) {
            return Err(FfiError::invalid(F, format!("transmittance {transmittance} must be finite and ≥ 0")));
        }
        let tn = transmissivity_from_transmittance(transmittance);
        if tn > 1.0 {
            return Err(FfiError::invalid(
                F,
                format!(
                    "transmittance {transmittance} exceeds what a clear pane (n = 1.52) can transmit (about 0.9183): transmissivity would be {tn:.4} > 1"
                ),
            ));
        }
        // SAFETY: checked non-NULL, writable by contract.
        unsafe { out.write(tn) };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::SOL_OK;

    #[test]
    fn converts_quoted_transmittance_and_refuses_the_impossible() {
        let mut tn = 0.0;
        assert_eq!(unsafe { sol_glass_transmissivity(0.88, &mut tn) }, SOL_OK);
        assert!((tn - 0.95842).abs() < 1e-4, "{tn}");
        assert_eq!(unsafe { sol_glass_transmissivity(0.0, &mut tn) }, SOL_OK);
        assert_eq!(tn, 0.0);
        for bad in [0.95, -0.1, f64::NAN] {
            assert_ne!(unsafe { sol_glass_transmissivity(bad, &mut tn) }, SOL_OK, "{bad}");
        }
    }
}
