//! `railsim run`: a vehicle scenario through the kernel's [`Simulation`], in either
//! precision, streaming the 98 output channels to CSV (atomically) and summarising what a
//! test engineer looks at first.

use crate::scenario::{Scenario, ScenarioError};
use crate::trackgen::TrackInput;
use railsim_kernel::Real;
use railsim_kernel::scalar::Fnv1a;
use railsim_kernel::sim::{CHANNELS, N_CHANNELS, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::vehicle::model::Inputs;
use std::io::Write;
use std::path::Path;

/// The run summary (SI).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    pub steps: u64,
    pub rows: u64,
    pub distance_m: f64,
    pub max_abs_yq: f64,
    pub max_dqq: f64,
    pub max_abs_sum_y_n: f64,
    pub max_q_n: f64,
    pub rms_body_ay_front: f64,
    pub rms_body_az_front: f64,
    pub energy_contact_j: f64,
    /// Specific resistance from contact dissipation f = (E/S)/weight [N/kN].
    pub specific_resistance_n_per_kn: f64,
    pub wheel_lift: bool,
    pub flange_contact: bool,
    pub nadal_exceeded: bool,
    /// FNV-1a over the canonical bits of every output sample.
    pub hash: String,
}

fn err(path: &Path, field: &str, reason: String) -> anyhow::Error {
    ScenarioError {
        file: path.into(),
        line: None,
        column: None,
        field: field.into(),
        reason,
    }
    .into()
}

/// Runs `sc` in precision `T`; writes every `output_every`-th step to `out` if given.
pub fn run<T: Real>(sc: &Scenario, path: &Path, out: Option<&Path>) -> anyhow::Result<Summary> {
    run_with_traces::<T>(sc, path, out, &[]).map(|(s, _)| s)
}

