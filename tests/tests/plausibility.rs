//! Plausibility envelopes (`railsim_kernel::envelope`, issue 7 / fuzz finding F2): every
//! class of bound rejects a value just outside it with the field's name, the value and
//! the range, and accepts the bound itself; a step above the speed envelope is rejected
//! with nothing changed, in both models and both precisions.

use railsim_kernel::Real;
use railsim_kernel::envelope::{self as env, Envelope, OutOfRange};
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{AdhesionZone, N_CHANNELS, SimError, SimParams, Simulation};
use railsim_kernel::speed::{SpeedError, SpeedProfile};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::defects::{
    Defect, DefectError, DefectErrorKind, DefectField, DefectParams, JointShape, Target,
};
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::vehicle::characteristic::Characteristic;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::{ParamError, ParamErrorKind, VehicleParams};

type Set = fn(&mut VehicleParams, f64);

/// One field: its name, how to set it, its envelope, whether 0 is allowed besides the
/// envelope, and the values inside the envelope that the other checks accept (the bounds
/// themselves where they are consistent with the rest of the vehicle).
struct Case {
    field: &'static str,
    set: Set,
    env: Envelope,
    zero_ok: bool,
    inside: &'static [f64],
}

fn out_of_range(field: &'static str, value: f64, envelope: Envelope) -> ParamError {
    ParamError {
        field,
        kind: ParamErrorKind::OutOfRange(OutOfRange { value, envelope }),
    }
}

/// `c!(preset, "field", [path from the vehicle], ENVELOPE, [inside values])`; `c0!` when
/// 0 is allowed too.
macro_rules! c {
    ($p:expr, $name:literal, [$($path:tt)+], $env:expr, $inside:expr) => {
        (
            $p as fn() -> VehicleParams,
            Case {
                field: $name,
                set: |v: &mut VehicleParams, x: f64| v.$($path)+ = x,
                env: $env,
                zero_ok: false,
                inside: &$inside,
            },
        )
    };
}
macro_rules! c0 {
    ($($t:tt)+) => {{
        let (p, c) = c!($($t)+);
        (p, Case { zero_ok: true, ..c })
    }};
}

/// Each field on the preset it exists on (bolster fields on UIC-Z, yaw-damper series
/// stiffness on the EMU, everything else on Manchester).
/// Manchester on its former cone: the cone's own envelopes (the preset runs on S1002).
fn mc() -> VehicleParams {
    VehicleParams::manchester().with_cone()
}

