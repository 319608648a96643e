//! Quasi-static curving (`railsim curving`, the kernel's equilibrium) against closed forms
//! and against the dynamic run, and the equilibrium start of a scenario.

use railsim_harness::dynamics::curving::{self, Case, SpeedOf};
use railsim_harness::runner;
use railsim_harness::scenario::Scenario;
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
use std::path::Path;

const E: f64 = 1.5;

fn case(radius: f64, cant: f64, speed: SpeedOf) -> Case {
    Case {
        radius,
        cant,
        speed,
    }
}

/// Every preset tabulates the default grid (6 radii 300 m … 5 km × deficiency 0 … 150 mm
/// on 100 mm cant), each case at the deficiency asked for, with the trends of steady
/// curving: the resistance falls as the radius grows at every deficiency, and so does the
/// leading wheelset's |angle of attack| without deficiency (the geometry's share: the
/// Manchester vehicle's 8.90 mrad at R 300 m to 0.23 at 5 km; the EMU's leading wheelset
/// is near radial beyond 500 m, −0.011 … −0.001 mrad); at each radius the angle of attack
/// falls with the deficiency (−0.22 mrad per 50 mm for the EMU at every radius). With
/// deficiency the angle of attack need not fall with the radius: the EMU at 150 mm has
/// −0.659, −0.672, −0.660 mrad at 500, 800, 1200 m.
#[test]
fn every_preset_tabulates_the_default_grid() {
    let grid = curving::Grid::parse(
        "300 m,500 m,800 m,1200 m,2000 m,5000 m",
        "100 mm",
        None,
        None,
        "1500 mm",
    )
    .unwrap();
    for p in railsim_harness::vehicle::PRESETS {
        let v = (p.make)();
        let rows = curving::table(&v, &grid.cases(), E).unwrap();
        assert_eq!(rows.len(), 24, "{}", p.name);
        for (k, r) in rows.iter().enumerate() {
            let asked = [0.0, 50.0, 100.0, 150.0][k % 4];
            assert!((r.deficiency_mm - asked).abs() < 1e-6, "{}: {r:?}", p.name);
            assert!(r.resistance_n_per_kn > 0.0, "{}: {r:?}", p.name);
        }
        // Over the radius: the resistance at every deficiency; the angle of attack, where
        // the geometry alone sets it (no deficiency).
        for j in 0..4 {
            let col: Vec<_> = rows.iter().skip(j).step_by(4).collect();
            for w in col.windows(2) {
                if j == 0 {
                    assert!(
                        w[1].wheelsets[0].aoa_mrad.abs() < w[0].wheelsets[0].aoa_mrad.abs(),
                        "{}: leading |AoA| must fall with R: {:?} -> {:?}",
                        p.name,
                        w[0].wheelsets[0],
                        w[1].wheelsets[0]
                    );
                }
                assert!(
                    w[1].resistance_n_per_kn < w[0].resistance_n_per_kn,
                    "{}",
                    p.name
                );
            }
        }
        // Over the deficiency at each radius: the unbalanced lateral force pushes the
        // wheelsets outward and their rolling-radius difference steers the leading one
        // towards under-radial.
        for r in rows.chunks(4) {
            for w in r.windows(2) {
                assert!(
                    w[1].wheelsets[0].aoa_mrad < w[0].wheelsets[0].aoa_mrad,
                    "{}: leading AoA must fall with the deficiency: {:?} -> {:?}",
                    p.name,
                    w[0].wheelsets[0],
                    w[1].wheelsets[0]
                );
            }
        }
    }
}

/// Free wheelsets (longitudinal primary 1 kN/m per axlebox: no yaw restraint) curve on
/// the pure-rolling line, where the rolling-radius difference 2λy makes up for the outer
/// rail's extra length: y = r₀·b₀/(λ·R) (Wickens 2003 §4; 0.767 mm for the Manchester
/// cone 0.15 at R 3000 m). Measured: each wheelset within 1.4 % (the leading and
/// trailing of a bogie straddle the line by the small creep moments of the bogie frame),
/// the mean of a bogie's two wheelsets within 0.05 %.
#[test]
fn free_wheelsets_roll_on_the_pure_rolling_line() {
    let mut v = VehicleParams::manchester().with_cone();
    v.primary.k[0] = 1e3;
    v.primary.c[0] = 0.0;
    for r in [1500.0, 3000.0, 6000.0] {
        let (c, _) = curving::solve(&v, &case(r, 0.0, SpeedOf::Speed(5.0 / 3.6)), E, None).unwrap();
        let pure = v.wheel_radius * v.contact.b0 / (0.15 * r) * 1e3;
        for w in &c.wheelsets {
            assert!(
                (w.y_mm / pure - 1.0).abs() < 0.02,
                "R {r}: {w:?} vs {pure} mm"
            );
        }
        for b in 0..2 {
            let mean = 0.5 * (c.wheelsets[2 * b].y_mm + c.wheelsets[2 * b + 1].y_mm);
            assert!(
                (mean / pure - 1.0).abs() < 5e-4,
                "R {r}: bogie {b} mean {mean} vs {pure} mm"
            );
        }
    }
}

