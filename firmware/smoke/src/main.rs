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
    Some(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
