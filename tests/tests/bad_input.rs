//! Bad input: every constructor rejects it with its documented, typed error (the exact
//! enum value, including the index it names), and scenario files report file, position,
//! field and reason.

use railsim_harness::scenario::Scenario;
use railsim_kernel::Distance;
use railsim_kernel::track::defects::{
    Defect, DefectError, DefectErrorKind, DefectParams, JointShape, Target,
};
use railsim_kernel::track::filter::{FilterDesign, FilterError};
use railsim_kernel::track::geometry::{
    GeometryError, GeometryErrorKind, Layout, SectionParams, SpiralLaw,
};
use railsim_kernel::track::spectrum::{Channel, Preset, RationalPsd, SpectrumError};
use railsim_kernel::track::stream::{IrregularityStream, StreamError, StreamParams};
use railsim_kernel::track::{Track, TrackError, TrackParams};
use std::path::Path;

fn d(m: f64) -> Distance {
    Distance::from_metres(m)
}

// ---------------------------------------------------------------------------- layout

fn layout_err(sections: &[SectionParams]) -> GeometryError {
    layout_err_e(sections, 1.5)
}

fn layout_err_e(sections: &[SectionParams], e: f64) -> GeometryError {
    match Layout::<f64>::new_checked(sections, e) {
        Ok(_) => panic!("accepted {sections:?} (e = {e})"),
        Err(err) => err,
    }
}

fn ge(section: u8, kind: GeometryErrorKind) -> GeometryError {
    GeometryError { section, kind }
}

/// tangent – spiral – `curve` – spiral – tangent: a valid frame for a bad curve at index 2.
fn with_curve(curve: SectionParams) -> Vec<SectionParams> {
    vec![
        SectionParams::tangent(100.0),
        SectionParams::spiral(50.0, SpiralLaw::Clothoid),
        curve,
        SectionParams::spiral(50.0, SpiralLaw::Quadratic),
        SectionParams::tangent(100.0),
    ]
}

#[test]
fn layout_rejects_bad_sections() {
    use GeometryErrorKind::*;
    let ok = |s: &[SectionParams]| Layout::<f64>::new_checked(s, 1.5).is_ok();
    // Lengths: zero, negative, NaN, infinite — on the section that has it.
    for len in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            layout_err(&[SectionParams::tangent(len)]),
            ge(0, BadLength),
            "tangent {len}"
        );
        let spiral = [
            SectionParams::tangent(100.0),
            SectionParams::spiral(len, SpiralLaw::Clothoid),
        ];
        assert_eq!(layout_err(&spiral), ge(1, BadLength), "spiral {len}");
        assert_eq!(
            layout_err(&with_curve(SectionParams::curve(len, 500.0, 0.0))),
            ge(2, BadLength),
            "curve {len}"
        );
    }
    // Radius: below 50 m (either hand), zero, NaN, infinite.
    for r in [49.999, -49.999, 10.0, 0.0, -0.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            layout_err(&with_curve(SectionParams::curve(200.0, r, 0.0))),
            ge(2, RadiusTooSmall),
            "R = {r}"
        );
    }
    assert!(ok(&with_curve(SectionParams::curve(200.0, 50.0, 0.0))));
    assert!(ok(&with_curve(SectionParams::curve(200.0, -50.0, 0.0))));
    // Cant: negative, above 8 in = 0.2032 m, NaN.
    for h in [-0.001, 0.2033, 0.5, f64::NAN] {
        assert_eq!(
            layout_err(&with_curve(SectionParams::curve(200.0, 500.0, h))),
            ge(2, CantOutOfRange),
            "h = {h}"
        );
    }
    assert!(ok(&with_curve(SectionParams::curve(200.0, 500.0, 0.2032))));
    // Gradient beyond ±0.1 (or NaN), on any kind of section.
    for g in [0.1001, -0.1001, 1.0, f64::NAN] {
        let t = [SectionParams::Tangent {
            length: 100.0,
            gradient: g,
        }];
        assert_eq!(layout_err(&t), ge(0, BadGradient), "g = {g}");
        let c = with_curve(SectionParams::Curve {
            length: 200.0,
            radius: 500.0,
            cant: 0.0,
            gradient: g,
        });
        assert_eq!(layout_err(&c), ge(2, BadGradient), "g = {g}");
        let s = [
            SectionParams::tangent(10.0),
            SectionParams::Spiral {
                length: 10.0,
                law: SpiralLaw::Clothoid,
                gradient: g,
            },
        ];
        assert_eq!(layout_err(&s), ge(1, BadGradient), "g = {g}");
    }
    assert!(ok(&[SectionParams::Tangent {
        length: 100.0,
        gradient: 0.1
    }]));
    assert!(ok(&[SectionParams::Tangent {
        length: 100.0,
        gradient: -0.1
    }]));
    // A curve straight after a tangent: the jump is at the curve (section 1).
    assert_eq!(
        layout_err(&[
            SectionParams::tangent(100.0),
            SectionParams::curve(100.0, 500.0, 0.0)
        ]),
        ge(1, Discontinuity)
    );
    // … and a tangent straight after a curve, a curve after a curve of another radius or cant.
    let c = SectionParams::curve(100.0, 500.0, 0.05);
    assert_eq!(
        layout_err(&[c, SectionParams::tangent(100.0)]),
        ge(1, Discontinuity)
    );
    assert_eq!(
        layout_err(&[c, SectionParams::curve(100.0, 600.0, 0.05)]),
        ge(1, Discontinuity)
    );
    assert_eq!(
        layout_err(&[c, SectionParams::curve(100.0, 500.0, 0.06)]),
        ge(1, Discontinuity)
    );
    assert_eq!(
        layout_err(&[c, SectionParams::curve(100.0, -500.0, 0.05)]),
        ge(1, Discontinuity)
    );
    assert!(ok(&[c, SectionParams::curve(100.0, 500.0, 0.05)]));
    // Spiral after spiral: named at the second spiral.
    let ss = [
        SectionParams::tangent(100.0),
        SectionParams::spiral(50.0, SpiralLaw::Clothoid),
        SectionParams::spiral(50.0, SpiralLaw::Quadratic),
        SectionParams::curve(100.0, 500.0, 0.0),
    ];
    assert_eq!(layout_err(&ss), ge(2, SpiralNeighbour));
    // More than 32 sections: 33 tangents; 32 are fine.
    let many = vec![SectionParams::tangent(10.0); 33];
    assert_eq!(layout_err(&many), ge(32, TooManySections));
    assert!(ok(&many[..32]));
    // Total length beyond the fixed-point range (≈ 2e9 m).
    assert_eq!(
        layout_err(&[SectionParams::tangent(1.5e9), SectionParams::tangent(1.0e9)]),
        ge(1, TooLong)
    );
    // Rail centres outside 0.5–2.5 m: reported with section 0, before anything else.
    for e in [0.1, 0.0, -1.5, 2.6, f64::NAN] {
        assert_eq!(
            layout_err_e(&[SectionParams::tangent(100.0)], e),
            ge(0, BadRailCentres),
            "e = {e}"
        );
        assert_eq!(layout_err_e(&many, e), ge(0, BadRailCentres), "e = {e}");
    }
    // The first bad section wins; per-section checks precede join checks.
    assert_eq!(
        layout_err(&[SectionParams::tangent(-1.0), SectionParams::tangent(0.0)]),
        ge(0, BadLength)
    );
    assert_eq!(
        layout_err(&[
            SectionParams::tangent(100.0),
            SectionParams::curve(100.0, 10.0, 0.0)
        ]),
        ge(1, RadiusTooSmall)
    );
    // Through Track::new_checked the same error arrives wrapped.
    let p = TrackParams {
        sections: &[
            SectionParams::tangent(100.0),
            SectionParams::curve(100.0, 500.0, 0.0),
        ],
        rail_centres: 1.5,
        stream: StreamParams {
            spectra: [None; 4],
            dx: 0.25,
            seed: 0,
        },
        defects: &[],
    };
    assert_eq!(
        Track::<f64, 64>::new_checked(&p, d(0.0)).unwrap_err(),
        TrackError::Geometry(ge(1, Discontinuity))
    );
}

