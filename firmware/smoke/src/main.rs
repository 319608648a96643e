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
    let mut syst = cortex_m::Peripherals::take()?.SYST;
    cost::<f32>("f32", &mut syst)?;
    cost::<f64>("f64", &mut syst)?;
    Some(0)
}

/// Instructions per vehicle step, measured with SysTick on the core clock. Under QEMU
/// with `-icount shift=0` the virtual clock counts instructions and SysTick ticks once per
/// 40 of them on mps2-an386 (embedded-recipe.md): an instruction count, a proxy for
/// cycles, deterministic. Without `-icount` the numbers are meaningless (host time).
fn cost<T: railsim_kernel::Real>(name: &str, syst: &mut cortex_m::peripheral::SYST) -> Option<()> {
    use cortex_m::peripheral::syst::SystClkSource;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    let (mut sim, inp) = selftest::vehicle_sim::<T>()?;
    let (mut total, mut max) = (0u64, 0u32);
    let n = 200u32;
    for _ in 0..n {
        let a = cortex_m::peripheral::SYST::get_current();
        sim.step(&inp).ok()?;
        let b = cortex_m::peripheral::SYST::get_current();
        // Down-counter, 24 bits: a − b modulo 2^24 (a step is far below one wrap).
        let d = a.wrapping_sub(b) & 0x00FF_FFFF;
        total += d as u64;
        max = max.max(d);
    }
    hprintln!(
        "cost vehicle {} instructions/step mean {} max {} (SysTick x40, -icount)",
        name,
        total * 40 / n as u64,
        max as u64 * 40
    );
    syst.disable_counter();
    Some(())
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
