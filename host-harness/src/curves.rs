//! Curve helpers at the harness boundary: degree of curve ↔ radius, balancing cant,
//! cant deficiency, unbalanced lateral acceleration. SI in and out unless named.
//!
//! Degree of curve uses the **chord** definition (the US "railroad" definition,
//! datasheet §7, studies.md S1): D = 2·asin(50 ft / R) in degrees.

/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;
const FT: f64 = 0.3048;

/// Radius [m] of a curve of `d_deg` degrees (chord definition).
pub fn radius_from_degree(d_deg: f64) -> Result<f64, String> {
    if !(d_deg.is_finite() && d_deg > 0.0 && d_deg < 180.0) {
        return Err(format!(
            "degree of curve must be in (0, 180) deg, got {d_deg}"
        ));
    }
    Ok(50.0 * FT / (d_deg.to_radians() / 2.0).sin())
}

/// Degree of curve (chord definition) [deg] of radius `r` [m].
pub fn degree_from_radius(r: f64) -> Result<f64, String> {
    let r = r.abs();
    if !(r.is_finite() && r > 50.0 * FT) {
        return Err(format!(
            "radius must exceed 50 ft for a chord degree of curve, got {r} m"
        ));
    }
    Ok(2.0 * (50.0 * FT / r).asin().to_degrees())
}

/// Cant height [m] that balances speed `v` [m/s] on radius `r` [m] with rail-centre
/// distance `e` [m]: tan φ = v²/(g·R), h = e·sin φ.
pub fn balancing_cant(v: f64, r: f64, e: f64) -> f64 {
    e * (v * v / (G * r.abs())).atan().sin()
}

/// Cant deficiency [m] (positive = under-canted): the balancing cant minus the actual.
pub fn cant_deficiency(v: f64, r: f64, h: f64, e: f64) -> f64 {
    balancing_cant(v, r, e) - h
}

/// Unbalanced lateral acceleration in the track plane [m/s²]:
/// a = (v²/R)·cos φ − g·sin φ with sin φ = h/e.
pub fn unbalanced_acceleration(v: f64, r: f64, h: f64, e: f64) -> f64 {
    let s = (h / e).clamp(-1.0, 1.0);
    let c = (1.0 - s * s).sqrt();
    v * v / r.abs() * c - G * s
}

/// 49 CFR 213.57: Vmax [mph] = √((Ea + Eu)/(0.0007·D)), Ea and Eu in inches, D in degrees.
pub fn cfr_max_speed_mph(ea_in: f64, eu_in: f64, d_deg: f64) -> f64 {
    ((ea_in + eu_in) / (0.0007 * d_deg)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degree_of_curve_round_trip() {
        // 1° chord: R = 50/sin(0.5°) ft = 5729.65 ft = 1746.40 m (datasheet §7 [derived]).
        let r = radius_from_degree(1.0).unwrap();
        assert!((r - 1746.40).abs() < 0.01, "{r}");
        for d in [0.5, 2.5, 5.0, 10.0] {
            let back = degree_from_radius(radius_from_degree(d).unwrap()).unwrap();
            assert!((back - d).abs() < 1e-12);
        }
        assert!(radius_from_degree(0.0).is_err());
        assert!(radius_from_degree(f64::NAN).is_err());
    }

    #[test]
    fn studies_s3_unbalanced_acceleration() {
        // studies.md S3 table: every case A–E has τ = 0.40 m/s², F has τ = 0 (e = 1.5 m).
        // The table's τ is rounded to 0.01; the small-angle form v²/R − g·h/e gives the same.
        let cases = [
            (300.0, 60.0, 0.080, 0.40),
            (400.0, 80.0, 0.128, 0.40),
            (600.0, 100.0, 0.136, 0.40),
            (900.0, 120.0, 0.128, 0.40),
            (1500.0, 120.0, 0.052, 0.40),
            (3000.0, 120.0, 0.056, 0.0),
        ];
        for (r, kmh, h, tau) in cases {
            let a = unbalanced_acceleration(kmh / 3.6, r, h, 1.5);
            assert!((a - tau).abs() < 0.015, "R={r}: {a}");
        }
    }

    #[test]
    fn cfr_appendix_a_example() {
        // 49 CFR 213 App. A: 1°00′ curve, 0 in elevation, 3 in unbalance → 65 mph.
        assert!((cfr_max_speed_mph(0.0, 3.0, 1.0) - 65.0).abs() < 0.6);
    }

    #[test]
    fn balanced_means_zero_deficiency() {
        let (v, r, e) = (50.0 * 0.3048, radius_from_degree(5.0).unwrap(), 1.5);
        let h = balancing_cant(v, r, e);
        assert!(cant_deficiency(v, r, h, e).abs() < 1e-15);
        assert!(unbalanced_acceleration(v, r, h, e).abs() < 1e-12);
    }
}
