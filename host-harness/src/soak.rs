//! `railsim soak`: a long f32 run of the full vehicle on stochastic track, checking what
//! a long HIL session depends on (README "Hardening"):
//!
//! * **no drift in the track statistics**: the RMS of each irregularity channel per block
//!   (default 100 km) against the spectrum's variance σ² = ∫S dΩ, within a tolerance
//!   derived from the spectrum: for a Gaussian process sampled over a block of length L
//!   (≫ its correlation length), Var(σ̂²) ≈ (2π/L)·∫S² dΩ (one-sided S, Parseval), so the
//!   block RMS has relative standard deviation s = ½·√((2π/L)∫S²dΩ)/σ². Every block must
//!   lie within 5 s of σ, the mean of the blocks within 5 s/√n, and the least-squares
//!   change from the first to the last block within 5 s·√(12/n). The channels are read
//!   from an [`IrregularityStream`] with the simulation's stream parameters, in f32,
//!   sample by sample alongside it: the same code and precision that feed the vehicle
//!   (the realisation depends only on seed, spectra and Δx);
//! * **no loss of position precision**: the kernel's [`Distance`] after n steps equals
//!   n × (the per-step increment the kernel adds, Distance(f32(V)·f32(dt))) exactly, in
//!   integers, and differs from the nominal n·V·dt (f64) by no more than the f32 rounding
//!   of V·dt plus half a Q32.32 unit per step;
//! * **finite outputs throughout**: every step accepted, all 146 channels finite at every
//!   `check_every`-th step;
//! * **reproducibility**: a final hash (FNV-1a over the canonical bits of the state, the
//!   step counter and the position) equal between two runs (`--twice`: two threads).

#![allow(clippy::needless_range_loop)] // per-channel arrays indexed together

use railsim_kernel::scalar::Fnv1a;
use railsim_kernel::sim::{N_CHANNELS, SimParams, Simulation};
use railsim_kernel::track::TrackParams;
use railsim_kernel::track::spectrum::{Channel, Preset, RationalPsd};
use railsim_kernel::track::stream::{IrregularityStream, StreamParams};
use railsim_kernel::vehicle::model::Inputs;
use railsim_kernel::vehicle::params::VehicleParams;
use railsim_kernel::{Distance, Real};

/// What to soak.
#[derive(Clone, Debug)]
pub struct SoakOptions {
    /// Distance to run [m].
    pub distance: f64,
    /// Constant speed [m/s].
    pub speed: f64,
    /// Length of a statistics block [m].
    pub block: f64,
    /// Spectrum on all four channels.
    pub spectrum: Preset,
    pub seed: u64,
    /// Time step [s].
    pub dt: f64,
    /// Check the outputs every N steps.
    pub check_every: u64,
    /// Print a line per block on stderr.
    pub progress: bool,
}

/// Statistics of one block and channel.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Block {
    pub end_km: f64,
    /// RMS / σ per channel (alignment, gauge, vertical, cross level).
    pub rms_over_sigma: [f64; 4],
}

/// The result of [`soak`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct SoakReport {
    pub vehicle: String,
    pub spectrum: String,
    pub speed_m_s: f64,
    pub dt_s: f64,
    pub distance_km: f64,
    pub steps: u64,
    pub wall_s: f64,
    pub output_checks: u64,
    /// σ per channel [m] and the relative sampling standard deviation s of a block RMS.
    pub sigma_m: [f64; 4],
    pub block_rel_sd: [f64; 4],
    pub blocks: Vec<Block>,
    /// Worst |block RMS/σ − 1| / s over all blocks and channels (limit 5).
    pub worst_block_z: f64,
    /// |mean of blocks/σ − 1| / (s/√n), worst channel (limit 5).
    pub worst_mean_z: f64,
    /// Least-squares change first → last block / (s·√(12/n)), worst channel (limit 5).
    pub worst_drift_z: f64,
    /// Position: kernel Distance == steps × per-step increment, in integers.
    pub position_exact: bool,
    /// Position − steps·V·dt (f64) [m], and the bound from the f32 rounding [m].
    pub position_error_m: f64,
    pub position_bound_m: f64,
    pub state_hash: String,
    pub pass: bool,
    pub failures: Vec<String>,
}