/// As [`run`], also returning the output rows of the channels named in `traces`
/// (`traces[k][row]`, plus the distance `s` first) for plotting. Unknown names are an error.
pub fn run_with_traces<T: Real>(
    sc: &Scenario,
    path: &Path,
    out: Option<&Path>,
    traces: &[&str],
) -> anyhow::Result<(Summary, Vec<Vec<f64>>)> {
    let mut idx = Vec::new();
    for t in traces {
        let i = CHANNELS
            .iter()
            .position(|c| c.0 == *t)
            .ok_or_else(|| anyhow::anyhow!("unknown channel '{t}' (see `railsim channels`)"))?;
        idx.push(i);
    }
    let s_col = CHANNELS.iter().position(|c| c.0 == "s").unwrap_or(1);
    let mut rec: Vec<Vec<f64>> = vec![Vec::new(); idx.len() + 1];
    let vehicle = sc.vehicle_params(path)?;
    let input = TrackInput {
        sections: sc.sections(path)?,
        rail_centres: sc.track.rail_centres.0,
        stream: sc.stream_params(path)?,
        defects: sc.defect_params(path)?,
    };
    // Track errors name their section, defect or the irregularities.
    input.validate(path, sc.run.start.0)?;
    let speed = sc
        .run
        .speed
        .ok_or_else(|| err(path, "run.speed", "a vehicle run needs a speed".into()))?
        .0;
    if !(speed.is_finite() && speed > 0.0) {
        return Err(err(path, "run.speed", "must be finite and > 0".into()));
    }
    let dt = sc.solver.dt.0;
    let every = sc.run.output_every.unwrap_or(2).max(1) as u64;
    let tp = TrackParams {
        sections: &input.sections,
        rail_centres: input.rail_centres,
        stream: input.stream,
        defects: &input.defects,
    };
    let p = SimParams {
        vehicle: &vehicle,
        track: tp,
        dt,
        start: sc.run.start.0,
        min_speed: sc.solver.min_speed.map(|s| s.0).unwrap_or(speed),
        body_sensor_height: vehicle.carbody.cg_height,
        fade_in: sc.run.fade_in.map(|l| l.0).unwrap_or(20.0),
        adhesion_zones: &[],
    };
    let mut sim = Simulation::<T, 128>::new_checked(&p).map_err(|e| match e {
        railsim_kernel::sim::SimError::TimeStepTooLarge { .. } => {
            err(path, "solver.dt", e.to_string())
        }
        railsim_kernel::sim::SimError::Model(_) => err(path, "vehicle", e.to_string()),
        railsim_kernel::sim::SimError::Track(_) => err(path, "track", e.to_string()),
        _ => err(path, "", e.to_string()),
    })?;
    let weight = {
        let m_bl = vehicle.bolster.map(|b| b.mass).unwrap_or(0.0);
        (vehicle.carbody.mass + 2.0 * m_bl + 2.0 * vehicle.bogie.mass + 4.0 * vehicle.wheelset.mass)
            * 9.80665
    };
    let distance = sc.run.distance.0;
    if !(distance.is_finite() && distance > 0.0) {
        return Err(err(path, "run.distance", "must be finite and > 0".into()));
    }
    let n_steps = (distance / (speed * dt)).ceil() as u64;
    if n_steps > 2_000_000_000 {
        return Err(err(
            path,
            "run.distance",
            format!("{n_steps} steps is beyond the harness limit"),
        ));
    }
    let tmp = out.map(|o| o.with_extension("csv.partial"));
    let mut writer = match &tmp {
        Some(t) => {
            if let Some(dir) = t.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)?;
            }
            let f =
                std::fs::File::create(t).map_err(|e| anyhow::anyhow!("{}: {e}", t.display()))?;
            let mut w = std::io::BufWriter::new(f);
            let names: Vec<&str> = CHANNELS.iter().map(|c| c.0).collect();
            writeln!(w, "{}", names.join(","))?;
            Some(w)
        }
        None => None,
    };
    let inp = Inputs {
        speed: T::from_f64(speed),
        ..Default::default()
    };
    let mut s = Summary::default();
    let mut h = Fnv1a::new();
    let mut vals = [T::ZERO; N_CHANNELS];
    let (mut say, mut saz) = (0.0, 0.0);
    let mut line = String::new();
    for k in 1..=n_steps {
        sim.step(&inp)
            .map_err(|e| anyhow::anyhow!("step {k} (t = {:.6} s): {e}", sim.time().to_f64()))?;
        if k % every != 0 && k != n_steps {
            continue;
        }
        let o = sim.outputs().map_err(|e| anyhow::anyhow!("{e}"))?;
        o.write_channels(&mut vals);
        for v in &vals {
            h.write_real(*v);
        }
        if !idx.is_empty() {
            rec[0].push(vals[s_col].to_f64());
            for (k, &i) in idx.iter().enumerate() {
                rec[k + 1].push(vals[i].to_f64());
            }
        }
        s.rows += 1;
        for j in 0..8 {
            s.max_abs_yq = s.max_abs_yq.max(o.yq[j].to_f64().abs());
            s.max_dqq = s.max_dqq.max(o.dqq[j].to_f64());
            s.max_q_n = s.max_q_n.max(o.wheels[j].q.to_f64());
        }
        for i in 0..4 {
            s.max_abs_sum_y_n = s.max_abs_sum_y_n.max(o.sum_y[i].to_f64().abs());
        }
        say += o.body_ay[0].to_f64().powi(2);
        saz += o.body_az[0].to_f64().powi(2);
        s.wheel_lift |= o.wheel_lift;
        s.flange_contact |= o.flange_contact;
        s.nadal_exceeded |= o.nadal_exceeded;
        s.energy_contact_j = o.energy_contact.to_f64();
        if let Some(w) = writer.as_mut() {
            line.clear();
            for (i, v) in vals.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&v.to_string());
            }
            writeln!(w, "{line}")?;
        }
    }
    s.steps = sim.steps();
    s.distance_m = sim
        .position()
        .metres_since::<f64>(railsim_kernel::Distance::from_metres(sc.run.start.0));
    let n = s.rows.max(1) as f64;
    s.rms_body_ay_front = (say / n).sqrt();
    s.rms_body_az_front = (saz / n).sqrt();
    s.specific_resistance_n_per_kn = if s.distance_m > 0.0 {
        s.energy_contact_j / s.distance_m / (weight / 1000.0)
    } else {
        0.0
    };
    s.hash = format!("{:016x}", h.finish());
    if let (Some(mut w), Some(t), Some(o)) = (writer, tmp, out) {
        w.flush()?;
        drop(w);
        std::fs::rename(&t, o)?;
    }
    Ok((s, rec))
}
