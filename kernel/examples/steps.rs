//! Runs N full-vehicle steps (Manchester, FRA 6, 30 m/s, dt = 0.5 ms) in f32 or f64, on
//! tangent or in a 1500 m curve (the benchmark's two cases), for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/steps f64 2000 [curve]` minus the
//! same with 1000 steps gives instructions per step (deterministic, unlike time).
//! A fourth argument `qs` runs the quasi-static track instead; a fifth, `cone`, the
//! vehicle on the 0.15 cone it had before its S1002/60E1 1:40 table
//! (`VehicleParams::with_cone`; `s1002`, the preset's own table, is the default). The
//! quasi-static track runs at 2 ms on the cone and on S1002 (4.29 ms admitted on S1002:
//! the wheelset's yaw on its creep; the spin and the massless lateral rail are
//! integrated exponentially; `dt=SECONDS` after the count runs another step). A sixth, `zone`, the
//! table also as a contact zone of 301 equal sections every 0.2 m over the whole run
//! (the turnout lookup's cost: the same results bit for bit); `zone-elastic`, the same
//! zone with every point's elastic ratios 1 (`contact::elastic`: the per-point constants'
//! cost). A seventh, `outputs`, also
//! takes every step's outputs (`Simulation::outputs` and `write_channels`), as a rig
//! reading every channel each step does.
use railsim_kernel::Real;
use railsim_kernel::track::geometry::{SectionParams, SpiralLaw};
use railsim_kernel::vehicle::params::VehicleParams;

fn run<T: Real>(
    n: usize,
    sections: &[SectionParams],
    quasi_static: bool,
    s1002: bool,
    zone: Option<bool>,
    outputs: bool,
    dt_override: Option<f64>,
) -> T {
    let mut v = VehicleParams::manchester();
    if !s1002 {
        v = v.with_cone();
    }
    if quasi_static {
        v.track.mass = [0.0, 0.0];
    }
    let dt = match (quasi_static, s1002) {
        (true, false) => 2e-3,
        (true, true) => 2e-3,
        // S1002 co-running admits 0.37 ms at 30 m/s (both creep contacts counted).
        (false, true) => 3.3e-4,
        _ => 5e-4,
    };
    let dt = dt_override.unwrap_or(dt);
    let (mut sim, inp) =
        railsim_kernel::selftest::full_on_fra::<T>(&v, 6, 3, dt, sections).expect("valid scenario");
    let (positions, rows, n_rows) = zone_data::<T>(&v, zone == Some(true));
    if zone.is_some() {
        let z = railsim_kernel::contact::zone::ContactZone::new_checked(
            -20.0, &positions, &rows, n_rows,
        )
        .expect("zone");
        sim.set_contact_zone(Some(z)).expect("zone");
    }
    let mut ch = [T::ZERO; railsim_kernel::sim::N_CHANNELS];
    let mut acc = T::ZERO;
    for _ in 0..n {
        sim.step(&inp).expect("step");
        if outputs {
            sim.outputs_for_next_step()
                .expect("outputs")
                .write_channels(&mut ch);
            acc += ch[12];
        }
    }
    sim.state()[0] + acc
}

/// 301 sections every 0.2 m, each the vehicle's table on both sides; with `elastic`, every
/// point's elastic ratios 1.
fn zone_data<T: Real>(v: &VehicleParams, elastic: bool) -> (Vec<T>, Vec<T>, usize) {
    use railsim_kernel::contact::profile::Profile;
    use railsim_kernel::contact::zone::{ZonePoint, encode_row};
    let Profile::Table(t) = &v.contact.profile else {
        return (Vec::new(), Vec::new(), 0);
    };
    let mut rows = Vec::new();
    for _ in 0..301 * 2 {
        for i in 0..t.len() {
            let Some(r) = t.row(i) else { break };
            let p = |radius, angle, position, rise| ZonePoint {
                radius,
                angle,
                position,
                rise,
                body: 1,
                elastic: elastic.then_some(railsim_kernel::contact::elastic::ElasticRatios::ONE),
            };
            let second = r.second.map(|q| p(q.radius, q.angle, q.position, q.rise));
            let first = p(r.radius, r.angle, r.position, r.rise.unwrap_or(0.0));
            rows.extend_from_slice(&encode_row::<T>(r.dy, first, second));
        }
    }
    let positions = (0..301).map(|k| T::from_f64(0.2 * k as f64)).collect();
    (positions, rows, t.len())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let curve = [
        SectionParams::tangent(10.0),
        SectionParams::spiral(50.0, SpiralLaw::Clothoid),
        SectionParams::curve(1e6, 1500.0, 0.05),
    ];
    let sections: &[SectionParams] = match args.get(3).map(String::as_str) {
        Some("curve") => &curve,
        _ => &[],
    };
    let qs = args.get(4).map(String::as_str) == Some("qs");
    let s1002 = args.get(5).map(String::as_str) != Some("cone");
    let zone = match args.get(6).map(String::as_str) {
        Some("zone") => Some(false),
        Some("zone-elastic") => Some(true),
        _ => None,
    };
    let outputs = args.get(7).map(String::as_str) == Some("outputs");
    // `dt=SECONDS` anywhere after the count: that step instead of the case's own.
    let dt = args
        .iter()
        .skip(3)
        .find_map(|a| a.strip_prefix("dt=").and_then(|d| d.parse().ok()));
    match args.get(1).map(String::as_str) {
        Some("f32") => println!("{}", run::<f32>(n, sections, qs, s1002, zone, outputs, dt)),
        _ => println!("{}", run::<f64>(n, sections, qs, s1002, zone, outputs, dt)),
    }
}