#[rustfmt::skip]
fn cases() -> Vec<(fn() -> VehicleParams, Case)> {
    use env::*;
    use VehicleParams as V;
    let (m, u, e) = (V::manchester, V::uic_z, V::emu);
    vec![
        // Masses and inertias.
        c!(m, "carbody.mass", [carbody.mass], MASS, [1.0, 1e6]),
        c!(m, "bogie.mass", [bogie.mass], MASS, [1.0, 1e6]),
        c!(m, "wheelset.mass", [wheelset.mass], MASS, [1.0, 1e6]),
        c!(u, "bolster.mass", [bolster.as_mut().unwrap().mass], MASS, [1.0, 1e6]),
        c!(m, "carbody.ixx", [carbody.ixx], INERTIA, [0.01, 1e9]),
        c!(m, "bogie.iyy", [bogie.iyy], INERTIA, [0.01, 1e9]),
        c!(m, "wheelset.izz", [wheelset.izz], INERTIA, [0.01, 1e9]),
        c!(u, "bolster.izz", [bolster.as_mut().unwrap().izz], INERTIA, [0.01, 1e9]),
        // Heights (the bounds where the ordering of the bodies allows them).
        c!(m, "carbody.cg_height", [carbody.cg_height], HEIGHT, [0.61, 6.0]),
        c!(m, "bogie.cg_height", [bogie.cg_height], HEIGHT, [0.01, 1.79]),
        c!(m, "wheelset.cg_height", [wheelset.cg_height], HEIGHT, [0.01, 1.1]),
        c!(m, "primary.height", [primary.height], HEIGHT, [0.01, 0.82]),
        c!(m, "secondary.height", [secondary.height], HEIGHT, [0.47, 6.0]),
        c!(m, "yaw_damper.height", [yaw_damper.height], HEIGHT, [0.01, 6.0]),
        // Lengths and geometry.
        c!(m, "wheel_radius", [wheel_radius], WHEEL_RADIUS, [0.1, 1.5]),
        c!(m, "bogie_semi_spacing", [bogie_semi_spacing], LENGTH, [1.29, 50.0]),
        c!(m, "semi_wheelbase", [semi_wheelbase], LENGTH, [0.1, 9.4]),
        c!(m, "primary.semi_spacing", [primary.semi_spacing], SEMI_SPACING, [0.5, 3.0]),
        c!(m, "secondary.semi_spacing", [secondary.semi_spacing], SEMI_SPACING, [0.05, 3.0]),
        c!(m, "yaw_damper.semi_spacing", [yaw_damper.semi_spacing], SEMI_SPACING, [0.05, 3.0]),
        // Stiffness.
        c!(m, "primary.k.x", [primary.k[0]], STIFFNESS, [1.0, 1e11]),
        c!(m, "primary.k.z", [primary.k[2]], STIFFNESS, [1.0, 1e11]),
        c!(m, "secondary.k.y", [secondary.k[1]], STIFFNESS, [1.0, 1e11]),
        c!(m, "track.k.lateral", [track.k[0]], STIFFNESS, [1.0, 1e11]),
        c!(m, "track.k.vertical", [track.k[1]], STIFFNESS, [1.0, 1e11]),
        c!(m, "contact.flange_stiffness", [contact.flange_stiffness], STIFFNESS, [1.0, 1e11]),
        c!(u, "bolster.pivot_k", [bolster.as_mut().unwrap().pivot_k], STIFFNESS, [1.0, 1e11]),
        c0!(e, "yaw_damper.series_stiffness", [yaw_damper.series_stiffness], STIFFNESS, [0.0, 1.0, 1e11]),
        c0!(m, "interaxle.shear", [interaxle.shear], STIFFNESS, [0.0, 1.0, 1e11]),
        c!(m, "anti_roll", [anti_roll], ROTATIONAL_STIFFNESS, [0.0, 1e10]),
        c!(m, "secondary_yaw", [secondary_yaw], ROTATIONAL_STIFFNESS, [0.0, 1e10]),
        c!(m, "interaxle.bending", [interaxle.bending], ROTATIONAL_STIFFNESS, [0.0, 1e10]),
        c!(u, "bolster.yaw_k", [bolster.as_mut().unwrap().yaw_k], ROTATIONAL_STIFFNESS, [0.0, 1e10]),
        // Damping.
        c!(m, "primary.c.z", [primary.c[2]], DAMPING, [0.0, 1e8]),
        c!(m, "secondary.c.y", [secondary.c[1]], DAMPING, [0.0, 1e8]),
        c!(m, "yaw_damper.c", [yaw_damper.c], DAMPING, [0.0, 1e8]),
        c!(m, "track.c.lateral", [track.c[0]], DAMPING, [0.0, 1e8]),
        c!(m, "contact.damping", [contact.damping], DAMPING, [0.0, 1e8]),
        c!(m, "contact.flange_damping", [contact.flange_damping], DAMPING, [0.0, 1e8]),
        c!(u, "bolster.pivot_c", [bolster.as_mut().unwrap().pivot_c], DAMPING, [0.0, 1e8]),
        c!(u, "bolster.yaw_c", [bolster.as_mut().unwrap().yaw_c], ROTATIONAL_DAMPING, [0.0, 1e8]),
        // Rail masses: 0 (massless) or inside the envelope.
        c0!(m, "track.mass.lateral", [track.mass[0]], RAIL_MASS, [0.0, 1.0, 1e4]),
        c0!(m, "track.mass.vertical", [track.mass[1]], RAIL_MASS, [0.0, 1.0, 1e4]),
        // Contact, material and friction.
        c!(m, "contact.rail_radius", [contact.rail_radius], RAIL_RADIUS, [0.01, 10.0]),
        c!(m, "contact.young", [contact.young], MODULUS, [1e9, 1e12]),
        c!(m, "contact.shear", [contact.shear], MODULUS, [1e9, 1e12]),
        c!(m, "contact.friction", [contact.friction], FRICTION, [0.01, 2.0]),
        c!(mc, "contact.profile.r0", [contact.profile.conical().r0], WHEEL_RADIUS, [0.1, 1.5]),
        c!(mc, "contact.profile.flange_clearance", [contact.profile.conical().flange_clearance],
           FLANGE_CLEARANCE, [1e-4, 0.05]),
        c!(mc, "contact.profile.flange_radius_drop", [contact.profile.conical().flange_radius_drop],
           FLANGE_DROP, [0.0, 0.05]),
    ]
}