// -------------------------------------------------------------------------- spectrum

#[test]
fn spectra_reject_bad_parameters() {
    use SpectrumError::*;
    for g in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            RationalPsd::new_checked(g, &[], &[1.0, 2.0]),
            Err(BadGain),
            "gain {g}"
        );
    }
    for p in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            RationalPsd::new_checked(1.0, &[], &[1.0, p]),
            Err(BadPole),
            "pole {p}"
        );
    }
    for z in [-1.0, f64::NAN] {
        assert_eq!(
            RationalPsd::new_checked(1.0, &[z], &[1.0, 2.0, 3.0]),
            Err(BadZero),
            "zero {z}"
        );
    }
    // A zero at Ω = 0 (a factor Ω²) is allowed.
    assert!(RationalPsd::new_checked(1.0, &[0.0], &[1.0, 2.0, 3.0]).is_ok());
    assert_eq!(
        RationalPsd::new_checked(1.0, &[], &[1.0, 2.0, 3.0, 4.0, 5.0]),
        Err(TooManyPoles)
    );
    assert!(RationalPsd::new_checked(1.0, &[], &[1.0, 2.0, 3.0, 4.0]).is_ok());
    // Relative degree below 2: one pole; one zero over two poles.
    assert_eq!(RationalPsd::new_checked(1.0, &[], &[1.0]), Err(NotSmooth));
    assert_eq!(
        RationalPsd::new_checked(1.0, &[1.0], &[1.0, 2.0]),
        Err(NotSmooth)
    );
    assert_eq!(RationalPsd::new_checked(1.0, &[], &[]), Err(NotSmooth));
    // Band limit.
    let two = RationalPsd::new_checked(1.0, &[], &[1.0, 2.0]).unwrap();
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(two.band_limited(l), Err(BadLimit), "lambda_min {l}");
    }
    let four = RationalPsd::new_checked(1.0, &[], &[1.0, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(four.band_limited(1.0), Err(TooManyPoles));
    // Presets.
    for class in [0u8, 7, 255] {
        for ch in Channel::ALL {
            assert_eq!(
                Preset::Fra(class).psd(ch, 304.8),
                Err(BadClass),
                "Fra({class}) {ch:?}"
            );
        }
    }
    for lmax in [0.0, -304.8, f64::NAN] {
        assert_eq!(Preset::Fra(4).psd(Channel::Vertical, lmax), Err(BadLimit));
        assert_eq!(Preset::ErriLow.psd(Channel::Vertical, lmax), Err(BadLimit));
    }
    for name in [
        "fra-0",
        "fra-7",
        "fra-",
        "erri",
        "fra-10",
        "fra-1 ",
        "FRA-1",
        "erri-medium",
        "",
    ] {
        assert_eq!(Preset::from_name(name), None, "{name:?}");
    }
    for c in 1..=6u8 {
        assert_eq!(Preset::from_name(&format!("fra-{c}")), Some(Preset::Fra(c)));
    }
    assert_eq!(Preset::from_name("erri-low"), Some(Preset::ErriLow));
    assert_eq!(Preset::from_name("erri-high"), Some(Preset::ErriHigh));
}

// ---------------------------------------------------------------------------- filter

#[test]
fn filter_design_rejects_bad_spacing_and_ill_conditioning() {
    let psd = Preset::Fra(4).psd(Channel::Vertical, 304.8).unwrap();
    for dx in [0.0, -0.25, f64::NAN, f64::INFINITY] {
        assert_eq!(
            FilterDesign::new(&psd, dx).unwrap_err(),
            FilterError::BadSpacing,
            "dx = {dx}"
        );
    }
    assert!(FilterDesign::new(&psd, 0.25).is_ok());
    // A pole far faster than the spacing (p·dx = 800) is accepted and exact: the design
    // halves the step until ‖A‖h ≤ ½ and doubles back (no e^{p·dx} growth anywhere).
    let fast = RationalPsd::new_checked(1.0, &[], &[1000.0, 1.0]).unwrap();
    let fd = FilterDesign::new(&fast, 0.8).unwrap();
    let (q, v) = discretisation_error(&fd);
    assert!(q < 1e-6 && (v - 1.0).abs() < 1e-6, "{q} {v}");
    assert!(FilterDesign::new(&fast, 0.001).is_ok());
    // A pole so fast that ‖A‖·Δx needs more than 60 halvings (1e20 rad/m at 10 m) is
    // rejected rather than designed with a truncated series.
    let slow = RationalPsd::new_checked(1.0, &[], &[1e20, 1.0]).unwrap();
    assert_eq!(
        FilterDesign::new(&slow, 10.0).unwrap_err(),
        FilterError::IllConditioned
    );
    // The public fields are re-validated.
    let mut bad = psd;
    bad.gain = -1.0;
    assert_eq!(
        FilterDesign::new(&bad, 0.25).unwrap_err(),
        FilterError::Spectrum(SpectrumError::BadGain)
    );
    // Through the stream the error names the channel.
    let mut spectra = [None; 4];
    spectra[Channel::Gauge as usize] =
        Some(RationalPsd::new_checked(1.0, &[], &[100.0, 1.0]).unwrap());
    spectra[Channel::Vertical as usize] = Some(slow);
    let p = StreamParams {
        spectra,
        dx: 10.0,
        seed: 1,
    };
    assert_eq!(
        IrregularityStream::<f64, 16>::new_checked(&p, d(0.0)).unwrap_err(),
        StreamError::Filter {
            channel: Channel::Vertical,
            error: FilterError::IllConditioned
        }
    );
}

// ---------------------------------------------------------------------------- stream

fn zero_stream(dx: f64) -> StreamParams {
    StreamParams {
        spectra: [None; 4],
        dx,
        seed: 0,
    }
}

#[test]
fn stream_rejects_bad_spacing_positions_and_spans() {
    type S = IrregularityStream<f64, 16>;
    for dx in [0.0005, 20.0, 0.0, -0.25, f64::NAN, 10.0001, 0.000999] {
        assert_eq!(
            S::new_checked(&zero_stream(dx), d(0.0)).unwrap_err(),
            StreamError::BadSpacing,
            "dx = {dx}"
        );
    }
    for dx in [0.001, 10.0] {
        assert!(
            S::new_checked(&zero_stream(dx), d(0.0)).is_ok(),
            "dx = {dx}"
        );
    }
    // Before the stream origin (−1000 m); the origin itself is fine.
    assert_eq!(
        S::new_checked(&zero_stream(0.25), d(-1000.25)).unwrap_err(),
        StreamError::BeforeOrigin
    );
    assert_eq!(
        S::new_checked(&zero_stream(0.25), Distance(d(-1000.0).0 - 1)).unwrap_err(),
        StreamError::BeforeOrigin
    );
    assert!(S::new_checked(&zero_stream(0.25), d(-1000.0)).is_ok());
    // Beyond the construction fast-forward limit (1e8 samples = 25 000 km at 0.25 m).
    assert_eq!(
        S::new_checked(&zero_stream(0.25), d(3.0e7)).unwrap_err(),
        StreamError::StartTooFar
    );

    let mut s = S::new_checked(&zero_stream(0.25), d(0.0)).unwrap();
    // Nothing generated yet: any read is outside the window.
    assert_eq!(s.at(d(0.0)).unwrap_err(), StreamError::OutsideWindow);
    s.advance(d(0.0), d(2.0)).unwrap();
    assert!(s.at(d(0.0)).is_ok() && s.at(d(2.0)).is_ok() && s.at(d(2.1)).is_ok());
    // The window holds samples 4000 … 4009 (s = 0 … 2.25 m): reads need the next sample.
    assert_eq!(s.span(), (4000, 4010));
    assert_eq!(s.at(d(2.25)).unwrap_err(), StreamError::OutsideWindow);
    assert_eq!(s.at(d(20.0)).unwrap_err(), StreamError::OutsideWindow);
    assert_eq!(s.at(d(-0.1)).unwrap_err(), StreamError::OutsideWindow);
    assert_eq!(s.at(d(-1001.0)).unwrap_err(), StreamError::BeforeOrigin);
    // A span of 10 m at 0.25 m: lo = index(rear) = 4000, hi = index(front) + 1 = 4041,
    // needed = hi − lo + 1 = 42 > 16.
    assert_eq!(
        s.advance(d(0.0), d(10.0)).unwrap_err(),
        StreamError::WindowTooShort { needed: 42 }
    );
    // The largest span that fits: hi − lo + 1 = 16, i.e. front = rear + 14·dx.
    assert!(s.advance(d(0.0), d(3.5)).is_ok());
    assert_eq!(
        s.advance(d(0.0), d(3.75)).unwrap_err(),
        StreamError::WindowTooShort { needed: 17 }
    );
    // Forward, then backwards.
    s.advance(d(10.0), d(12.0)).unwrap();
    assert_eq!(
        s.advance(d(5.0), d(6.0)).unwrap_err(),
        StreamError::OutsideWindow
    );
    assert_eq!(s.at(d(5.0)).unwrap_err(), StreamError::OutsideWindow);
    // The failed calls left the stream usable.
    assert!(s.at(d(11.0)).is_ok());
    s.advance(d(12.0), d(13.0)).unwrap();
    assert!(s.at(d(12.5)).is_ok());
}

// ---------------------------------------------------------------------------- defects

fn defect_err(p: DefectParams) -> DefectErrorKind {
    let e = Defect::<f64>::new_checked(&p, 1, 3).unwrap_err();
    assert_eq!(e.index, 3, "{p:?}");
    e.kind
}

fn cosine(start: f64, wavelength: f64, cycles: u32, amplitude: f64) -> DefectParams {
    DefectParams::Cosine {
        target: Target::Channel(Channel::Vertical),
        start,
        wavelength,
        cycles,
        amplitude,
    }
}

fn sine(start: f64, length: f64, wavelength: f64, amplitude: f64, phase: f64) -> DefectParams {
    DefectParams::Sine {
        target: Target::LeftVertical,
        start,
        length,
        wavelength,
        amplitude,
        phase,
    }
}

fn joints(
    spacing: f64,
    shape: JointShape,
    length: f64,
    amplitude_cv: f64,
    length_cv: f64,
) -> DefectParams {
    DefectParams::Joints {
        vertical: true,
        first: 0.0,
        spacing,
        stagger: spacing / 2.0,
        count: 0,
        shape,
        amplitude: 0.005,
        length,
        amplitude_cv,
        length_cv,
    }
}

#[test]
fn defects_reject_bad_parameters() {
    use DefectErrorKind::*;
    let nan = f64::NAN;
    let cusp = JointShape::Cusp;
    let damped = |z| JointShape::DampedSine { damping: z };
    // Not finite (or not representable as a position, |x| ≥ 2e9 m), in every field.
    for p in [
        cosine(nan, 3.0, 1, 0.01),
        cosine(0.0, nan, 1, 0.01),
        cosine(0.0, 3.0, 1, nan),
        cosine(3.0e9, 3.0, 1, 0.01),
        cosine(0.0, 3.0, 1, f64::INFINITY),
        sine(0.0, nan, 3.0, 0.01, 0.0),
        sine(0.0, 10.0, 3.0, 0.01, nan),
        joints(nan, cusp, 1.0, 0.0, 0.0),
        joints(12.0, cusp, nan, 0.0, 0.0),
        joints(12.0, cusp, 1.0, nan, 0.0),
        joints(12.0, damped(nan), 1.0, 0.0, 0.0),
    ] {
        assert_eq!(defect_err(p), NotFinite, "{p:?}");
    }
    // Lengths ≤ 0.
    for p in [
        cosine(0.0, 0.0, 1, 0.01),
        cosine(0.0, -3.0, 1, 0.01),
        sine(0.0, 0.0, 3.0, 0.01, 0.0),
        sine(0.0, 10.0, 0.0, 0.01, 0.0),
        joints(0.0, cusp, 1.0, 0.0, 0.0),
        joints(12.0, cusp, 0.0, 0.0, 0.0),
        joints(12.0, cusp, -1.0, 0.0, 0.0),
    ] {
        assert_eq!(defect_err(p), BadLength, "{p:?}");
    }
    assert_eq!(defect_err(cosine(0.0, 3.0, 0, 0.01)), ZeroCycles);
    // Overlap: support ℓ (cusp) or 3ℓ (damped sine), doubled with a random length, beyond
    // half the spacing.
    for p in [
        joints(12.0, cusp, 6.01, 0.0, 0.0),
        joints(12.0, damped(0.3), 2.01, 0.0, 0.0),
        joints(12.0, cusp, 3.01, 0.0, 0.1),
        joints(12.0, damped(0.3), 1.01, 0.0, 0.1),
    ] {
        assert_eq!(defect_err(p), JointsOverlap, "{p:?}");
    }
    for p in [
        joints(12.0, cusp, 6.0, 0.0, 0.0),
        joints(12.0, damped(0.3), 2.0, 0.0, 0.0),
        joints(12.0, cusp, 3.0, 0.5, 0.1),
        joints(12.0, cusp, 3.01, 0.5, 0.0),
    ] {
        assert!(Defect::<f64>::new_checked(&p, 1, 0).is_ok(), "{p:?}");
    }
    // Coefficients of variation outside 0–1, damping outside (0, 2].
    for p in [
        joints(12.0, cusp, 1.0, 1.5, 0.0),
        joints(12.0, cusp, 1.0, 0.0, 1.5),
        joints(12.0, cusp, 1.0, -0.1, 0.0),
        joints(12.0, damped(0.0), 1.0, 0.0, 0.0),
        joints(12.0, damped(-0.3), 1.0, 0.0, 0.0),
        joints(12.0, damped(2.5), 1.0, 0.0, 0.0),
    ] {
        assert_eq!(defect_err(p), BadVariation, "{p:?}");
    }
    assert!(Defect::<f64>::new_checked(&joints(12.0, damped(2.0), 1.0, 1.0, 0.0), 1, 0).is_ok());
    // The index is clamped to u8.
    assert_eq!(
        Defect::<f64>::new_checked(&cosine(0.0, 0.0, 1, 0.01), 0, 1000)
            .unwrap_err()
            .index,
        255
    );

    // Through Track::new_checked: the index of the bad defect; more than 16 → TooMany at 16.
    let stream = StreamParams {
        spectra: [None; 4],
        dx: 0.25,
        seed: 0,
    };
    let good = cosine(10.0, 3.0, 1, 0.01);
    let mut list = vec![good; 5];
    list[3] = cosine(10.0, 3.0, 0, 0.01);
    let p = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream,
        defects: &list,
    };
    assert_eq!(
        Track::<f64, 64>::new_checked(&p, d(0.0)).unwrap_err(),
        TrackError::Defect(DefectError {
            index: 3,
            kind: ZeroCycles
        })
    );
    let list = vec![good; 17];
    let p = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream,
        defects: &list,
    };
    assert_eq!(
        Track::<f64, 64>::new_checked(&p, d(0.0)).unwrap_err(),
        TrackError::Defect(DefectError {
            index: 16,
            kind: TooMany
        })
    );
    let p = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream,
        defects: &list[..16],
    };
    assert!(Track::<f64, 64>::new_checked(&p, d(0.0)).is_ok());
}

