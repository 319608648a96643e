//! Rational one-sided power spectral densities of track irregularity, and the published
//! presets.
//!
//! Convention (datasheet.md, "Conventions"): S(Ω) is **one-sided**, in m²/(rad/m), Ω in
//! rad/m, so that the variance is ∫₀^∞ S(Ω) dΩ. Every spectrum is held in real factored
//! form
//!
//! ```text
//!   S(Ω) = G · Π_i (Ω² + z_i²) / Π_j (Ω² + p_j²),   z_i ≥ 0, p_j > 0,
//! ```
//!
//! which covers the FRA, ERRI B176 and CMU band-limited forms (a zero z_i = 0 is a factor
//! Ω²). The shaping filter realising it is built in [`super::filter`].
//!
//! Regularisation (documented because it changes the spectrum):
//! * The FRA vertical and alignment forms have a pole Ω² at zero wavenumber (infinite
//!   variance). It is replaced by Ω² + Ω_min², Ω_min = 2π/λ_max, with λ_max = 304.8 m
//!   (1000 ft, the upper band limit used with these spectra, datasheet §1a note S1). At
//!   λ = 100 m this lowers S by 0.45 dB; at λ_max by 3 dB.
//! * An optional short-wavelength band limit multiplies S by Ω_hi²/(Ω² + Ω_hi²),
//!   Ω_hi = 2π/λ_min (−3 dB at λ_min). Presets do not need it (all fall as Ω⁻⁴), but a
//!   user spectrum falling only as Ω⁻² needs one, because the profile must have a slope.

/// Most poles a spectrum may have (the ERRI gauge form has 3, plus a band-limit pole).
pub const MAX_POLES: usize = 4;

/// The four irregularity channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Channel {
    /// Mean lateral deviation of the two rails, (y_l + y_r)/2 [m], y positive to the left.
    Alignment = 0,
    /// Gauge deviation y_l − y_r [m] (positive = wide).
    Gauge = 1,
    /// Mean vertical deviation (z_l + z_r)/2 [m], z positive up ("surface", "level").
    Vertical = 2,
    /// Cross level as a height difference z_l − z_r [m].
    CrossLevel = 3,
}

impl Channel {
    pub const ALL: [Channel; 4] = [
        Channel::Alignment,
        Channel::Gauge,
        Channel::Vertical,
        Channel::CrossLevel,
    ];
    pub const fn name(self) -> &'static str {
        match self {
            Channel::Alignment => "alignment",
            Channel::Gauge => "gauge",
            Channel::Vertical => "vertical",
            Channel::CrossLevel => "crosslevel",
        }
    }
}

/// Why a spectrum was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SpectrumError {
    /// The gain G is not finite and positive.
    BadGain,
    /// A pole is not finite and > 0 (a pole at Ω = 0 must be regularised first).
    BadPole,
    /// A zero is not finite and ≥ 0.
    BadZero,
    /// More than [`MAX_POLES`] poles.
    TooManyPoles,
    /// Fewer than (zeros + 2) poles: the spectrum must fall at least as Ω⁻⁴ so that the
    /// profile has a finite slope variance (add a band-limit pole).
    NotSmooth,
    /// FRA class outside 1–6.
    BadClass,
    /// A wavelength limit or scale is not finite and positive.
    BadLimit,
}

impl core::fmt::Display for SpectrumError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SpectrumError::BadGain => "spectrum gain must be finite and > 0",
            SpectrumError::BadPole => "spectrum poles must be finite and > 0 rad/m (regularise a pole at zero)",
            SpectrumError::BadZero => "spectrum zeros must be finite and >= 0 rad/m",
            SpectrumError::TooManyPoles => "spectrum has more than 4 poles",
            SpectrumError::NotSmooth => {
                "spectrum must have at least (zeros + 2) poles (fall as Omega^-4) so the profile has a slope"
            }
            SpectrumError::BadClass => "FRA track class must be 1..=6",
            SpectrumError::BadLimit => "wavelength limits and scale must be finite and > 0",
        })
    }
}

impl core::error::Error for SpectrumError {}

/// A rational one-sided PSD in factored form (see the module docs) [m²/(rad/m)].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RationalPsd {
    /// Gain G [m²·(rad/m)^(2·(poles − zeros) − 1)].
    pub gain: f64,
    /// Zeros z_i [rad/m]; only the first `n_zeros` are used.
    pub zeros: [f64; MAX_POLES],
    pub n_zeros: usize,
    /// Poles p_j [rad/m]; only the first `n_poles` are used.
    pub poles: [f64; MAX_POLES],
    pub n_poles: usize,
}

