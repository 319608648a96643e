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
    let a = selftest::stream_hash::<f32>()?;
    hprintln!("selftest stream f32 {:016x}", a);
    let b = selftest::vehicle_hash::<f32>()?;
    hprintln!("selftest vehicle f32 {:016x}", b);
    let c = selftest::stream_hash::<f64>()?;
    hprintln!("selftest stream f64 {:016x}", c);
    let d = selftest::vehicle_hash::<f64>()?;
    hprintln!("selftest vehicle f64 {:016x}", d);
    let e = selftest::lateral_hash::<f32>()?;
    hprintln!("selftest lateral f32 {:016x}", e);
    let f = selftest::lateral_hash::<f64>()?;
    hprintln!("selftest lateral f64 {:016x}", f);
    let mut syst = cortex_m::Peripherals::take()?.SYST;
    start(&mut syst);
    // Full model (dt = 0.2 ms here; the host-accurate 0.5 ms is 2 steps per 1 kHz frame).
    let (mut sim, inp) = selftest::vehicle_sim::<f32>()?;
    report("vehicle f32", 200, || sim.step(&inp).is_ok())?;
    let (mut sim, inp) = selftest::vehicle_sim::<f64>()?;
    report("vehicle f64", 50, || sim.step(&inp).is_ok())?;
    // Reduced lateral model at dt = 1 ms: one step per 1 kHz frame.
    let (mut sim, inp) = selftest::lateral_sim::<f32>()?;
    report("lateral f32", 200, || sim.step(&inp).is_ok())?;
    let (mut sim, inp) = selftest::lateral_sim::<f64>()?;
    report("lateral f64", 50, || sim.step(&inp).is_ok())?;
    // Stress: flange contact in a 250 m curve, unloaded inner wheels, saturated creep at
    // μ = 0.05 alternating with 0.4, FRA 4; worst step over 600.
    let (mut sim, mut inp) =
        selftest::manchester_on_fra::<f32>(4, 7, 5e-4, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report("stress vehicle f32 (dt 0.5 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })?;
    let (mut sim, mut inp) =
        selftest::lateral_on_fra::<f32>(4, 7, 1e-3, &selftest::STRESS_SECTIONS)?;
    let mut n = 0u32;
    report("stress lateral f32 (dt 1 ms)", 600, || {
        inp.friction = selftest::stress_friction(n);
        n += 1;
        sim.step(&inp).is_ok()
    })?;
    report_stack();
    Some(0)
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
    Some(())
}

/// Stack high-water mark: cortex-m-rt's `paint-stack` fills everything between
/// `_stack_end` and `_stack_start` with 0xCCCC_CCCC at reset; the lowest overwritten word
/// shows the peak use of everything above (the whole run, all models and precisions).
fn report_stack() {
    unsafe extern "C" {
        static _stack_start: u32;
        static _stack_end: u32;
    }
    let top = (&raw const _stack_start) as usize;
    let mut p = (&raw const _stack_end) as usize;
    while p < top {
        // SAFETY: p is 4-aligned (cortex-m-rt asserts `_stack_end % 4 == 0`) and inside
        // the stack region [_stack_end, _stack_start), which is RAM owned by this program;
        // a volatile read of a painted or used word has no side effects.
        let w = unsafe { core::ptr::read_volatile(p as *const u32) };
        if w != 0xCCCC_CCCC {
            break;
        }
        p += 4;
    }
    hprintln!(
        "stack high-water {} bytes (painted region {} bytes)",
        top - p,
        top - (&raw const _stack_end) as usize
    );
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
