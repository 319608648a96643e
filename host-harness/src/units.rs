//! Engineering units at the boundary. A dimensional value is a string "number unit"
//! ("100 km/h", "0.32 in", "50 ft/s", "2.5 deg", "16 mm", "1.22 MN/m", "1.97e6 kg m^2");
//! it is converted to SI once, here, and the kernel only ever sees SI. A bare number is
//! accepted for a ratio only: for anything else it is an error that shows how to write
//! it (`speed = 160` used to run at 160 m/s, 576 km/h, without a word).
//!
//! Compound units are compared after normalisation: spaces, `·` and `*` between factors
//! are dropped and `²` reads as `^2`, so `"kN s/m"`, `"kN·s/m"` and `"kNs/m"` are one
//! unit, and `"kg·m²"`, `"kg m^2"` and `"kg*m^2"` another.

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
    /// Mass [kg].
    Mass,
    /// Moment of inertia [kg·m²].
    Inertia,
    /// Translational stiffness [N/m].
    Stiffness,
    /// Translational viscous damping [N·s/m].
    Damping,
    /// Rotational stiffness [N·m/rad].
    RotStiffness,
    /// Rotational viscous damping [N·m·s/rad].
    RotDamping,
    /// Force [N].
    Force,
    /// Elastic modulus [Pa].
    Modulus,
}

/// Every dimension, for lookups that try each (campaign values, `vehicle show`).
pub const ALL_DIMS: [Dim; 13] = [
    Dim::Speed,
    Dim::Length,
    Dim::Angle,
    Dim::Time,
    Dim::Ratio,
    Dim::Mass,
    Dim::Inertia,
    Dim::Stiffness,
    Dim::Damping,
    Dim::RotStiffness,
    Dim::RotDamping,
    Dim::Force,
    Dim::Modulus,
];