impl RationalPsd {
    /// Builds and validates `G·Π(Ω²+z²)/Π(Ω²+p²)`.
    pub fn new_checked(gain: f64, zeros: &[f64], poles: &[f64]) -> Result<Self, SpectrumError> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(SpectrumError::BadGain);
        }
        if poles.len() > MAX_POLES || zeros.len() > MAX_POLES {
            return Err(SpectrumError::TooManyPoles);
        }
        if poles.len() < zeros.len() + 2 {
            return Err(SpectrumError::NotSmooth);
        }
        let mut s = Self {
            gain,
            zeros: [0.0; MAX_POLES],
            n_zeros: zeros.len(),
            poles: [0.0; MAX_POLES],
            n_poles: poles.len(),
        };
        for (i, &z) in zeros.iter().enumerate() {
            if !(z.is_finite() && z >= 0.0) {
                return Err(SpectrumError::BadZero);
            }
            s.zeros[i] = z;
        }
        for (i, &p) in poles.iter().enumerate() {
            if !(p.is_finite() && p > 0.0) {
                return Err(SpectrumError::BadPole);
            }
            s.poles[i] = p;
        }
        Ok(s)
    }

    /// S(Ω) [m²/(rad/m)] at wavenumber Ω [rad/m].
    pub fn eval(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        let mut v = self.gain;
        for z in &self.zeros[..self.n_zeros] {
            v *= w2 + z * z;
        }
        for p in &self.poles[..self.n_poles] {
            v /= w2 + p * p;
        }
        v
    }

    /// Multiplies the amplitude by `k` (the PSD by k²).
    pub fn scaled(mut self, k: f64) -> Self {
        self.gain *= k * k;
        self
    }

    /// Adds the short-wavelength band limit Ω_hi²/(Ω² + Ω_hi²), Ω_hi = 2π/λ_min [m].
    pub fn band_limited(self, lambda_min: f64) -> Result<Self, SpectrumError> {
        if !(lambda_min.is_finite() && lambda_min > 0.0) {
            return Err(SpectrumError::BadLimit);
        }
        let w = 2.0 * core::f64::consts::PI / lambda_min;
        let mut poles = [0.0; MAX_POLES + 1];
        poles[..self.n_poles].copy_from_slice(&self.poles[..self.n_poles]);
        poles[self.n_poles] = w;
        Self::new_checked(
            self.gain * w * w,
            &self.zeros[..self.n_zeros],
            &poles[..self.n_poles + 1],
        )
    }

    /// The CMU band-limited form S(Ω) = A·Ω₂²/((Ω²+Ω₁²)(Ω²+Ω₂²)) (studies.md S1) in SI:
    /// `a` [m²·rad/m], corners Ω₁, Ω₂ [rad/m].
    pub fn two_pole(a: f64, omega1: f64, omega2: f64) -> Result<Self, SpectrumError> {
        Self::new_checked(a * omega2 * omega2, &[], &[omega1, omega2])
    }
}

/// The published presets.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Preset {
    /// US FRA track class 1…6, SI form of datasheet §1a (k = 0.25, Ω_c = 0.8245 rad/m).
    Fra(u8),
    /// ERRI B176 / ORE low disturbance (datasheet §2).
    ErriLow,
    /// ERRI B176 / ORE high disturbance (datasheet §2).
    ErriHigh,
}

/// FRA k (datasheet §1a).
pub const FRA_K: f64 = 0.25;
/// FRA Ω_c [rad/m] (datasheet §1a; 0.8245 in three sources, 0.8242 in one).
pub const FRA_OMEGA_C: f64 = 0.8245;
/// FRA (A_v, A_a, Ω_s) per class 1…6, A in cm²·rad/m, Ω_s in rad/m (datasheet §1a table;
/// A_a and Ω_s for classes 1–4 are [secondary], row S4).
pub const FRA_TABLE: [(f64, f64, f64); 6] = [
    (1.2107, 3.3634, 0.6046),
    (1.0181, 1.2107, 0.9308),
    (0.6816, 0.4128, 0.8520),
    (0.5376, 0.3027, 1.1312),
    (0.2095, 0.0762, 0.8209),
    (0.0339, 0.0339, 0.4380),
];
/// Default long-wavelength limit λ_max [m] for regularising the FRA Ω⁻² pole (1000 ft).
pub const FRA_LAMBDA_MAX: f64 = 304.8;
/// ERRI Ω_c, Ω_r, Ω_s [rad/m] (datasheet §2).
pub const ERRI_OMEGA_C: f64 = 0.8246;
pub const ERRI_OMEGA_R: f64 = 0.0206;
pub const ERRI_OMEGA_S: f64 = 0.438;
/// ERRI (A_a, A_v, A_g) [m²·rad/m], low and high (datasheet §2).
pub const ERRI_LOW: (f64, f64, f64) = (2.119e-7, 4.032e-7, 5.32e-8);
pub const ERRI_HIGH: (f64, f64, f64) = (6.125e-7, 1.080e-6, 1.032e-7);
/// Half distance between the contact points b [m] (datasheet §2, GENSYS `BO = 0.75`).
pub const ERRI_B: f64 = 0.75;