/// Largest |L_d·L_dᵀ − (P − Φ·P·Φᵀ)| over the largest |P − Φ·P·Φᵀ| entry, and the
/// stationary output variance of the *discrete* recursion x ← Φx + L_d·ξ over the design
/// variance C·P·Cᵀ. For a stable system with stationary covariance P (closed-form
/// Lyapunov solution), the exact discrete noise covariance is Q_d = P − Φ·P·Φᵀ, so both
/// numbers measure the exactness of the discretisation independently of how Q_d was
/// computed.
// Index loops mirror the matrix equations (as in the kernel).
#[allow(clippy::needless_range_loop)]
fn discretisation_error(fd: &FilterDesign) -> (f64, f64) {
    let n = fd.order;
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    let mut q = [[0.0; 4]; 4];
    for i in 0..n {
        for j in 0..n {
            let mut fpf = 0.0;
            for a in 0..n {
                for b in 0..n {
                    fpf += fd.phi[i][a] * fd.p_inf[a][b] * fd.phi[j][b];
                }
            }
            for k in 0..n {
                q[i][j] += fd.l_d[i][k] * fd.l_d[j][k];
            }
            let exact = fd.p_inf[i][j] - fpf;
            worst = worst.max((q[i][j] - exact).abs());
            scale = scale.max(exact.abs());
        }
    }
    // Discrete Lyapunov P_d = Φ·P_d·Φᵀ + Q_d by fixed-point iteration from P (the slowest
    // pole 0.0206 rad/m at dx ≥ 0.25 m contracts by ≤ 0.995 per step: 20 000 steps
    // converge to 1e-40).
    let mut p = fd.p_inf;
    for _ in 0..20_000 {
        let mut np = q;
        for i in 0..n {
            for j in 0..n {
                for a in 0..n {
                    for b in 0..n {
                        np[i][j] += fd.phi[i][a] * p[a][b] * fd.phi[j][b];
                    }
                }
            }
        }
        p = np;
    }
    let mut v = 0.0;
    for i in 0..n {
        for j in 0..n {
            v += fd.c[i] * p[i][j] * fd.c[j];
        }
    }
    (worst / scale, v / fd.variance)
}