/// The presets' conical profile, mutably.
trait ConicalMut {
    fn conical(&mut self) -> &mut railsim_kernel::contact::profile::Conical<f64>;
}
impl ConicalMut for railsim_kernel::contact::profile::Profile<f64, 64> {
    fn conical(&mut self) -> &mut railsim_kernel::contact::profile::Conical<f64> {
        match self {
            railsim_kernel::contact::profile::Profile::Conical(c) => c,
            _ => panic!("a conical profile (mc)"),
        }
    }
}

#[test]
fn every_vehicle_envelope_rejects_just_outside_and_accepts_its_bounds() {
    let cases = cases();
    for (preset, c) in &cases {
        let with = |x: f64| {
            let mut v = preset();
            (c.set)(&mut v, x);
            v.validate()
        };
        // Just outside: above the maximum; below the minimum where the minimum is > 0
        // (below 0 the sign checks answer first), and between 0 and the minimum for
        // fields where 0 means "absent".
        let mut outside = vec![c.env.max.next_up(), c.env.max * 10.0];
        if c.env.min > 0.0 {
            outside.push(c.env.min.next_down());
            if !c.zero_ok {
                outside.push(c.env.min / 10.0);
            } else {
                outside.push(c.env.min / 2.0);
            }
        }
        for x in outside {
            assert_eq!(
                with(x),
                Err(out_of_range(c.field, x, c.env)),
                "{} = {x}",
                c.field
            );
            // The message names the field, the value and the range.
            let msg = with(x).unwrap_err().to_string();
            assert!(
                msg.contains(c.field) && msg.contains("plausibility envelope"),
                "{msg}"
            );
        }
        for &x in c.inside {
            assert_eq!(with(x), Ok(()), "{} = {x} is inside", c.field);
        }
        // Non-finite values keep their own error (a profile's, at model construction).
        if !c.field.starts_with("contact.profile") {
            assert_eq!(
                with(f64::NAN).map_err(|e| e.kind),
                Err(ParamErrorKind::NotFinite),
                "{}",
                c.field
            );
        }
    }
    eprintln!("{} vehicle fields checked", cases.len());
    // Every preset passes.
    for v in [
        VehicleParams::manchester(),
        VehicleParams::uic_z(),
        VehicleParams::emu(),
        VehicleParams::us_transit(),
    ] {
        assert_eq!(v.validate(), Ok(()));
    }
}

#[test]
fn envelope_messages_are_readable() {
    let mut v = VehicleParams::manchester();
    v.carbody.mass = 3.549_017_208_474_643e134;
    assert_eq!(
        v.validate().unwrap_err().to_string(),
        "vehicle parameter `carbody.mass` = 3.549017208474643e134 kg is outside its \
         plausibility envelope 1 ..= 1e6 kg"
    );
    let mut v = VehicleParams::manchester();
    v.contact.friction = 2.5;
    assert_eq!(
        v.validate().unwrap_err().to_string(),
        "vehicle parameter `contact.friction` = 2.5 is outside its plausibility envelope \
         0.01 ..= 2"
    );
}

