//! A fixed computation shared by the bare-metal smoke image (`firmware/smoke`) and the
//! host (`railsim selftest`), so that CI can compare their hashes bit for bit: 1000
//! samples of an FRA class-4 irregularity stream, 200 steps of the full vehicle and 200
//! of the reduced lateral model on FRA class 6, in precision `T`, hashed with FNV-1a over
//! canonical bits. Also the stress run used for worst-case step costs.

use crate::Distance;
use crate::lateral::LateralSimulation;
use crate::scalar::{Fnv1a, Real};
use crate::sim::{SimParams, Simulation};
use crate::track::TrackParams;
use crate::track::spectrum::{Channel, Preset};
use crate::track::stream::{IrregularityStream, StreamParams};
use crate::vehicle::model::Inputs;
use crate::vehicle::params::VehicleParams;

/// Hash of 1000 stream samples (values and slopes of the four channels), or `None` on error.
pub fn stream_hash<T: Real>() -> Option<u64> {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Preset::Fra(4).psd(ch, 304.8).ok();
    }
    let params = StreamParams {
        spectra,
        dx: 0.25,
        seed: 42,
    };
    let mut s = IrregularityStream::<T, 128>::new_checked(&params, Distance::ZERO).ok()?;
    let mut h = Fnv1a::new();
    for n in 0..1000i64 {
        let here = Distance::from_metres(n as f64 * 0.25);
        s.advance(here, here).ok()?;
        for v in s.at(here).ok()? {
            h.write_real(v.value);
            h.write_real(v.slope);
        }
    }
    Some(h.finish())
}

