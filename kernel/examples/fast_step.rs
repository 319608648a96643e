//! The worst-case work of one step against its speed (README "Hardening", bounded work per
//! step): Manchester on FRA 6, dt = 0.5 ms, window of 128 samples at Δx = 0.25 m, f64.
//! After 200 steps at 30 m/s it takes one step at the speed given (`max` = the largest
//! speed the kernel accepts, found by bisection on clones of the simulation) inside `measured_step`, for
//! instruction counting of that one call:
//!
//! `valgrind --tool=callgrind --toggle-collect='*measured_step*' \
//!   target/release/examples/fast_step max [k]`
//!
//! (`30` for the cruise step, any other number for that speed in m/s; `k` more steps at
//! that speed before the measured one.)
use railsim_kernel::sim::Simulation;
use railsim_kernel::vehicle::model::Inputs;

type Sim = Simulation<'static, f64, 128>;

#[inline(never)]
fn measured_step(sim: &mut Sim, inp: &Inputs<f64>) -> bool {
    sim.step(inp).is_ok()
}

fn at(v: f64) -> Inputs<f64> {
    Inputs {
        speed: v,
        ..Default::default()
    }
}

fn main() {
    let (mut sim, cruise) =
        railsim_kernel::selftest::manchester_cone_on_fra::<f64>(6, 3, 5e-4, &[]).expect("valid");
    for _ in 0..200 {
        sim.step(&cruise).expect("step");
    }
    let arg = std::env::args().nth(1).unwrap_or_else(|| "max".into());
    let v = if arg == "max" {
        // Largest accepted speed (the step counter advances).
        let done = |v: f64| {
            let mut s = sim.clone();
            s.step(&at(v)).is_ok()
        };
        let (mut lo, mut hi) = (30.0, 1.0e9);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if done(mid) { lo = mid } else { hi = mid }
        }
        lo
    } else {
        arg.parse().expect("a speed in m/s or `max`")
    };
    // Optionally some steps at that speed first (which step generates a sample depends
    // on where the window's front falls).
    let extra: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    for _ in 0..extra {
        let _ = sim.step(&at(v));
    }
    let ok = measured_step(&mut sim, &at(v));
    println!(
        "one step at {v} m/s: accepted {ok}, {} steps, at {:.3} m",
        sim.steps(),
        sim.position().to_metres::<f64>()
    );
}