#[test]
fn characteristic_slopes_are_bounded_as_stiffness_and_damping() {
    // Steepest segment 5e10 N / 0.5 m = 1e11 N/m: the bound; a hair above is rejected.
    let bump = |f: f64| Characteristic::new_checked(&[(0.5, f)]).unwrap();
    let mut v = VehicleParams::manchester();
    v.bump_stop = bump(5.0e10);
    assert_eq!(v.validate(), Ok(()));
    v.bump_stop = bump(5.000_001e10);
    let slope = 5.000_001e10 / 0.5;
    assert_eq!(
        v.validate(),
        Err(out_of_range(
            "bump_stop",
            slope,
            Envelope::new(0.0, 1e11, "N/m")
        ))
    );
    // A lateral damper: 5e7 N at 0.5 m/s = 1e8 N·s/m.
    let mut v = VehicleParams::manchester();
    v.secondary_dampers[1] = Some(bump(5.0e7));
    assert_eq!(v.validate(), Ok(()));
    v.secondary_dampers[1] = Some(bump(5.000_001e7));
    assert_eq!(
        v.validate(),
        Err(out_of_range(
            "secondary_dampers.y",
            5.000_001e7 / 0.5,
            env::DAMPING
        ))
    );
}

fn track(spectra: bool) -> TrackParams<'static> {
    let mut s = [None; 4];
    if spectra {
        for ch in Channel::ALL {
            s[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
        }
    }
    TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream: StreamParams {
            spectra: s,
            dx: 0.25,
            seed: 7,
        },
        defects: &[],
    }
}

fn sim_params<'a>(v: &'a VehicleParams, zones: &'a [AdhesionZone]) -> SimParams<'a> {
    SimParams {
        vehicle: v,
        track: track(true),
        dt: 2.5e-4,
        start: 0.0,
        min_speed: 10.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
        adhesion_zones: zones,
    }
}

fn sim_out(field: &'static str, value: f64, envelope: Envelope) -> SimError {
    SimError::OutOfRange {
        field,
        range: OutOfRange { value, envelope },
    }
}

#[test]
fn sim_params_envelopes_both_models() {
    let v = VehicleParams::manchester().with_cone(); // envelopes, not the profile: the cone's steps
    let full = |p: &SimParams<'_>| Simulation::<f64, 128>::new_checked(p).err();
    let lat = |p: &SimParams<'_>| LateralSimulation::<f64, 128>::new_checked(p).err();
    let base = sim_params(&v, &[]);
    // The lowest speed: 200 m/s is accepted (at a small enough dt), above is not.
    let p = SimParams {
        min_speed: 200.0,
        ..base
    };
    assert_eq!((full(&p), lat(&p)), (None, None));
    for x in [200.0f64.next_up(), 1e9] {
        let p = SimParams {
            min_speed: x,
            ..base
        };
        assert_eq!(full(&p), Some(sim_out("min_speed", x, env::SPEED)));
        assert_eq!(lat(&p), Some(sim_out("min_speed", x, env::SPEED)));
    }
    // The sensor height: 0 and 6 m accepted, above rejected (both models).
    for x in [0.0, 6.0] {
        let p = SimParams {
            body_sensor_height: x,
            ..base
        };
        assert_eq!((full(&p), lat(&p)), (None, None), "{x}");
    }
    let p = SimParams {
        body_sensor_height: 6.0f64.next_up(),
        ..base
    };
    let e = sim_out("body_sensor_height", 6.0f64.next_up(), env::SENSOR_HEIGHT);
    assert_eq!((full(&p), lat(&p)), (Some(e), Some(e)));
    // Adhesion zones (full model only): μ 0.01 … 2.
    let zone = |mu: f64| {
        [AdhesionZone {
            start: 100.0,
            end: 200.0,
            friction: mu,
        }]
    };
    for mu in [0.01, 2.0] {
        let z = zone(mu);
        assert_eq!(full(&sim_params(&v, &z)), None, "{mu}");
    }
    for mu in [0.01f64.next_down(), 2.0f64.next_up()] {
        let z = zone(mu);
        assert_eq!(
            full(&sim_params(&v, &z)),
            Some(sim_out("adhesion_zones.friction", mu, env::FRICTION))
        );
    }
    // Non-finite and negative values are still BadInput.
    for x in [f64::NAN, -1.0] {
        let p = SimParams {
            min_speed: x,
            ..base
        };
        assert_eq!(full(&p), Some(SimError::BadInput));
    }
}