/// Every self-test hash, named as `railsim selftest`, the firmware image and
/// `kernel/examples/selftest.rs` print them (`selftest NAME HASH`, one line each, in this
/// order; `None`: that computation failed). The one list all three print, so that they
/// cannot drift apart.
pub fn hashes() -> [(&'static str, Option<u64>); 8] {
    [
        ("stream f32", stream_hash::<f32>()),
        ("vehicle f32", vehicle_hash::<f32>()),
        ("stream f64", stream_hash::<f64>()),
        ("vehicle f64", vehicle_hash::<f64>()),
        ("lateral f32", lateral_hash::<f32>()),
        ("lateral f64", lateral_hash::<f64>()),
        ("math f32", Some(math_hash::<f32>())),
        ("math f64", Some(math_hash::<f64>())),
    ]
}

/// Hash of every `Real` transcendental over 4 096 arguments each, in the ranges the kernel
/// uses them (√ and ln of (0, 1e4], exp of [−20, 4], sin/cos/tan/atan of ±2, asin of
/// ±1, atan2, hypot, powf of x^{2/3}, cbrt, floor): the math of a build, fingerprinted.
/// The same on every target for a given build (libm, or the `fast-math` functions:
/// VSQRT.F32 on the MCU against libm's `sqrtf` on the host, micromath's `exp` on both).
pub fn math_hash<T: Real>() -> u64 {
    let mut h = Fnv1a::new();
    for k in 1..=4096i64 {
        let u = T::from_i64(k) / T::from_f64(4096.0); // (0, 1]
        let s = u * T::TWO - T::ONE; // (−1, 1]
        let x = u * T::from_f64(1e4);
        for v in [
            x.sqrt(),
            u.sqrt(),
            x.ln(),
            (u * T::from_f64(24.0) - T::from_f64(20.0)).exp(),
            (s * T::TWO).sin(),
            (s * T::TWO).cos(),
            (s * T::TWO).tan(),
            (s * T::TWO).atan(),
            s.asin(),
            s.atan2(u - T::HALF),
            s.hypot(u),
            (u * T::from_f64(1e-4)).powf(T::from_f64(2.0 / 3.0)),
            (s * x).cbrt(),
            (s * x).floor(),
        ] {
            h.write_real(v);
        }
    }
    h.finish()
}

/// The reference run shared by the self-test, the benchmarks, the instruction-count
/// example and the accuracy test: the Manchester vehicle on FRA class `class`
/// irregularities (all four channels, seed `seed`, 20 m fade-in) over `sections`, at time
/// step `dt` [s], checked for 30 m/s, and its inputs at 30 m/s.
pub fn manchester_on_fra<T: Real>(
    class: u8,
    seed: u64,
    dt: f64,
    sections: &[crate::track::geometry::SectionParams],
) -> Option<(Simulation<'static, T, 128>, Inputs<T>)> {
    full_on_fra(&VehicleParams::manchester(), class, seed, dt, sections)
}

/// [`manchester_on_fra`] on the 0.15 cone the preset had before its S1002 table
/// ([`VehicleParams::with_cone`]): the co-running 0.5 ms configuration the speed benchmarks
/// and `tests/tests/vehicle_accuracy.rs` use (S1002, with both creep points on the
/// 100 kg rails, admits 0.37 ms at 30 m/s).
pub fn manchester_cone_on_fra<T: Real>(
    class: u8,
    seed: u64,
    dt: f64,
    sections: &[crate::track::geometry::SectionParams],
) -> Option<(Simulation<'static, T, 128>, Inputs<T>)> {
    full_on_fra(
        &VehicleParams::manchester().with_cone(),
        class,
        seed,
        dt,
        sections,
    )
}

/// [`manchester_on_fra`] on the quasi-static track: massless rails (lateral in
/// equilibrium with its velocity in the creepage, vertical in series with the Hertz
/// spring; [`crate::vehicle::params::TrackSupport`]), the same supports, on the 0.15
/// cone the preset had before its S1002 table ([`VehicleParams::with_cone`]): the 2 ms
/// configuration the speed benchmarks run (on S1002 the track admits 2.38 ms at 30 m/s).
pub fn manchester_quasi_static_on_fra<T: Real>(
    class: u8,
    seed: u64,
    dt: f64,
    sections: &[crate::track::geometry::SectionParams],
) -> Option<(Simulation<'static, T, 128>, Inputs<T>)> {
    let mut v = VehicleParams::manchester().with_cone();
    v.track.mass = [0.0, 0.0];
    full_on_fra(&v, class, seed, dt, sections)
}

/// The full model of vehicle `v` on the track of [`manchester_on_fra`], inputs at 30 m/s.
pub fn full_on_fra<T: Real>(
    v: &VehicleParams,
    class: u8,
    seed: u64,
    dt: f64,
    sections: &[crate::track::geometry::SectionParams],
) -> Option<(Simulation<'static, T, 128>, Inputs<T>)> {
    let sim = Simulation::<T, 128>::new_checked(&fra_params(v, class, seed, dt, sections)?).ok()?;
    Some((sim, inputs_30()))
}

/// The reduced lateral model ([`crate::lateral`]) of the Manchester vehicle with
/// first-order lateral rails, on the same track as [`manchester_on_fra`].
pub fn lateral_on_fra<T: Real>(
    class: u8,
    seed: u64,
    dt: f64,
    sections: &[crate::track::geometry::SectionParams],
) -> Option<(LateralSimulation<T, 128>, Inputs<T>)> {
    // First-order (massless) lateral rails: with the 100 kg rail mass the creep damping
    // f22/V on it limits RK4 to ~0.8 ms at 30 m/s; first-order, the reduced model is
    // accurate at 1 ms (FRA 6, 30 m/s: ΣY RMS within 0.02 % of dt = 0.25 ms).
    let mut v = VehicleParams::manchester();
    v.track.mass[0] = 0.0;
    let sim = LateralSimulation::<T, 128>::new_checked(&fra_params(&v, class, seed, dt, sections)?)
        .ok()?;
    Some((sim, inputs_30()))
}

fn inputs_30<T: Real>() -> Inputs<T> {
    Inputs {
        speed: T::from_f64(30.0),
        ..Inputs::default()
    }
}

/// The stress layout for worst-case step cost: 5 m tangent, 20 m clothoid into a 250 m
/// curve with 50 mm cant (3.3 m/s² unbalanced at 30 m/s: hard flange contact on the
/// leading wheelsets, the inner wheels unloaded), on FRA class 4 (see [`stress_friction`]
/// for the low-adhesion part).
pub const STRESS_SECTIONS: [crate::track::geometry::SectionParams; 3] = [
    crate::track::geometry::SectionParams::Tangent {
        length: 5.0,
        gradient: 0.0,
    },
    crate::track::geometry::SectionParams::Spiral {
        length: 20.0,
        law: crate::track::geometry::SpiralLaw::Clothoid,
        gradient: 0.0,
    },
    crate::track::geometry::SectionParams::Curve {
        length: 1e4,
        radius: 250.0,
        cant: 0.05,
        gradient: 0.0,
    },
];

/// Friction for step `n` of a stress run: alternating 0.05 (low adhesion, saturated
/// creep) and 0.4 every 100 steps, per wheel staggered.
pub fn stress_friction<T: Real>(n: u32) -> Option<[T; 8]> {
    let low = (n / 100).is_multiple_of(2);
    let mut mu = [T::from_f64(0.4); 8];
    for (j, m) in mu.iter_mut().enumerate() {
        if low ^ (j % 2 == 1) {
            *m = T::from_f64(0.05);
        }
    }
    Some(mu)
}

/// Track and vehicle parameters of the reference runs.
fn fra_params<'a>(
    v: &'a VehicleParams,
    class: u8,
    seed: u64,
    dt: f64,
    sections: &'a [crate::track::geometry::SectionParams],
) -> Option<SimParams<'a>> {
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Some(Preset::Fra(class).psd(ch, 304.8).ok()?);
    }
    let tp = TrackParams {
        sections,
        rail_centres: 1.5,
        stream: StreamParams {
            spectra,
            dx: 0.25,
            seed,
        },
        defects: &[],
    };
    Some(SimParams {
        vehicle: v,
        track: tp,
        dt,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
        adhesion_zones: &[],
    })
}

/// The self-test simulation (FRA 6, seed 42, dt = 0.2 ms) and its inputs.
pub fn vehicle_sim<T: Real>() -> Option<(Simulation<'static, T, 128>, Inputs<T>)> {
    manchester_on_fra(6, 42, 2e-4, &[])
}

/// The reduced-model self-test simulation (FRA 6, seed 42, dt = 1 ms: one step per
/// 1 kHz frame; first-order lateral rails, see [`lateral_on_fra`]) and its inputs.
pub fn lateral_sim<T: Real>() -> Option<(LateralSimulation<T, 128>, Inputs<T>)> {
    lateral_on_fra(6, 42, 1e-3, &[])
}

/// Hash of the reduced model's state after each of 200 steps of [`lateral_sim`].
pub fn lateral_hash<T: Real>() -> Option<u64> {
    let (mut sim, inp) = lateral_sim::<T>()?;
    let mut h = Fnv1a::new();
    for _ in 0..200 {
        sim.step(&inp).ok()?;
        for x in sim.state() {
            h.write_real(*x);
        }
    }
    Some(h.finish())
}

/// Hash of the full state after each of 200 vehicle steps (0.2 ms, 30 m/s, FRA 6).
pub fn vehicle_hash<T: Real>() -> Option<u64> {
    let (mut sim, inp) = vehicle_sim::<T>()?;
    let mut h = Fnv1a::new();
    for _ in 0..200 {
        sim.step(&inp).ok()?;
        for x in sim.state() {
            h.write_real(*x);
        }
    }
    Some(h.finish())
}
