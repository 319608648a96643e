//! Bare-metal smoke image: links the kernel into a `no_std`/`no_main` Cortex-M4F binary
//! **without a global allocator**. If anything in the kernel pulled in `alloc`, this
//! would fail to link ("no global memory allocator found"). It streams an FRA class-4
//! track in f32 and prints the FNV-1a hash of the samples over semihosting, so it can
//! also be run under QEMU (`-M mps2-an386`) and compared with the host; then it steps
//! the full vehicle 200 times.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use railsim_kernel::Distance;
use railsim_kernel::scalar::Fnv1a;
use railsim_kernel::sim::{SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset};
use railsim_kernel::track::stream::{IrregularityStream, StreamParams};
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;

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
    let p = Preset::Fra(4);
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = p.psd(ch, 304.8).ok();
    }
    let params = StreamParams {
        spectra,
        dx: 0.25,
        seed: 42,
    };
    let mut s = IrregularityStream::<f32, 128>::new_checked(&params, Distance::ZERO).ok()?;
    let mut h = Fnv1a::new();
    for n in 0..1000i64 {
        let here = Distance::from_metres(n as f64 * 0.25);
        s.advance(here, here).ok()?;
        for v in s.at(here).ok()? {
            h.write_real(v.value);
            h.write_real(v.slope);
        }
    }
    hprintln!(
        "railsim-smoke fra-4 f32 1000 samples hash {:016x}",
        h.finish()
    );

    // The full vehicle on FRA class 6, 200 steps of 0.2 ms at 30 m/s: links the whole
    // step path (contact, suspension, RK4) without an allocator.
    let v = VehicleParams::manchester();
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Preset::Fra(6).psd(ch, 304.8).ok();
    }
    let tp = TrackParams {
        sections: &[],
        rail_centres: 1.5,
        stream: StreamParams {
            spectra,
            dx: 0.25,
            seed: 42,
        },
        defects: &[],
    };
    let sp = SimParams {
        vehicle: &v,
        track: tp,
        dt: 2e-4,
        start: 0.0,
        min_speed: 30.0,
        body_sensor_height: 1.8,
        fade_in: 20.0,
    };
    let mut sim = Simulation::<f32, 128>::new_checked(&sp).ok()?;
    let inp = Inputs {
        speed: 30.0f32,
        ..Inputs::default()
    };
    let mut hv = Fnv1a::new();
    for _ in 0..200 {
        sim.step(&inp).ok()?;
        for x in sim.state() {
            hv.write_real(*x);
        }
    }
    hprintln!(
        "railsim-smoke vehicle f32 200 steps hash {:016x}",
        hv.finish()
    );
    Some(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