/// Everything a rejected step must leave as it was: state bits, step counter, time,
/// position and the 146 output channels.
fn fingerprint<T: Real>(state: &[T], steps: u64, t: T, s: i64, ch: &[T; N_CHANNELS]) -> Vec<u64> {
    let mut f: Vec<u64> = state.iter().map(|x| x.to_bits_u64()).collect();
    f.extend([steps, t.to_bits_u64(), s as u64]);
    f.extend(ch.iter().map(|x| x.to_bits_u64()));
    f
}

fn speed_bound_for<T: Real>() {
    let v = VehicleParams::manchester().with_cone(); // envelopes, not the profile: the cone's steps
    let p = sim_params(&v, &[]);
    let at = |speed: f64| Inputs {
        speed: T::from_f64(speed),
        ..Default::default()
    };
    // The largest representable speed above the envelope in T.
    let above = T::from_f64(env::MAX_SPEED).to_f64();
    let above = if T::NAME == "f32" {
        f64::from((above as f32).next_up())
    } else {
        above.next_up()
    };
    macro_rules! check {
        ($sim:expr) => {{
            let mut sim = $sim;
            for _ in 0..40 {
                sim.step(&at(30.0)).unwrap();
            }
            // 200 m/s itself is accepted.
            sim.step(&at(200.0)).unwrap();
            let mut ch = [T::ZERO; N_CHANNELS];
            sim.outputs().unwrap().write_channels(&mut ch);
            let before = fingerprint(
                &sim.state()[..],
                sim.steps(),
                sim.time(),
                sim.position().0,
                &ch,
            );
            for speed in [above, 1.0e3, 1.0e6, 1.0e9] {
                let r = sim.step(&at(speed));
                assert_eq!(
                    r,
                    Err(sim_out("speed", T::from_f64(speed).to_f64(), env::SPEED)),
                    "{} {speed}",
                    T::NAME
                );
                let mut ch = [T::ZERO; N_CHANNELS];
                sim.outputs().unwrap().write_channels(&mut ch);
                let after = fingerprint(
                    &sim.state()[..],
                    sim.steps(),
                    sim.time(),
                    sim.position().0,
                    &ch,
                );
                assert_eq!(
                    before,
                    after,
                    "{} {speed}: a rejected step changed something",
                    T::NAME
                );
            }
            // And it continues at a valid speed.
            sim.step(&at(30.0)).unwrap();
        }};
    }
    check!(Simulation::<T, 128>::new_checked(&p).unwrap());
    check!(LateralSimulation::<T, 128>::new_checked(&p).unwrap());
}

#[test]
fn a_step_above_the_speed_envelope_is_rejected_and_changes_nothing() {
    speed_bound_for::<f64>();
    speed_bound_for::<f32>();
}

#[test]
fn speed_profiles_stay_inside_the_envelope() {
    assert!(SpeedProfile::<f64>::new_checked(&[(0.0, 100.0), (500.0, 200.0)]).is_ok());
    assert_eq!(
        SpeedProfile::<f64>::new_checked(&[(0.0, 100.0), (500.0, 200.0f64.next_up())]),
        Err(SpeedError::Speed)
    );
    // Interpolated speeds never leave [0, 200] m/s (f32 and f64), so a step at any
    // position of a valid profile passes the speed check.
    let pts = [(0.0, 0.3), (0.7, 200.0), (1.9, 0.0), (3.3, 199.999_999)];
    let p32 = SpeedProfile::<f32>::new_checked(&pts).unwrap();
    let p64 = SpeedProfile::<f64>::new_checked(&pts).unwrap();
    for k in 0..4000 {
        let s = railsim_kernel::Distance::from_metres(k as f64 * 1e-3);
        let (a, b) = (p32.at(s).0, p64.at(s).0);
        assert!(
            (0.0..=200.0).contains(&a) && (0.0..=200.0).contains(&b),
            "{k}"
        );
    }
}

