//! Engineering units at the boundary. A scenario value is either a bare number (SI) or a
//! string "number unit" ("100 km/h", "0.32 in", "50 ft/s", "2.5 deg", "16 mm"); it is
//! converted to SI once, here, and the kernel only ever sees SI.

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use std::fmt;

/// Physical dimension of a field, with its accepted units and factors to SI.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    Length,
    Speed,
    Angle,
    Time,
    /// Dimensionless ratio: "", "%", "permil"/"‰".
    Ratio,
}

impl Dim {
    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Dim::Length => &[
                ("m", 1.0),
                ("mm", 1e-3),
                ("cm", 1e-2),
                ("km", 1e3),
                ("in", 0.0254),
                ("ft", 0.3048),
                ("yd", 0.9144),
                ("mi", 1609.344),
            ],
            Dim::Speed => &[
                ("m/s", 1.0),
                ("km/h", 1.0 / 3.6),
                ("kmh", 1.0 / 3.6),
                ("mph", 0.44704),
                ("ft/s", 0.3048),
            ],
            Dim::Angle => &[
                ("rad", 1.0),
                ("mrad", 1e-3),
                ("deg", core::f64::consts::PI / 180.0),
            ],
            Dim::Time => &[("s", 1.0), ("ms", 1e-3), ("min", 60.0), ("h", 3600.0)],
            Dim::Ratio => &[("", 1.0), ("%", 1e-2), ("permil", 1e-3), ("‰", 1e-3)],
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Dim::Length => "length",
            Dim::Speed => "speed",
            Dim::Angle => "angle",
            Dim::Time => "time",
            Dim::Ratio => "ratio",
        }
    }
    pub fn allowed(self) -> String {
        self.units()
            .iter()
            .map(|(u, _)| if u.is_empty() { "(none)" } else { u })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Parses "12.5 mm" (or "12.5mm", or "12.5") as `dim`, to SI.
pub fn parse(text: &str, dim: Dim) -> Result<f64, String> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .map(|(i, _)| i)
        .unwrap_or(t.len());
    // "1e3 m" vs "5 m": an 'e' followed by a non-digit belongs to the unit, not the number.
    let (mut num, mut unit) = (t[..split].trim(), t[split..].trim());
    if num.ends_with(['e', 'E']) {
        unit = t[split - 1..].trim();
        num = t[..split - 1].trim();
    }
    let value: f64 = num
        .parse()
        .map_err(|_| format!("'{text}' is not a number with a {} unit", dim.name()))?;
    // A bare number is SI in every dimension.
    let factor = if unit.is_empty() { Some(1.0) } else { None };
    let factor = factor
        .or_else(|| {
            dim.units()
                .iter()
                .find(|(u, _)| *u == unit)
                .map(|(_, f)| *f)
        })
        .ok_or_else(|| {
            format!(
                "unknown {} unit '{unit}' in '{text}' (allowed: {})",
                dim.name(),
                dim.allowed()
            )
        })?;
    let v = value * factor;
    if !v.is_finite() {
        return Err(format!("'{text}' is not finite"));
    }
    Ok(v)
}

macro_rules! quantity {
    ($name:ident, $dim:expr, $doc:literal) => {
        #[doc = $doc]
        #[derive(Clone, Copy, Debug, PartialEq, Default)]
        pub struct $name(pub f64);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl<'de> Visitor<'de> for V {
                    type Value = $name;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        write!(
                            f,
                            "a {} as a number (SI) or a string with a unit ({})",
                            $dim.name(),
                            $dim.allowed()
                        )
                    }
                    fn visit_f64<E: de::Error>(self, v: f64) -> Result<$name, E> {
                        if v.is_finite() {
                            Ok($name(v))
                        } else {
                            Err(E::custom("value is not finite"))
                        }
                    }
                    fn visit_i64<E: de::Error>(self, v: i64) -> Result<$name, E> {
                        Ok($name(v as f64))
                    }
                    fn visit_u64<E: de::Error>(self, v: u64) -> Result<$name, E> {
                        Ok($name(v as f64))
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<$name, E> {
                        parse(v, $dim).map($name).map_err(E::custom)
                    }
                }
                d.deserialize_any(V)
            }
        }
    };
}

quantity!(
    Length,
    Dim::Length,
    "A length [m]; accepts m, mm, cm, km, in, ft, yd, mi."
);
quantity!(
    Speed,
    Dim::Speed,
    "A speed [m/s]; accepts m/s, km/h, mph, ft/s."
);
quantity!(Angle, Dim::Angle, "An angle [rad]; accepts rad, mrad, deg.");
quantity!(Time, Dim::Time, "A time [s]; accepts s, ms, min, h.");
quantity!(Ratio, Dim::Ratio, "A ratio [1]; accepts %, permil.");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert_eq!(parse("100 km/h", Dim::Speed).unwrap(), 100.0 / 3.6);
        assert_eq!(parse("0.32 in", Dim::Length).unwrap(), 0.32 * 0.0254);
        assert_eq!(parse("50 ft/s", Dim::Speed).unwrap(), 50.0 * 0.3048);
        assert_eq!(parse("16mm", Dim::Length).unwrap(), 0.016);
        assert_eq!(parse("-11 mm", Dim::Length).unwrap(), -0.011);
        assert_eq!(parse("1e3 m", Dim::Length).unwrap(), 1000.0);
        assert_eq!(parse("2", Dim::Length).unwrap(), 2.0);
        assert!((parse("2.5 deg", Dim::Angle).unwrap() - 0.043633231).abs() < 1e-9);
        assert_eq!(parse("4 permil", Dim::Ratio).unwrap(), 0.004);
    }

    #[test]
    fn errors_name_the_unit() {
        let e = parse("3 furlong", Dim::Length).unwrap_err();
        assert!(
            e.contains("unknown length unit 'furlong'") && e.contains("mm"),
            "{e}"
        );
        assert!(parse("abc m", Dim::Length).is_err());
        assert!(parse("3 km/h", Dim::Length).is_err());
    }
}