/// ∫₀^∞ f(S(Ω)) dΩ by Ω = c·tan θ and composite Simpson on θ ∈ [0, π/2] (200 000 panels).
fn integral(psd: &RationalPsd, f: impl Fn(f64) -> f64) -> f64 {
    let c = psd.poles[..psd.n_poles]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(1e-3);
    let n = 200_000;
    let h = std::f64::consts::FRAC_PI_2 / n as f64;
    let g = |th: f64| {
        if th >= std::f64::consts::FRAC_PI_2 {
            return 0.0;
        }
        let t = th.tan();
        f(psd.eval(c * t)) * c * (1.0 + t * t)
    };
    let mut s = g(0.0) + g(std::f64::consts::FRAC_PI_2);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 * h);
    }
    s * h / 3.0
}

fn hash_state<T: Real>(sim: &Simulation<T, 128>) -> u64 {
    let mut h = Fnv1a::new();
    for x in sim.state() {
        h.write_real(*x);
    }
    h.write_u64(sim.steps());
    h.write_u64(sim.position().0 as u64);
    h.finish()
}

/// Runs the soak (f32, EMU preset on tangent track with `spectrum` on all channels).
pub fn soak(o: &SoakOptions) -> anyhow::Result<SoakReport> {
    type T = f32;
    let t0 = std::time::Instant::now();
    let vehicle = VehicleParams::emu();
    let mut spectra = [None; 4];
    for ch in Channel::ALL {
        spectra[ch as usize] = Some(o.spectrum.psd(ch, 304.8)?);
    }
    let stream = StreamParams {
        spectra,
        dx: 0.25,
        seed: o.seed,
    };
    let p = SimParams {
        vehicle: &vehicle,
        track: TrackParams {
            sections: &[],
            rail_centres: 1.5,
            stream,
            defects: &[],
        },
        dt: o.dt,
        start: 0.0,
        min_speed: o.speed,
        body_sensor_height: vehicle.carbody.cg_height,
        fade_in: 20.0,
        adhesion_zones: &[],
    };
    let mut sim = Simulation::<T, 128>::new_checked(&p)?;
    let s0 = sim.position();
    let mut track = IrregularityStream::<T, 16>::new_checked(&stream, s0)?;

    let mut sigma = [0.0; 4];
    let mut rel_sd = [0.0; 4];
    for ch in Channel::ALL {
        let psd = stream.spectra[ch as usize].expect("all four channels");
        let var = integral(&psd, |s| s);
        let var2 = integral(&psd, |s| s * s);
        sigma[ch as usize] = var.sqrt();
        rel_sd[ch as usize] = 0.5 * (2.0 * std::f64::consts::PI / o.block * var2).sqrt() / var;
    }

    let inp = Inputs {
        speed: T::from_f64(o.speed),
        ..Default::default()
    };
    // The increment the kernel adds per step (its own arithmetic: f32 V·dt → Q32.32).
    let ds = Distance::from_metres(T::from_f64(o.speed) * T::from_f64(o.dt));
    let steps_total = (o.distance / (o.speed * o.dt)).ceil() as u64;
    let dx = Distance::from_metres(stream.dx);
    let mut next_sample = s0;
    let mut sums = [0.0f64; 4];
    let mut count = 0u64;
    let mut block_end = o.block;
    let mut blocks = Vec::new();
    let mut failures = Vec::new();
    let mut checks = 0u64;
    let mut position_exact = true;
    let mut vals = [T::ZERO; N_CHANNELS];
    for k in 1..=steps_total {
        sim.step(&inp).map_err(|e| {
            anyhow::anyhow!(
                "step {k} (at {:.3} km): {e}",
                k as f64 * o.speed * o.dt / 1e3
            )
        })?;
        if k % o.check_every == 0 {
            let out = sim
                .outputs()
                .map_err(|e| anyhow::anyhow!("outputs at step {k}: {e}"))?;
            out.write_channels(&mut vals);
            checks += 1;
            if let Some(i) = vals.iter().position(|v| !v.is_finite()) {
                anyhow::bail!(
                    "step {k}: channel {} = {}",
                    railsim_kernel::sim::CHANNELS[i].0,
                    vals[i]
                );
            }
        }
        // Every stream sample the carbody has passed.
        while next_sample <= sim.position() {
            track.advance(next_sample, next_sample)?;
            let v = track.at(next_sample)?;
            for c in 0..4 {
                let x = f64::from(v[c].value);
                sums[c] += x * x;
            }
            count += 1;
            next_sample = next_sample.saturating_add(dx);
        }
        let travelled = sim.position().metres_since::<f64>(s0);
        if travelled >= block_end || k == steps_total {
            let exact = i128::from(sim.position().0 - s0.0) == i128::from(k) * i128::from(ds.0);
            position_exact &= exact;
            let rms = std::array::from_fn(|c| (sums[c] / count.max(1) as f64).sqrt() / sigma[c]);
            if o.progress {
                eprintln!(
                    "soak: {:>9.1} km, {:>7.0} s, rms/σ {:.4} {:.4} {:.4} {:.4}, position exact {exact}",
                    travelled / 1e3,
                    t0.elapsed().as_secs_f64(),
                    rms[0],
                    rms[1],
                    rms[2],
                    rms[3]
                );
            }
            // A trailing partial block shorter than half a block is not a block.
            if travelled >= block_end || travelled - (block_end - o.block) >= 0.5 * o.block {
                blocks.push(Block {
                    end_km: travelled / 1e3,
                    rms_over_sigma: rms,
                });
            }
            sums = [0.0; 4];
            count = 0;
            block_end += o.block;
        }
    }

    // Statistics of the blocks.
    let n = blocks.len() as f64;
    let (mut worst_block, mut worst_mean, mut worst_drift) = (0.0f64, 0.0f64, 0.0f64);
    for c in 0..4 {
        let xs: Vec<f64> = blocks.iter().map(|b| b.rms_over_sigma[c]).collect();
        let s = rel_sd[c];
        for (i, x) in xs.iter().enumerate() {
            let z = (x - 1.0).abs() / s;
            worst_block = worst_block.max(z);
            if z > 5.0 {
                failures.push(format!(
                    "{}: block {i}: rms/σ = {x:.4} ({z:.1} s)",
                    Channel::ALL[c].name()
                ));
            }
        }
        let mean = xs.iter().sum::<f64>() / n;
        let zm = (mean - 1.0).abs() / (s / n.sqrt());
        worst_mean = worst_mean.max(zm);
        if zm > 5.0 {
            failures.push(format!(
                "{}: mean rms/σ = {mean:.5} ({zm:.1} s/√n)",
                Channel::ALL[c].name()
            ));
        }
        if xs.len() >= 3 {
            let xbar = (n - 1.0) / 2.0;
            let sxx: f64 = (0..xs.len()).map(|i| (i as f64 - xbar).powi(2)).sum();
            let b = (0..xs.len())
                .map(|i| (i as f64 - xbar) * (xs[i] - mean))
                .sum::<f64>()
                / sxx;
            let change = b * (n - 1.0);
            let zd = change.abs() / (s * (12.0 / n).sqrt());
            worst_drift = worst_drift.max(zd);
            if zd > 5.0 {
                failures.push(format!(
                    "{}: drift of rms/σ first → last block {change:+.4} ({zd:.1} s·√(12/n))",
                    Channel::ALL[c].name()
                ));
            }
        }
    }
    if blocks.len() < 3 {
        failures.push(format!(
            "only {} blocks: no drift check (distance ≥ 3 blocks)",
            blocks.len()
        ));
    }

    // Position against the nominal distance.
    let steps = sim.steps();
    let pos = sim.position().metres_since::<f64>(s0);
    let nominal = steps as f64 * o.speed * o.dt;
    let err = pos - nominal;
    let bound = steps as f64
        * (o.speed * o.dt * 3.0 * f64::from(f32::EPSILON) / 2.0
            + 0.5 / railsim_kernel::distance::UNITS_PER_METRE);
    if !position_exact {
        failures.push("position: Distance != steps × per-step increment".into());
    }
    if err.abs() > bound {
        failures.push(format!(
            "position: {err:e} m from steps·V·dt, beyond the rounding bound {bound:e} m"
        ));
    }

    Ok(SoakReport {
        vehicle: "emu".into(),
        spectrum: format!("{:?}", o.spectrum),
        speed_m_s: o.speed,
        dt_s: o.dt,
        distance_km: pos / 1e3,
        steps,
        wall_s: t0.elapsed().as_secs_f64(),
        output_checks: checks,
        sigma_m: sigma,
        block_rel_sd: rel_sd,
        blocks,
        worst_block_z: worst_block,
        worst_mean_z: worst_mean,
        worst_drift_z: worst_drift,
        position_exact,
        position_error_m: err,
        position_bound_m: bound,
        state_hash: format!("{:016x}", hash_state(&sim)),
        pass: failures.is_empty(),
        failures,
    })
}