fn defect_err(p: DefectParams) -> Result<(), DefectError> {
    Defect::<f64>::new_checked(&p, 1, 0).map(|_| ())
}

fn defect_out(field: DefectField) -> Result<(), DefectError> {
    Err(DefectError {
        index: 0,
        kind: DefectErrorKind::OutOfRange(field),
    })
}

#[test]
fn defect_envelopes() {
    let cosine = |wavelength: f64, amplitude: f64| DefectParams::Cosine {
        target: Target::Channel(Channel::Vertical),
        start: 100.0,
        wavelength,
        cycles: 1,
        amplitude,
    };
    let sine = |wavelength: f64, amplitude: f64| DefectParams::Sine {
        target: Target::LeftLateral,
        start: 100.0,
        length: 1.0e6,
        wavelength,
        amplitude,
        phase: 0.0,
    };
    let joints = |spacing: f64, length: f64, amplitude: f64| DefectParams::Joints {
        vertical: true,
        first: 10.0,
        spacing,
        stagger: 0.0,
        count: 0,
        shape: JointShape::Cusp,
        amplitude,
        length,
        amplitude_cv: 0.0,
        length_cv: 0.0,
    };
    assert_eq!(DefectField::Amplitude.envelope(), env::DEFECT_AMPLITUDE);
    assert_eq!(DefectField::Spacing.envelope(), env::DEFECT_LENGTH);
    for a in [-0.2, 0.2] {
        assert_eq!(defect_err(cosine(3.0, a)), Ok(()));
        assert_eq!(defect_err(sine(3.0, a)), Ok(()));
        assert_eq!(defect_err(joints(12.0, 1.0, a)), Ok(()));
    }
    for a in [0.2f64.next_up(), (-0.2f64).next_down(), 1.0e9] {
        assert_eq!(
            defect_err(cosine(3.0, a)),
            defect_out(DefectField::Amplitude)
        );
        assert_eq!(defect_err(sine(3.0, a)), defect_out(DefectField::Amplitude));
        assert_eq!(
            defect_err(joints(12.0, 1.0, a)),
            defect_out(DefectField::Amplitude)
        );
    }
    for l in [0.01, 1.0e4] {
        assert_eq!(defect_err(cosine(l, 0.01)), Ok(()));
        assert_eq!(defect_err(sine(l, 0.01)), Ok(()));
    }
    for l in [0.01f64.next_down(), 1.0e4f64.next_up()] {
        assert_eq!(
            defect_err(cosine(l, 0.01)),
            defect_out(DefectField::Wavelength)
        );
        assert_eq!(
            defect_err(sine(l, 0.01)),
            defect_out(DefectField::Wavelength)
        );
    }
    assert_eq!(defect_err(joints(1.0e4, 1.0, 0.01)), Ok(()));
    let s = 1.0e4f64.next_up();
    assert_eq!(
        defect_err(joints(s, 1.0, 0.01)),
        defect_out(DefectField::Spacing)
    );
    assert_eq!(defect_err(joints(12.0, 0.01, 0.01)), Ok(()));
    let l = 0.01f64.next_down();
    assert_eq!(
        defect_err(joints(12.0, l, 0.01)),
        defect_out(DefectField::Length)
    );
    let msg = defect_err(cosine(3.0, 0.5)).unwrap_err().to_string();
    assert_eq!(
        msg,
        "defect 0: `amplitude` is outside its plausibility envelope -0.2 ..= 0.2 m"
    );
    // The track reports it for the defect it is.
    let d = [cosine(3.0, 0.01), cosine(3.0, 0.3)];
    let tp = TrackParams {
        defects: &d,
        ..track(false)
    };
    let e =
        railsim_kernel::track::Track::<f64, 128>::new_checked(&tp, railsim_kernel::Distance::ZERO)
            .err()
            .unwrap();
    assert_eq!(
        e,
        railsim_kernel::track::TrackError::Defect(DefectError {
            index: 1,
            kind: DefectErrorKind::OutOfRange(DefectField::Amplitude)
        })
    );
}
