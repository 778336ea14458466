//! Numbers as the GPU holds them: whether an f64 of the user's survives the conversion to f32,
//! the ranges colours and coordinates keep to so that the lighting equation stays finite in f32,
//! a normalization that cannot overflow, and numbers written for messages. The scene's limits
//! (`scene::limits`) and the MTL reader (`mesh::obj`) check their values with these.

use glam::DVec3;

/// The largest colour, coefficient or intensity, and the largest value the lighting equation may
/// add up to.
pub const MAX_RADIANCE: f64 = 1e30;
/// The largest coordinate or length, and the farthest any object may reach from the origin.
pub const MAX_EXTENT: f64 = 1e15;

/// The smallest normal f32, as f64.
pub const F32_MIN: f64 = f32::MIN_POSITIVE as f64;
/// The largest f32, as f64.
pub const F32_MAX: f64 = f32::MAX as f64;

/// A number for a message, to 3 significant digits when it is very large or small: `1e39`,
/// `1.15e12`, `0.25`, `-3`.
pub fn show(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        let s = format!("{v:.2e}");
        match s.split_once('e') {
            Some((mantissa, exponent)) if mantissa.contains('.') => {
                let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
                format!("{mantissa}e{exponent}")
            }
            _ => s,
        }
    } else {
        format!("{v}")
    }
}

/// `v` is finite and survives the conversion to f32: 0, or a magnitude from 1.2e-38 to 3.4e38.
pub fn number(v: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{v} is not allowed here: numbers must be finite"));
    }
    if v.abs() > F32_MAX {
        return Err(format!(
            "{} is beyond f32, the precision the GPU computes in (at most ±3.4e38)",
            show(v)
        ));
    }
    if v != 0.0 && v.abs() < F32_MIN {
        return Err(format!(
            "{} is too small for f32, the precision the GPU computes in (write 0, or a magnitude of at least 1.2e-38)",
            show(v)
        ));
    }
    Ok(())
}

/// A [`number`] ≥ 0.
pub fn non_negative(v: f64) -> Result<(), String> {
    number(v)?;
    if v < 0.0 {
        return Err(format!("must not be negative (got {})", show(v)));
    }
    Ok(())
}

/// A [`number`] > 0.
pub fn positive(v: f64) -> Result<(), String> {
    number(v)?;
    if v <= 0.0 {
        return Err(format!("must be greater than 0 (got {})", show(v)));
    }
    Ok(())
}

/// A colour channel, coefficient or intensity: 0 to [`MAX_RADIANCE`].
pub fn colour(v: f64) -> Result<(), String> {
    non_negative(v)?;
    if v > MAX_RADIANCE {
        return Err(format!(
            "{} is too large: colours, coefficients and intensities are at most 1e30 (so that the lighting equation stays finite in f32)",
            show(v)
        ));
    }
    Ok(())
}

/// A coordinate: within ±[`MAX_EXTENT`].
pub fn coordinate(v: f64) -> Result<(), String> {
    number(v)?;
    if v.abs() > MAX_EXTENT {
        return Err(format!(
            "{} is too far out: coordinates are within ±1e15 (so that distances stay finite in f32)",
            show(v)
        ));
    }
    Ok(())
}

/// A length: greater than 0, at most [`MAX_EXTENT`].
pub fn length(v: f64) -> Result<(), String> {
    positive(v)?;
    if v > MAX_EXTENT {
        return Err(format!(
            "{} is too large: lengths are at most 1e15 (so that distances stay finite in f32)",
            show(v)
        ));
    }
    Ok(())
}

/// Any finite f64 (a direction's components, normalized before they are converted to f32).
pub fn finite(v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("{v} is not allowed here: numbers must be finite"))
    }
}

/// `v` scaled to unit length, computed without overflow or underflow (`DVec3::normalize` squares
/// the components: a vector of length 1e300 would become 0); `None` for a zero or non-finite
/// vector.
pub fn unit(v: DVec3) -> Option<DVec3> {
    let largest = v.abs().max_element();
    if !(largest > 0.0 && largest.is_finite()) {
        return None;
    }
    let scaled = v / largest;
    Some(scaled / scaled.length())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well_in_messages() {
        assert_eq!(show(1e39), "1e39");
        assert_eq!(show(1.0000000000000001e-40), "1e-40");
        assert_eq!(show(1.1459155902616465e12), "1.15e12");
        assert_eq!(show(-3.0), "-3");
        assert_eq!(show(0.25), "0.25");
    }

    #[test]
    fn f32_limits() {
        assert!(number(3.4e38).is_ok() && number(3.5e38).is_err());
        assert!(number(1.2e-38).is_ok() && number(1.1e-38).is_err() && number(0.0).is_ok());
        assert!(number(-1e-39).is_err() && number(f64::NAN).is_err());
        assert_eq!(unit(DVec3::new(0.0, 0.0, -1e300)), Some(DVec3::NEG_Z));
        assert_eq!(unit(DVec3::new(1e-310, 0.0, 0.0)), Some(DVec3::X));
        assert_eq!(unit(DVec3::ZERO), None);
    }
}