/// A rigid bogie (primary 3000 MN/m longitudinally, 400 MN/m laterally) keeps its axles
/// parallel, so their angles of attack differ by the angle between the radials at them,
/// 2a/R (a the semi-wheelbase); in a tight curve its trailing axle sits near radial and
/// the leading one near 2a/R, flange against the outer rail (Elkins & Gostling 1977).
/// Measured: the difference within 0.1 % of 2a/R at R 300 and 600 m.
#[test]
fn rigid_bogie_angles_of_attack_differ_by_the_wheelbase_angle() {
    let mut v = VehicleParams::manchester().with_cone();
    v.primary.k[0] = 3e9;
    v.primary.k[1] = 4e8;
    let a = v.semi_wheelbase;
    for r in [300.0, 600.0] {
        let (c, _) =
            curving::solve(&v, &case(r, 0.0, SpeedOf::Speed(30.0 / 3.6)), E, None).unwrap();
        let two_a_r = 2.0 * a / r * 1e3;
        for b in 0..2 {
            let (lead, trail) = (&c.wheelsets[2 * b], &c.wheelsets[2 * b + 1]);
            let d = lead.aoa_mrad - trail.aoa_mrad;
            assert!(
                (d / two_a_r - 1.0).abs() < 1e-3,
                "R {r} bogie {b}: {d} vs {two_a_r}"
            );
            assert!(
                lead.flange_outer && !trail.flange_outer,
                "R {r}: {lead:?} {trail:?}"
            );
            assert!(lead.aoa_mrad > 0.5 * two_a_r && lead.aoa_mrad < 1.15 * two_a_r);
        }
    }
}

/// The quasi-static table is the dynamic run's steady state: the Manchester vehicle
/// started centred (the old start) in R 600 m with 100 mm cant at 90 km/h on smooth track
/// settles, after 20 s of running, to the table's values. Measured: within 1 µm, 1 µrad,
/// 1 N and 1e-5 of Y/Q.
#[test]
fn the_table_is_the_dynamic_steady_state() {
    let v = VehicleParams::manchester();
    let c = case(600.0, 0.1, SpeedOf::Speed(25.0));
    let (row, _) = curving::solve(&v, &c, E, None).unwrap();
    let mut sim = curving::simulation(&v, &c, E, 25.0).unwrap();
    let inp = Inputs {
        speed: 25.0,
        ..Inputs::default()
    };
    let steps = (20.0 / sim.dt()) as usize;
    for _ in 0..steps {
        sim.step(&inp).unwrap();
    }
    let o = sim.outputs().unwrap();
    for i in 0..4 {
        let w = &row.wheelsets[i];
        let y = -o.ws_y[i] * 1e3;
        let aoa = -o.ws_aoa[i] * 1e3;
        assert!((y - w.y_mm).abs() < 1e-3, "ws{i}: y {y} vs {}", w.y_mm);
        assert!(
            (aoa - w.aoa_mrad).abs() < 1e-3,
            "ws{i}: aoa {aoa} vs {}",
            w.aoa_mrad
        );
        assert!(
            (o.sum_y[i] / 1e3 - w.sum_y_kn).abs() < 1e-3,
            "ws{i}: {} vs {}",
            o.sum_y[i],
            w.sum_y_kn
        );
        assert!((o.yq[2 * i + 1] - w.yq_outer).abs() < 1e-5, "ws{i}");
    }
}

/// S3 (UIC-Z, R 600 m, 136 mm cant, 100 km/h) on ideal track: started in its equilibrium,
/// the run is steady from the first sample, so the whole-run maximum Y/Q equals the
/// steady value and the first 30 m change nothing (with `initial = "centred"` the start
/// transient raises the maximum from 0.316 to 0.487). Measured: every wheel's Y/Q on
/// every output row within 2e-14 of its first value (asserted: 1e-9).
#[test]
fn a_run_started_in_a_curve_has_no_start_transient() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/s3-uicz-r600-cat2.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("[irregularities]", "[irregularities]\nscale = 0.0");
    let names: Vec<String> = (1..=4)
        .flat_map(|i| ["l", "r"].map(|side| format!("w{i}{side}_yq")))
        .collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let run = |initial: &str| {
        let t = text.replace("[run]", &format!("[run]\ninitial = \"{initial}\""));
        let sc = Scenario::parse(&t, &path).unwrap();
        runner::run_with_traces::<f64>(&sc, &path, None, &names).unwrap()
    };
    let (s, tr) = run("equilibrium");
    let mut first_max = 0.0f64;
    for (k, yq) in tr[1..].iter().enumerate() {
        let spread = yq.iter().fold(0.0f64, |m, v| m.max((v - yq[0]).abs()));
        assert!(spread < 1e-9, "{}: Y/Q moves by {spread:e}", names[k]);
        first_max = first_max.max(yq[0].abs());
    }
    assert!(
        (s.max_abs_yq - first_max).abs() < 1e-9,
        "{} vs {first_max}",
        s.max_abs_yq
    );
    // The old start: a transient well above the steady state (measured 0.487 against
    // 0.316, +54 %).
    let (c, _) = run("centred");
    assert!(
        c.max_abs_yq > 1.3 * s.max_abs_yq,
        "{} vs {}",
        c.max_abs_yq,
        s.max_abs_yq
    );
}