/// `lbf` in newtons (exact by definition: 0.45359237 kg × 9.80665 m/s²).
const LBF: f64 = 4.448_221_615_260_5;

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
            Dim::Mass => &[("kg", 1.0), ("t", 1e3), ("g", 1e-3), ("lb", 0.453_592_37)],
            Dim::Inertia => &[
                ("kg m^2", 1.0),
                ("t m^2", 1e3),
                ("lb ft^2", 0.042_140_110_093_804_16),
            ],
            Dim::Stiffness => &[
                ("N/m", 1.0),
                ("kN/m", 1e3),
                ("MN/m", 1e6),
                ("GN/m", 1e9),
                ("N/mm", 1e3),
                ("kN/mm", 1e6),
                ("lbf/in", LBF / 0.0254),
                ("lbf/ft", LBF / 0.3048),
            ],
            Dim::Damping => &[
                ("N s/m", 1.0),
                ("kN s/m", 1e3),
                ("MN s/m", 1e6),
                ("N s/mm", 1e3),
                ("kN s/mm", 1e6),
                ("lbf s/in", LBF / 0.0254),
            ],
            Dim::RotStiffness => &[("N m/rad", 1.0), ("kN m/rad", 1e3), ("MN m/rad", 1e6)],
            Dim::RotDamping => &[("N m s/rad", 1.0), ("kN m s/rad", 1e3), ("MN m s/rad", 1e6)],
            Dim::Force => &[("N", 1.0), ("kN", 1e3), ("MN", 1e6), ("lbf", LBF)],
            Dim::Modulus => &[
                ("Pa", 1.0),
                ("kPa", 1e3),
                ("MPa", 1e6),
                ("GPa", 1e9),
                ("N/mm^2", 1e6),
            ],
        }
    }

    /// The SI unit as written in files and docs (`"N/m"`, `"kg m^2"`, `""` for a ratio).
    pub fn si(self) -> &'static str {
        self.units()[0].0
    }

    /// The factor to SI of `unit` (normalised as in the module docs), if it is one of
    /// this dimension's.
    pub fn factor(self, unit: &str) -> Option<f64> {
        let n = normalise(unit);
        self.units()
            .iter()
            .find(|(u, _)| normalise(u) == n)
            .map(|(_, f)| *f)
    }
    pub fn name(self) -> &'static str {
        match self {
            Dim::Length => "length",
            Dim::Speed => "speed",
            Dim::Angle => "angle",
            Dim::Time => "time",
            Dim::Ratio => "ratio",
            Dim::Mass => "mass",
            Dim::Inertia => "moment of inertia",
            Dim::Stiffness => "stiffness",
            Dim::Damping => "damping",
            Dim::RotStiffness => "rotational stiffness",
            Dim::RotDamping => "rotational damping",
            Dim::Force => "force",
            Dim::Modulus => "modulus",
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

/// "12.5 mm" → ("12.5", "mm"); "1e3 m" → ("1e3", "m"); "5 em" would be ("5", "em"): an
/// 'e' followed by a non-digit belongs to the unit, not the number.
pub fn split(text: &str) -> (&str, &str) {
    let t = text.trim();
    let at = t
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .map(|(i, _)| i)
        .unwrap_or(t.len());
    let (num, unit) = (t[..at].trim(), t[at..].trim());
    if num.ends_with(['e', 'E']) {
        (t[..at - 1].trim(), t[at - 1..].trim())
    } else {
        (num, unit)
    }
}

/// Parses "12.5 mm" (or "12.5mm", or "12.5") as `dim`, to SI.
pub fn parse(text: &str, dim: Dim) -> Result<f64, String> {
    let (num, unit) = split(text);
    let value: f64 = num
        .parse()
        .map_err(|_| format!("'{text}' is not a number with a {} unit", dim.name()))?;
    // A bare number is a ratio as it is; any other quantity needs its unit.
    if unit.is_empty() {
        return bare(value, dim);
    }
    let factor = None;
    let factor = factor.or_else(|| dim.factor(unit)).ok_or_else(|| {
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

/// A bare TOML number for a quantity of `dim`: a ratio as it is; a dimensional quantity
/// is an error that shows how to write it (`speed = 160` ran at 160 m/s, 576 km/h).
fn bare(v: f64, dim: Dim) -> Result<f64, String> {
    if !v.is_finite() {
        return Err("value is not finite".into());
    }
    if dim == Dim::Ratio {
        return Ok(v);
    }
    let hint = match dim {
        Dim::Speed => format!("\"{v} km/h\" or \"{v} m/s\""),
        Dim::Length => format!("\"{v} m\" or \"{v} mm\""),
        Dim::Time => format!("\"{v} s\" or \"{v} ms\""),
        Dim::Angle => format!("\"{v} deg\" or \"{v} rad\""),
        _ => format!("\"{v} {}\"", dim.si()),
    };
    Err(format!(
        "a {} needs a unit: write {hint} (a bare number would be read as SI; allowed: {})",
        dim.name(),
        dim.allowed()
    ))
}

/// A unit as compared: without spaces, `·` and `*`, with `²` as `^2`.
fn normalise(unit: &str) -> String {
    unit.chars()
        .filter(|c| !matches!(c, ' ' | '\u{b7}' | '*' | '\u{22c5}'))
        .collect::<String>()
        .replace('\u{b2}', "^2")
}

/// `x` [SI] as text in `unit` of `dim` when that text reads back to exactly `x` (bit for
/// bit, through [`parse`]), else `None`. Used to write files that load back identically.
pub fn exact_text(x: f64, dim: Dim, unit: &str) -> Option<String> {
    let f = dim.factor(unit)?;
    let text = if unit.is_empty() {
        format!("{}", x / f)
    } else {
        format!("{} {unit}", x / f)
    };
    (parse(&text, dim).ok()?.to_bits() == x.to_bits()).then_some(text)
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
                            "a {} as a string with a unit ({})",
                            $dim.name(),
                            $dim.allowed()
                        )
                    }
                    fn visit_f64<E: de::Error>(self, v: f64) -> Result<$name, E> {
                        bare(v, $dim).map($name).map_err(E::custom)
                    }
                    fn visit_i64<E: de::Error>(self, v: i64) -> Result<$name, E> {
                        bare(v as f64, $dim).map($name).map_err(E::custom)
                    }
                    fn visit_u64<E: de::Error>(self, v: u64) -> Result<$name, E> {
                        bare(v as f64, $dim).map($name).map_err(E::custom)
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
quantity!(Mass, Dim::Mass, "A mass [kg]; accepts kg, t, g, lb.");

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
        assert_eq!(parse("2", Dim::Ratio).unwrap(), 2.0);
        // A bare number for a dimensional quantity is an error with the way to write it.
        let e = parse("160", Dim::Speed).unwrap_err();
        assert!(
            e.contains("needs a unit") && e.contains("\"160 km/h\""),
            "{e}"
        );
        let e = parse("2", Dim::Length).unwrap_err();
        assert!(e.contains("\"2 m\""), "{e}");
        assert!((parse("2.5 deg", Dim::Angle).unwrap() - 0.043633231).abs() < 1e-9);
        assert_eq!(parse("4 permil", Dim::Ratio).unwrap(), 0.004);
    }

    #[test]
    fn compound_units_normalise() {
        assert_eq!(parse("1.5 kN s/m", Dim::Damping).unwrap(), 1500.0);
        assert_eq!(parse("1.5 kN·s/m", Dim::Damping).unwrap(), 1500.0);
        assert_eq!(parse("1.5 kNs/m", Dim::Damping).unwrap(), 1500.0);
        assert_eq!(parse("2 kg·m²", Dim::Inertia).unwrap(), 2.0);
        assert_eq!(parse("2 kg*m^2", Dim::Inertia).unwrap(), 2.0);
        assert_eq!(parse("1.22 MN/m", Dim::Stiffness).unwrap(), 1.22e6);
        assert_eq!(parse("3 N/mm", Dim::Stiffness).unwrap(), 3000.0);
        assert_eq!(parse("32 t", Dim::Mass).unwrap(), 32000.0);
        assert_eq!(parse("940 kN m/rad", Dim::RotStiffness).unwrap(), 940e3);
        assert_eq!(parse("210 GPa", Dim::Modulus).unwrap(), 210e9);
        // 1 lbf/in = 175.1268 N/m (NIST SP 811).
        assert!((parse("1 lbf/in", Dim::Stiffness).unwrap() - 175.126_835).abs() < 1e-5);
        // A force is not a stiffness.
        let e = parse("1.2 MN", Dim::Stiffness).unwrap_err();
        assert!(
            e.contains("unknown stiffness unit 'MN'") && e.contains("N/m"),
            "{e}"
        );
    }

    #[test]
    fn exact_text_reads_back_bit_for_bit() {
        assert_eq!(
            exact_text(1.22e6, Dim::Stiffness, "MN/m").unwrap(),
            "1.22 MN/m"
        );
        for x in [
            31391e3,
            0.0966e6,
            0.007,
            1.2217304763960306,
            56800.0,
            0.4572,
        ] {
            for d in ALL_DIMS {
                for (u, _) in d.units() {
                    if let Some(t) = exact_text(x, d, u) {
                        assert_eq!(parse(&t, d).unwrap().to_bits(), x.to_bits(), "{t}");
                    }
                }
            }
        }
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