/// The spectra of the accuracy checks: every preset channel, and band-limited forms
/// with the short-wavelength pole Ω_hi = 2π/1.5 m = 4.19 rad/m.
fn accuracy_spectra(band_limited: bool) -> Vec<(String, RationalPsd)> {
    let mut out = Vec::new();
    for p in [
        Preset::Fra(1),
        Preset::Fra(4),
        Preset::Fra(6),
        Preset::ErriLow,
        Preset::ErriHigh,
    ] {
        for ch in Channel::ALL {
            let psd = p.psd(ch, 304.8).unwrap();
            if band_limited {
                out.push((
                    format!("{p:?} {} band-limited 1.5 m", ch.name()),
                    psd.band_limited(1.5).unwrap(),
                ));
            } else {
                out.push((format!("{p:?} {}", ch.name()), psd));
            }
        }
    }
    if band_limited {
        // The CMU two-pole form with corners at λ = 305 m and 1.5 m.
        let w = 2.0 * std::f64::consts::PI;
        out.push((
            "two-pole 305 m / 1.5 m".into(),
            RationalPsd::two_pole(1e-7, 0.0206, w / 1.5).unwrap(),
        ));
    }
    out
}

const ACCURACY_DX: [f64; 10] = [0.25, 1.0, 2.5, 5.0, 6.0, 7.0, 8.0, 9.0, 9.5, 10.0];