impl Preset {
    /// Parses `fra-1` … `fra-6`, `erri-low`, `erri-high`.
    pub fn from_name(name: &str) -> Option<Preset> {
        match name {
            "erri-low" => Some(Preset::ErriLow),
            "erri-high" => Some(Preset::ErriHigh),
            _ => {
                let c = name.strip_prefix("fra-")?;
                let b = c.as_bytes();
                if b.len() == 1 && (b'1'..=b'6').contains(&b[0]) {
                    Some(Preset::Fra(b[0] - b'0'))
                } else {
                    None
                }
            }
        }
    }

    /// The wavelength band [m] (shortest, longest) over which the preset is published and
    /// checked: FRA 1.524–304.8 m (datasheet §1a, S1); ERRI 1.5–150 m (the 3–150 m band
    /// of TTB-2D extended to 1.5 m as used in studies.md S3; assumed).
    pub fn band(self) -> (f64, f64) {
        match self {
            Preset::Fra(_) => (1.524, 304.8),
            Preset::ErriLow | Preset::ErriHigh => (1.5, 150.0),
        }
    }

    /// The spectrum of one channel, with the FRA pole at zero regularised by
    /// Ω_min = 2π/`lambda_max` [m] (ignored by ERRI, which has Ω_r).
    pub fn psd(self, ch: Channel, lambda_max: f64) -> Result<RationalPsd, SpectrumError> {
        if !(lambda_max.is_finite() && lambda_max > 0.0) {
            return Err(SpectrumError::BadLimit);
        }
        match self {
            Preset::Fra(class) => {
                if !(1..=6).contains(&class) {
                    return Err(SpectrumError::BadClass);
                }
                let (av, aa, os) = FRA_TABLE[(class - 1) as usize];
                let (av, aa) = (av * 1e-4, aa * 1e-4); // cm² → m²
                let oc2 = FRA_OMEGA_C * FRA_OMEGA_C;
                let omin = 2.0 * core::f64::consts::PI / lambda_max;
                match ch {
                    Channel::Vertical => {
                        RationalPsd::new_checked(FRA_K * av * oc2, &[], &[FRA_OMEGA_C, omin])
                    }
                    Channel::Alignment => {
                        RationalPsd::new_checked(FRA_K * aa * oc2, &[], &[FRA_OMEGA_C, omin])
                    }
                    // Gauge / cross-level "reference" form 4k·A_v·Ω_c²/((Ω²+Ω_c²)(Ω²+Ω_s²)).
                    Channel::Gauge | Channel::CrossLevel => {
                        RationalPsd::new_checked(4.0 * FRA_K * av * oc2, &[], &[FRA_OMEGA_C, os])
                    }
                }
            }
            Preset::ErriLow | Preset::ErriHigh => {
                let (aa, av, ag) = if self == Preset::ErriLow {
                    ERRI_LOW
                } else {
                    ERRI_HIGH
                };
                let oc2 = ERRI_OMEGA_C * ERRI_OMEGA_C;
                let p2 = [ERRI_OMEGA_C, ERRI_OMEGA_R];
                let p3 = [ERRI_OMEGA_C, ERRI_OMEGA_S, ERRI_OMEGA_R];
                match ch {
                    Channel::Alignment => RationalPsd::new_checked(aa * oc2, &[], &p2),
                    Channel::Vertical => RationalPsd::new_checked(av * oc2, &[], &p2),
                    Channel::Gauge => RationalPsd::new_checked(ag * oc2, &[0.0], &p3),
                    // Published as a rail-plane angle φ with S_φ = (A_v/b²)·Ω_c²Ω²/(…); as a
                    // height difference Δz = 2b·φ, S_Δz = (2b)²·S_φ.
                    Channel::CrossLevel => {
                        let b = ERRI_B;
                        RationalPsd::new_checked(
                            (2.0 * b) * (2.0 * b) * (av / (b * b)) * oc2,
                            &[0.0],
                            &p3,
                        )
                    }
                }
            }
        }
    }
}
