//! Link-time proof that the kernel's step path cannot panic.
//!
//! Each wrapper below is marked `#[no_panic]` (dtolnay/no-panic): the attribute plants a
//! guard whose destructor references an undefined symbol, and only if the optimiser can
//! prove that nothing inside the function unwinds is the guard removed. So this binary
//! **links only if no panic path is reachable** from the wrapped calls — every bounds
//! check, division, unwrap and arithmetic-overflow branch of the step, output and
//! snapshot paths of both models in both precisions is ruled out by the compiler itself,
//! not by review. It needs cross-crate inlining, hence its own profile with fat LTO:
//!
//! ```text
//! cargo build --manifest-path tests/no-panic/Cargo.toml --profile no-panic && target/no-panic/railsim-no-panic
//! ```
//!
//! Covered: `step`, `outputs`, `snapshot`, `restore` of the full model (f32, f64) and
//! `step`, `outputs` of the reduced lateral model. Outside: construction and
//! `restore_state` (which regenerates the irregularity window through the filter design)
//! run before the real-time loop and return typed errors; clippy denies
//! unwrap/expect/panic there.

use no_panic::no_panic;
use railsim_kernel::Real;
use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::{Outputs, SimError, Simulation, Snapshot};
use railsim_kernel::vehicle::model::Inputs;

macro_rules! checked {
    ($step:ident, $out:ident, $keep:ident, $save:ident, $restore:ident, $sim:ty, $t:ty) => {
        #[no_panic]
        #[inline(never)]
        fn $step(sim: &mut $sim, inp: &Inputs<$t>) -> Result<(), SimError> {
            sim.step(inp)
        }
        #[no_panic]
        #[inline(never)]
        fn $out(sim: &$sim) -> Result<Outputs<$t>, SimError> {
            sim.outputs()
        }
        #[no_panic]
        #[inline(never)]
        fn $keep(sim: &mut $sim) -> Result<Outputs<$t>, SimError> {
            sim.outputs_for_next_step()
        }
        #[no_panic]
        #[inline(never)]
        fn $save(sim: &$sim) -> Snapshot<$t, 128> {
            sim.snapshot()
        }
        #[no_panic]
        #[inline(never)]
        fn $restore(sim: &mut $sim, snap: &Snapshot<$t, 128>) {
            sim.restore(snap)
        }
    };
}

checked!(step64, out64, keep64, save64, restore64, Simulation<f64, 128>, f64);
checked!(step32, out32, keep32, save32, restore32, Simulation<f32, 128>, f32);

#[no_panic]
#[inline(never)]
fn lateral_step64(
    sim: &mut LateralSimulation<f64, 128>,
    inp: &Inputs<f64>,
) -> Result<(), SimError> {
    sim.step(inp)
}

#[no_panic]
#[inline(never)]
fn lateral_step32(
    sim: &mut LateralSimulation<f32, 128>,
    inp: &Inputs<f32>,
) -> Result<(), SimError> {
    sim.step(inp)
}

#[no_panic]
#[inline(never)]
fn lateral_out32(sim: &LateralSimulation<f32, 128>) -> Result<Outputs<f32>, SimError> {
    sim.outputs()
}

/// Runs every wrapper (so none is optimised away) and prints a checksum.
fn main() -> std::process::ExitCode {
    let Some((mut a, ia)) = railsim_kernel::selftest::vehicle_sim::<f64>() else {
        return std::process::ExitCode::FAILURE;
    };
    let Some((mut b, ib)) = railsim_kernel::selftest::vehicle_sim::<f32>() else {
        return std::process::ExitCode::FAILURE;
    };
    let Some((mut c, ic)) = railsim_kernel::selftest::lateral_sim::<f64>() else {
        return std::process::ExitCode::FAILURE;
    };
    let Some((mut d, id)) = railsim_kernel::selftest::lateral_sim::<f32>() else {
        return std::process::ExitCode::FAILURE;
    };
    let mut ok = true;
    for k in 0..20 {
        ok &= step64(&mut a, &ia).is_ok() && step32(&mut b, &ib).is_ok();
        ok &= lateral_step64(&mut c, &ic).is_ok() && lateral_step32(&mut d, &id).is_ok();
        // Every other step reads the outputs keeping their evaluation for the next.
        if k % 2 == 0 {
            ok &= keep64(&mut a).is_ok() && keep32(&mut b).is_ok();
        }
    }
    let (sa, sb) = (save64(&a), save32(&b));
    restore64(&mut a, &sa);
    restore32(&mut b, &sb);
    let sum = out64(&a).map(|o| o.sum_y[0]).unwrap_or(f64::NAN)
        + out32(&b).map(|o| o.sum_y[0].to_f64()).unwrap_or(f64::NAN)
        + lateral_out32(&d)
            .map(|o| o.sum_y[0].to_f64())
            .unwrap_or(f64::NAN);
    println!("no-panic proof linked; checksum {sum:.6e}");
    if ok && sum.is_finite() {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