#[test]
fn filter_discretisation_is_exact_for_the_presets() {
    // Tolerance 1e-9 (relative): the design is f64 and documented as exact; in the benign
    // range the identity holds to ≈ 1e-12 (largest pole·dx = 8.2 here).
    let mut worst = (0.0f64, 0.0f64);
    for (name, psd) in accuracy_spectra(false) {
        for dx in ACCURACY_DX {
            let fd = FilterDesign::new(&psd, dx).unwrap();
            let (q, v) = discretisation_error(&fd);
            worst = (worst.0.max(q), worst.1.max((v - 1.0).abs()));
            assert!(
                q < 1e-9 && (v - 1.0).abs() < 1e-9,
                "{name} dx = {dx}: Q_d error {q:e}, variance ratio {v}"
            );
        }
    }
    eprintln!(
        "presets: worst Q_d error {:.2e}, worst |variance ratio − 1| {:.2e}",
        worst.0, worst.1
    );
}

#[test]
fn filter_discretisation_is_exact_or_rejected() {
    // Either the design is rejected (IllConditioned) or it is exact to 1e-6 (four orders
    // below the ≈ 1 % a long record resolves statistically; the presets reach 1e-12), for every
    // spacing the stream accepts (≤ 10 m). Band-limited spectra (Ω_hi = 4.19 rad/m) at
    // dx = 6 … 10 m put pole·dx at 25 … 42, where the Van Loan block e^{−AΔx} ≈ e^{pΔx}
    // is ~1e18 and the top-right block loses all precision before it is multiplied back
    // by Φ ≈ e^{−pΔx}.
    let mut failures = Vec::new();
    for (name, psd) in accuracy_spectra(true) {
        for dx in ACCURACY_DX {
            match FilterDesign::new(&psd, dx) {
                Err(FilterError::IllConditioned) => {}
                Err(e) => panic!("{name} dx = {dx}: unexpected {e:?}"),
                Ok(fd) => {
                    let (q, v) = discretisation_error(&fd);
                    if !(q < 1e-6 && (v - 1.0).abs() < 1e-6) {
                        failures.push(format!(
                            "{name} dx = {dx}: Q_d error {q:.2e}, variance ratio {v:.6}"
                        ));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "accepted but inexact:\n{}",
        failures.join("\n")
    );
}

// -------------------------------------------------------------------------- scenario

const FILE: &str = "bad.toml";

/// The Display of the first error from parsing `text` and converting every part.
fn scenario_error(text: &str) -> String {
    let path = Path::new(FILE);
    let sc = match Scenario::parse(text, path) {
        Ok(sc) => sc,
        Err(e) => return e.to_string(),
    };
    if let Err(e) = sc.sections(path) {
        return e.to_string();
    }
    if let Err(e) = sc.stream_params(path) {
        return e.to_string();
    }
    if let Err(e) = sc.defect_params(path) {
        return e.to_string();
    }
    panic!("accepted:\n{text}");
}

/// The `line:column` after "bad.toml:" in a message, if any.
fn position(msg: &str) -> Option<(usize, usize)> {
    let rest = msg.strip_prefix(FILE)?.strip_prefix(':')?;
    let mut it = rest.splitn(3, ':');
    let line = it.next()?.parse().ok()?;
    let col = it.next()?.parse().ok()?;
    Some((line, col))
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} lacks {p:?}");
    }
}

#[test]
fn scenario_errors_name_file_position_field_and_reason() {
    // A valid scenario converts without error (control).
    let good = "name = \"ok\"\nseed = 3\n[track]\nrail_centres = \"1500 mm\"\n\
                [[track.sections]]\nkind = \"tangent\"\nlength = \"100 m\"\n\
                [[track.sections]]\nkind = \"spiral\"\nlength = \"50 m\"\nlaw = \"quadratic\"\n\
                [[track.sections]]\nkind = \"curve\"\nlength = \"200 m\"\nradius = \"500 m\"\ndirection = \"right\"\ncant = \"100 mm\"\n\
                [irregularities]\nspectrum = \"fra-4\"\n\
                [[defects]]\nkind = \"s2-case\"\ncode = \"T41\"\n";
    let path = Path::new(FILE);
    let sc = Scenario::parse(good, path).unwrap();
    let sections = sc.sections(path).unwrap();
    assert_eq!(
        sections[2],
        SectionParams::Curve {
            length: 200.0,
            radius: -500.0,
            cant: 0.1,
            gradient: 0.0
        }
    );
    assert_eq!(sc.stream_params(path).unwrap().seed, 3);
    assert_eq!(sc.defect_params(path).unwrap().len(), 1);

    // Unknown top-level field: its line and column, and its name.
    let m = scenario_error("seed = 1\nspeeed = 3\n");
    assert_eq!(position(&m), Some((2, 1)), "{m}");
    assert_has(&m, &["bad.toml:2:1", "speeed", "unknown field"]);
    // Unknown field in a table.
    let m = scenario_error("[run]\ndistance = \"100 m\"\nstrat = 3\n");
    assert_eq!(position(&m), Some((3, 1)), "{m}");
    assert_has(&m, &["run.strat", "unknown field `strat`"]);
    // Unknown field in a section (an internally tagged table): a position and the name.
    let m = scenario_error(
        "[track]\n[[track.sections]]\nkind = \"tangent\"\nlength = \"100 m\"\nlenght = 5\n",
    );
    assert!(position(&m).is_some(), "{m}");
    assert_has(&m, &["track.sections[0]", "unknown field `lenght`"]);
    // … and in a defect.
    let m = scenario_error(
        "[[defects]]\nkind = \"cosine\"\ntarget = \"vertical\"\nstart = \"1 m\"\nwavelength = \"3 m\"\namplitude = \"0.01 m\"\ncycle = 2\n",
    );
    assert!(position(&m).is_some(), "{m}");
    assert_has(&m, &["defects[0]", "unknown field `cycle`"]);

    // Wrong unit.
    let m = scenario_error("[[track.sections]]\nkind = \"tangent\"\nlength = \"3 furlong\"\n");
    assert!(position(&m).is_some(), "{m}");
    assert_has(&m, &["unknown length unit 'furlong'", "track.sections[0]"]);
    let m = scenario_error("[run]\ndistance = \"3 furlong\"\n");
    assert_eq!(position(&m), Some((2, 12)), "{m}");
    assert_has(&m, &["run.distance", "unknown length unit 'furlong'"]);
    let m = scenario_error(
        "[[track.sections]]\nkind = \"curve\"\nlength = \"100 m\"\nradius = \"500 m\"\ncant = \"3 kg\"\n",
    );
    assert_has(&m, &["unknown length unit 'kg'"]);

    // Missing required field: a curve without a length.
    let m = scenario_error("[[track.sections]]\nkind = \"curve\"\nradius = \"500 m\"\n");
    assert!(position(&m).is_some(), "{m}");
    assert_has(&m, &["missing field `length`", "track.sections[0]"]);

    // Unknown spectrum, channel.
    let m = scenario_error("[irregularities]\nspectrum = \"fra-9\"\n");
    assert_has(&m, &["bad.toml", "irregularities.spectrum", "'fra-9'"]);
    let m = scenario_error("[irregularities]\nspectrum = \"fra-4\"\nchannels = [\"twist\"]\n");
    assert_has(&m, &["irregularities.channels", "'twist'"]);

    // A curve with both radius and degree (and with neither).
    let m = scenario_error(
        "[[track.sections]]\nkind = \"curve\"\nlength = \"100 m\"\nradius = \"500 m\"\ndegree = 2.5\n",
    );
    assert_has(
        &m,
        &[
            "bad.toml",
            "track.sections[0].radius",
            "exactly one of `radius` and `degree`",
        ],
    );
    let m = scenario_error(
        "[[track.sections]]\nkind = \"tangent\"\nlength = \"1 m\"\n[[track.sections]]\nkind = \"curve\"\nlength = \"100 m\"\n",
    );
    assert_has(&m, &["track.sections[1].radius", "exactly one of"]);
    // cant = "balanced" without speed.
    let m = scenario_error(
        "[[track.sections]]\nkind = \"curve\"\nlength = \"100 m\"\nradius = \"500 m\"\ncant = \"balanced\"\n",
    );
    assert_has(&m, &["track.sections[0].speed", "needs `speed`"]);

    // Defects: unknown S2 code, joint shape, direction.
    let m = scenario_error("[[defects]]\nkind = \"s2-case\"\ncode = \"T99\"\n");
    assert_has(&m, &["defects[0].code", "unknown S2 case 'T99'"]);
    let m = scenario_error(
        "[[defects]]\nkind = \"joints\"\nspacing = \"12 m\"\namplitude = \"5 mm\"\nlength = \"1 m\"\nshape = \"zigzag\"\n",
    );
    assert_has(&m, &["defects[0].shape", "'zigzag'"]);
    let m = scenario_error(
        "[[defects]]\nkind = \"joints\"\nspacing = \"12 m\"\namplitude = \"5 mm\"\nlength = \"1 m\"\ndirection = \"up\"\n",
    );
    assert_has(&m, &["defects[0].direction", "'up'"]);
}

#[test]
fn scenario_section_errors_point_at_the_key() {
    // The module promises file, line, column and field path: inside [[track.sections]] too
    // (sections are read through a flat table, so the key keeps its span).
    let m = scenario_error("[[track.sections]]\nkind = \"tangent\"\nlength = \"3 furlong\"\n");
    assert_eq!(position(&m).map(|p| p.0), Some(3), "{m}");
    assert_has(&m, &["track.sections[0].length"]);
    let m = scenario_error(
        "[track]\n[[track.sections]]\nkind = \"tangent\"\nlength = \"100 m\"\nlenght = 5\n",
    );
    assert_eq!(position(&m).map(|p| p.0), Some(5), "{m}");
}

/// A run that blows up says where, what and why (issue 18): R 50 m without cant at
/// 200 km/h (61.7 m/s² unbalanced) diverges; the error names the step, time, position and
/// speed, the state by body and motion, and the curve's unbalanced lateral acceleration
/// as the likely cause. Measured on the 0.15 cone: ws1.roll_dot at step 27 364
/// (s = 304 m); on S1002 the run does not diverge within 600 m.
#[test]
fn a_diverged_run_names_the_state_the_place_and_the_likely_cause() {
    let text = "name = \"r50\"\n[[track.sections]]\nkind = \"tangent\"\nlength = \"100 m\"\n\
                [[track.sections]]\nkind = \"spiral\"\nlength = \"50 m\"\n\
                [[track.sections]]\nkind = \"curve\"\nlength = \"500 m\"\nradius = \"50 m\"\n\
                [vehicle]\npreset = \"manchester\"\nconicity = 0.15\n[solver]\ndt = \"0.2 ms\"\n\
                [run]\nspeed = \"200 km/h\"\ndistance = \"600 m\"\n";
    let path = Path::new("r50.toml");
    let sc = Scenario::parse(text, path).unwrap();
    let Err(e) = railsim_harness::runner::run_with_traces::<f64>(&sc, path, None, &[]) else {
        panic!("the run should diverge");
    };
    let m = format!("{e:#}");
    // Which state overflows first is the divergence's detail (a velocity until the spin
    // was integrated exponentially, the contact energy's integral since): it is named.
    assert!(
        ["velocity", "displacement", "the accumulated contact energy"]
            .iter()
            .any(|k| m.contains(k)),
        "{m}"
    );
    assert_has(
        &m,
        &[
            "the simulation diverged",
            "km/h",
            "R 50 m, cant 0 mm",
            "unbalanced lateral acceleration of 61.7 m/s²",
        ],
    );
    // Checked up front too (a warning: a study of exactly this is legitimate): the
    // curve, where it starts, and its unbalanced acceleration at the run's speed; no
    // fixture is warned about.
    let w = railsim_harness::runner::impossible_curves(
        &railsim_harness::runner::Setup::new(&sc, path).unwrap(),
    );
    assert_eq!(w.len(), 1, "{w:?}");
    assert_has(
        &w[0],
        &[
            "curve 3 at 150 m (R 50 m, cant 0 mm) at 200.0 km/h",
            "61.7 m/s²",
        ],
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios");
    for f in std::fs::read_dir(&dir).unwrap() {
        let f = f.unwrap().path();
        let fx = Scenario::load(&f).unwrap();
        if fx.vehicle.is_some() {
            let setup = railsim_harness::runner::Setup::new(&fx, &f).unwrap();
            assert!(
                railsim_harness::runner::impossible_curves(&setup).is_empty(),
                "{f:?}"
            );
        }
    }
    // The position is past the spiral's end at 150 m: inside the curve.
    let s_at: f64 = m
        .split(", s = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("a position");
    assert!(s_at > 150.0 && s_at < 650.0, "{m}");
}

/// Errors found after parsing (validation) point at the field like parse errors do and
/// echo what was written (issue 18): `distance = "-5 m"` gives
/// `FILE:6:12: field `run.distance`: must be finite and > 0 (it is "-5 m")`.
#[test]
fn validation_errors_point_at_the_field_and_echo_the_value() {
    let dir = std::env::temp_dir().join(format!("railsim-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("d.toml");
    std::fs::write(
        &file,
        "name = \"d\"\n[vehicle]\npreset = \"manchester\"\n[run]\nspeed = \"100 km/h\"\ndistance = \"-5 m\"\n",
    )
    .unwrap();
    let sc = Scenario::load(&file).unwrap();
    let e = railsim_harness::runner::Setup::new(&sc, &file).unwrap_err();
    let m = format!("{e:#}");
    assert_has(
        &m,
        &[
            "d.toml:6:12",
            "field `run.distance`",
            "must be finite and > 0",
            "(it is \"-5 m\")",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
