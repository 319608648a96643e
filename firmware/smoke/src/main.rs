//! Bare-metal smoke image: links the kernel into a `no_std`/`no_main` Cortex-M4F binary
//! **without a global allocator**. If anything in the kernel pulled in `alloc`, this
//! would fail to link ("no global memory allocator found"). Run under QEMU
//! (`-M mps2-an386`), it prints the [`railsim_kernel::selftest`] hashes (track stream and
//! full vehicle, f32 on the FPU and f64 in soft float) over semihosting; CI compares them
//! with `railsim selftest` on the host, bit for bit.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use railsim_kernel::selftest;

use cortex_m as _;

#[entry]
fn main() -> ! {
    let code = run().unwrap_or(2);
    debug::exit(if code == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run() -> Option<i32> {
    for (name, h) in selftest::hashes() {
        hprintln!("selftest {} {:016x}", name, h?);
    }
    let mut syst = cortex_m::Peripherals::take()?.SYST;
    start(&mut syst);
    if railsim_kernel::scalar::FAST_MATH {
        vsqrt_is_libm()?;
    }
    math_costs();
    // Each measurement in its own frame, its stack use measured separately.
    measured("vehicle f32", vehicle_f32)?;
    measured("vehicle f64", vehicle_f64)?;
    measured("lateral f32", lateral_f32)?;
    measured("lateral f64", lateral_f64)?;
    measured("stress vehicle f32", stress_vehicle)?;
    measured("stress lateral f32", stress_lateral)?;
    measured("stress quasi-static f32", stress_quasi_static)?;
    measured("stress vehicle cone f32", stress_vehicle_cone)?;
    measured("stress quasi-static S1002 f32", stress_quasi_static_s1002)?;
    measured("stress vehicle S1002 zone f32", stress_vehicle_s1002_zone)?;
    hprintln!(
        "size Simulation<f32,128> {} B, Simulation<f64,128> {} B, LateralSimulation<f32,128> {} B, LateralSimulation<f64,128> {} B",
        size_of::<railsim_kernel::sim::Simulation<f32, 128>>(),
        size_of::<railsim_kernel::sim::Simulation<f64, 128>>(),
        size_of::<railsim_kernel::lateral::LateralSimulation<f32, 128>>(),
        size_of::<railsim_kernel::lateral::LateralSimulation<f64, 128>>()
    );
    Some(0)
}

/// Full model (dt = 0.2 ms here; the host-accurate 0.5 ms is 2 steps per 1 kHz frame).
#[inline(never)]
fn vehicle_f32() -> Option<()> {
    let (mut sim, inp) = selftest::vehicle_sim::<f32>()?;
    report("vehicle f32", 200, || sim.step(&inp).is_ok())
}

#[inline(never)]
fn vehicle_f64() -> Option<()> {
    let (mut sim, inp) = selftest::vehicle_sim::<f64>()?;
    report("vehicle f64", 50, || sim.step(&inp).is_ok())
}

/// Reduced lateral model at dt = 1 ms: one step per 1 kHz frame.
#[inline(never)]
fn lateral_f32() -> Option<()> {
    let (mut sim, inp) = selftest::lateral_sim::<f32>()?;
    report("lateral f32", 200, || sim.step(&inp).is_ok())
}

#[inline(never)]
fn lateral_f64() -> Option<()> {
    let (mut sim, inp) = selftest::lateral_sim::<f64>()?;
    report("lateral f64", 50, || sim.step(&inp).is_ok())
}

/// Stress: flange contact in a 250 m curve, unloaded inner wheels, saturated creep at
/// μ = 0.05 alternating with 0.4, FRA 4; worst step over 600.
#[inline(never)]
fn stress_vehicle() -> Option<()> {
    // Three steps per 1 kHz frame: S1002 with both creep points on the 100 kg rails
    // admits 0.37 ms at 30 m/s (the cone 0.76 ms).
    let (mut sim, mut inp) =
        selftest::manchester_on_fra::<f32>(4, 7, 1e-3 / 3.0, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report("stress vehicle S1002 f32 (dt 0.33 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })
}

/// The stress run on the preset's built-in S1002/60E1 two-point table (flash) and the
/// quasi-static track: massless rails at dt = 1 ms, one step per 1 kHz frame (the track
/// admits 2.38 ms at 30 m/s, the flange point on the massless rail; the wheelset's spin
/// is integrated exponentially).
fn stress_s1002(name: &str) -> Option<()> {
    let mut v = railsim_kernel::vehicle::params::VehicleParams::manchester();
    v.track.mass = [0.0, 0.0];
    let dt = 1e-3;
    let (mut sim, mut inp) =
        selftest::full_on_fra::<f32>(&v, 4, 7, dt, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report(name, 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })
}

/// The co-running stress run on the 0.15 cone the preset had before its S1002 table (the
/// earlier budget's case).
#[inline(never)]
fn stress_vehicle_cone() -> Option<()> {
    let v = railsim_kernel::vehicle::params::VehicleParams::manchester().with_cone();
    let (mut sim, mut inp) =
        selftest::full_on_fra::<f32>(&v, 4, 7, 5e-4, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report("stress vehicle cone f32 (dt 0.5 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })
}

/// The co-running S1002 stress run inside a contact zone (a turnout panel's lookup,
/// `railsim_kernel::contact::zone`): 9 sections every 50 m over the whole run, each the
/// S1002 table on both sides, in a buffer on the stack (118 KB; a rig keeps a turnout's
/// zone in flash). Equal sections: the plain run's motion (bit for bit on the host,
/// tests/tests/contact_zone.rs) at the cost of the zone's lookups.
#[inline(never)]
fn stress_vehicle_s1002_zone() -> Option<()> {
    use railsim_kernel::contact::profile::Profile;
    use railsim_kernel::contact::tables;
    use railsim_kernel::contact::zone::{ContactZone, ROW_LEN, ZonePoint, encode_row};
    const SECTIONS: usize = 9;
    const ROWS: usize = 63;
    let mut v = railsim_kernel::vehicle::params::VehicleParams::manchester();
    v.contact.profile = tables::profile(&tables::S1002_60E1_R460, 0.46);
    let Profile::Table(t) = &v.contact.profile else {
        return None;
    };
    if t.len() != ROWS {
        return None;
    }
    let mut rows = [0f32; SECTIONS * 2 * ROWS * ROW_LEN];
    for (k, out) in rows.chunks_exact_mut(ROW_LEN).enumerate() {
        let r = t.row(k % ROWS)?;
        let q = r.second?;
        let p = |radius, angle, position, rise| ZonePoint {
            radius,
            angle,
            position,
            rise,
            body: 1,
            elastic: None,
        };
        let first = p(r.radius, r.angle, r.position, r.rise?);
        let second = p(q.radius, q.angle, q.position, q.rise);
        out.copy_from_slice(&encode_row::<f32>(r.dy, first, Some(second)));
    }
    let positions: [f32; SECTIONS] = core::array::from_fn(|k| -100.0 + 50.0 * k as f32);
    let zone = ContactZone::new_checked(0.0, &positions, &rows, ROWS).ok()?;
    let (mut sim, mut inp) =
        selftest::full_on_fra::<f32>(&v, 4, 7, 1e-3 / 3.0, &selftest::STRESS_SECTIONS)?;
    sim.set_contact_zone(Some(zone)).ok()?;
    let mut n = 0u32;
    report("stress vehicle S1002 zone f32 (dt 0.33 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })
}

#[inline(never)]
fn stress_quasi_static_s1002() -> Option<()> {
    stress_s1002("stress vehicle quasi-static S1002 f32 (dt 1 ms)")
}

/// The full model on the quasi-static track (massless rails) at dt = 1 ms, one step per
/// 1 kHz frame: the same stress, on the 0.15 cone (the 1 ms step is a cone's).
#[inline(never)]
fn stress_quasi_static() -> Option<()> {
    let (mut sim, mut inp) =
        selftest::manchester_quasi_static_on_fra::<f32>(4, 7, 1e-3, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report(
        "stress vehicle quasi-static cone f32 (dt 1 ms)",
        600,
        || {
            inp.friction = selftest::stress_friction(n);
            n += 1;
            sim.step(&inp).is_ok()
        },
    )
}

#[inline(never)]
fn stress_lateral() -> Option<()> {
    let (mut sim, mut inp) =
        selftest::lateral_on_fra::<f32>(4, 7, 1e-3, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report("stress lateral f32 (dt 1 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })
}

/// The kernel's f32 √ (with `fast-math`: the FPU's VSQRT.F32) against libm's `sqrtf`,
/// bit for bit (NaN against NaN), on every 4096th bit pattern (1 048 576 inputs: all
/// signs, exponents and 2 048 subnormals) and on every pattern below 2¹⁶ (the smallest
/// subnormals). Fails the image on any difference.
fn vsqrt_is_libm() -> Option<()> {
    use railsim_kernel::Real;
    let (mut n, mut bad) = (0u32, 0u32);
    let mut check = |k: u32| {
        let x = f32::from_bits(k);
        let (a, b) = (Real::sqrt(core::hint::black_box(x)), libm::sqrtf(x));
        n += 1;
        if a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()) {
            bad += 1;
        }
    };
    for k in (0..=u32::MAX).step_by(4096) {
        check(k);
    }
    for k in 0..1u32 << 16 {
        check(k);
    }
    hprintln!("vsqrt {} inputs, {} differ from libm sqrtf", n, bad);
    (bad == 0).then_some(())
}

/// Instructions per call of the f32 functions the `fast-math` feature replaces, libm's
/// and the kernel's (the same in a build without the feature), over 1 000 arguments in
/// the kernel's ranges (black-boxed; the loop's own cost, measured empty, subtracted).
fn math_costs() {
    use core::hint::black_box;
    use railsim_kernel::Real;
    const N: u32 = 1000;
    let per_call = |f: &dyn Fn(f32) -> f32| -> u64 {
        let time = |g: &dyn Fn(f32) -> f32| {
            let a = cortex_m::peripheral::SYST::get_current();
            for i in 0..N {
                black_box(g(black_box(i as f32 * 0.02 + 0.01)));
            }
            let b = cortex_m::peripheral::SYST::get_current();
            (a.wrapping_sub(b) & 0x00FF_FFFF) as u64 * 40
        };
        let empty = time(&|x| x);
        time(f).saturating_sub(empty) / N as u64
    };
    hprintln!(
        "math sqrt instructions/call libm {} kernel {}",
        per_call(&libm::sqrtf),
        per_call(&|x| Real::sqrt(x))
    );
    hprintln!(
        "math exp instructions/call libm {} kernel {}",
        per_call(&|x| libm::expf(-x)),
        per_call(&|x| Real::exp(-x))
    );
    hprintln!(
        "math powf instructions/call libm {} kernel {}",
        per_call(&|x| libm::powf(x * 1e-6, 2.0 / 3.0)),
        per_call(&|x| Real::powf(x * 1e-6, 2.0 / 3.0))
    );
}

/// SysTick on the core clock, full 24-bit reload. Under QEMU with `-icount shift=0` the
/// virtual clock counts instructions and SysTick ticks once per 40 of them on mps2-an386
/// (embedded-recipe.md): an instruction count, a proxy for cycles, deterministic. Without
/// `-icount` the numbers are meaningless (host time).
fn start(syst: &mut cortex_m::peripheral::SYST) {
    use cortex_m::peripheral::syst::SystClkSource;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
}

/// Mean and maximum instructions of `n` calls of `step` (each must succeed).
fn report(name: &str, n: u32, mut step: impl FnMut() -> bool) -> Option<()> {
    let sp = paint();
    let (mut total, mut max) = (0u64, 0u32);
    for _ in 0..n {
        let a = cortex_m::peripheral::SYST::get_current();
        if !step() {
            return None;
        }
        let b = cortex_m::peripheral::SYST::get_current();
        // Down-counter, 24 bits: a − b modulo 2^24 (a step is far below one wrap).
        let d = a.wrapping_sub(b) & 0x00FF_FFFF;
        total += d as u64;
        max = max.max(d);
    }
    hprintln!(
        "cost {} instructions/step mean {} max {} (SysTick x40, -icount)",
        name,
        total * 40 / n as u64,
        max as u64 * 40
    );
    hprintln!("stack {} (steps only) {} bytes", name, sp - lowest_used(sp));
    Some(())
}

unsafe extern "C" {
    static _stack_end: u32;
}

/// Runs `f` and reports the stack it used (construction of its simulation included):
/// paints the free stack below the current stack pointer with 0xCCCC_CCCC (the pattern
/// cortex-m-rt's `paint-stack` uses at reset), runs `f`, and finds the lowest word that
/// is no longer painted.
fn measured(name: &str, f: fn() -> Option<()>) -> Option<()> {
    let sp = paint();
    f()?;
    hprintln!(
        "stack {} (build + run) {} bytes",
        name,
        sp - lowest_used(sp)
    );
    Some(())
}

/// Paints [_stack_end, sp − 256) and returns sp.
#[inline(always)]
fn paint() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = (&raw const _stack_end) as usize;
    // Leave 256 bytes below the stack pointer for the painting code's own frame.
    while p < sp - 256 {
        // SAFETY: p is 4-aligned (`_stack_end % 4 == 0`, asserted by cortex-m-rt) and in
        // [_stack_end, sp − 256): free stack of this single-threaded program with no
        // interrupt handlers enabled, so nothing else lives there.
        unsafe { core::ptr::write_volatile(p as *mut u32, 0xCCCC_CCCC) };
        p += 4;
    }
    sp
}

/// The lowest stack word no longer painted (below `sp`).
fn lowest_used(sp: usize) -> usize {
    let mut p = (&raw const _stack_end) as usize;
    while p < sp - 256 {
        // SAFETY: as in `paint`: reading our own painted or used stack words.
        if unsafe { core::ptr::read_volatile(p as *const u32) } != 0xCCCC_CCCC {
            break;
        }
        p += 4;
    }
    p
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
