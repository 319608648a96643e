//! The reduced lateral model for microcontrollers: lateral and yaw of the carbody, the two
//! bogie frames and the four wheelsets, laterally flexible rails, and **quasi-static wheel
//! loads** — the class of model of studies S1 (CMU transit car: "lateral and yaw
//! dynamics … laterally flexible rails") and S3 (34 DOF: "lateral and yaw for every rigid
//! body … equivalent track masses with lateral displacement").
//!
//! What it keeps from the full model ([`crate::vehicle::model`]), computed by the same code
//! paths where they exist: the vehicle parameters and their validation, the track as seen
//! by every body ([`Forcing`], including the Simpson relative frames of curves and
//! spirals), the wheel–rail geometry (conical or tabulated tread, flange contact as a
//! lateral spring–damper on the rail), the Hertz ellipse, Kalker coefficients, the creep
//! laws (Shen–Hedrick–Elkins or Polach) and the dissipated power; the primary and secondary
//! lateral and longitudinal (yaw) springs and dampers, yaw dampers, the lateral bump stop,
//! interaxle shear and bending stiffness; centrifugal and cant terms.
//!
//! What it drops, and how:
//! - vertical, roll and pitch motion: the wheel loads are quasi-static,
//!   Q = (m/4)·(a_z/2 ∓ a_u·h/(2b₀)) per wheel (weight and centrifugal share of each
//!   wheelset, load transfer by the unbalanced acceleration a_u at the vehicle's combined
//!   centre-of-mass height h; cross level adds to the cant). The normal force is Q/cos γ;
//!   the Hertz ellipse is computed from the quasi-static normal load at the nominal tread
//!   angle (once per stage time, not per evaluation: [`LateralForcing`]);
//! - wheelset spin: rolling at V/r₀, no traction torque (the torque inputs are ignored);
//! - yaw-damper series stiffness (a dashpot), bolster dynamics: a bolster is lumped into
//!   the carbody (its mass added); with a bolster, the bogie yaws against the carbody
//!   through the centre-pivot yaw spring–damper (the secondary sits between bolster and
//!   bogie and turns with the bogie), without one through the secondary's longitudinal
//!   springs and dampers at ±d_s, the secondary yaw stiffness and the yaw dampers;
//! - the spin creep moment (as the full model: C33 not found in the datasheet).
//!
//! State layout ([`NL`] = 45): carbody (y, ψ, ẏ, ψ̇) at 0, bogie k at [`bogie`]`(k)`,
//! wheelset i at [`wheelset`]`(i)`, each (y [m], ψ [rad], ẏ [m/s], ψ̇ [rad/s]) relative to
//! the track-following frame at its own position; rail under wheel j (2i left, 2i + 1
//! right) at [`rail`]`(j)`: lateral displacement [m] and velocity [m/s] (a massless rail
//! is first order: its velocity slot stays 0); [`ENERGY`]: contact energy [J].

use crate::contact::creep::{self, CreepInputs};
use crate::contact::profile::Profile;
use crate::contact::tabulated::RunProfile;
use crate::contact::zone::BODY_RUNNING;
use crate::distance::Distance;
use crate::scalar::Real;
use crate::sim::{Outputs, SimError, SimParams};
use crate::solver::{Rk4, System};
use crate::track::{Track, TrackError};
use crate::vehicle::model::{Faults, Forcing, Inputs, Model, WheelOut};
use crate::vehicle::params::VehicleParams;

/// Number of states.
pub const NL: usize = 45;
/// Carbody block.
/// Intact elements [1] of a left/right pair whose failure bits are `pair` (0…3): 2, 1, 0.
#[inline]
fn intact<T: Real>(pair: u8) -> T {
    T::from_f64(f64::from(2u8.saturating_sub(pair.count_ones() as u8)))
}

pub const CARBODY: usize = 0;
/// Block of bogie frame k (0 front).
pub const fn bogie(k: usize) -> usize {
    4 + 4 * k
}
/// Block of wheelset i (0 front).
pub const fn wheelset(i: usize) -> usize {
    12 + 4 * i
}
/// Rail under wheel j (2i left, 2i + 1 right): displacement, velocity.
pub const fn rail(j: usize) -> usize {
    28 + 2 * j
}
/// Accumulated contact energy [J].
pub const ENERGY: usize = 44;

/// The validated reduced vehicle.
#[derive(Clone, Debug)]
pub struct LateralModel<T: Real> {
    /// The full model: parameters, geometry offsets, contact constants.
    m: Model<T>,
    /// 1/mass of carbody (+ bolsters), 1/yaw inertia of the carbody.
    inv_mc: T,
    inv_izc: T,
    /// Secondary yaw stiffness and damping per bogie [N·m/rad, N·m·s/rad].
    k_sec_yaw: T,
    c_sec_yaw: T,
    /// One yaw damper's and (without bolster) one secondary damper's share of
    /// `c_sec_yaw`, c·d² [N·m·s/rad] (lost when it fails).
    c_yd_side: T,
    c_sx_side: T,
    /// Quasi-static loads: mass per wheelset [kg], h/(2b₀) [1].
    m_share: T,
    h_over_2b: T,
    /// 1/(2b₀) [1/m] (cross level → cant angle).
    inv_2b: T,
    /// Nominal tread: cos γ₀ and the static lateral force on the left wheel [N].
    cg0: T,
    rail_y0: T,
}

/// `p` with its two-point table replaced by the rigid contact point of every row
/// ([`LateralModel::new_checked`]).
fn one_point(
    p: &VehicleParams,
    t: &crate::contact::profile::Table<f64, { crate::vehicle::params::PROFILE_ROWS }>,
) -> VehicleParams {
    let mut q = p.clone();
    q.contact.profile = Profile::Table(t.rigid());
    q
}

impl<T: Real> LateralModel<T> {
    /// Validates `p` exactly as the full model does.
    pub fn new_checked(p: &VehicleParams) -> Result<Self, crate::vehicle::model::ModelError> {
        // A two-point table: this model has one contact per wheel and no vertical
        // dynamics to share the load between two, so it takes the rigid contact point of
        // every row (the point whose rise is higher, i.e. the one the rigid wheelset
        // touches: the contact jumps onto the flange where the rigid geometry does).
        let rigid;
        let p = match &p.contact.profile {
            Profile::Table(t) if t.has_second() => {
                rigid = one_point(p, t);
                &rigid
            }
            _ => p,
        };
        let m = Model::<T>::new_checked(p)?;
        let r = T::from_f64;
        let bolster_mass = p.bolster.map_or(0.0, |b| 2.0 * b.mass);
        let mc = p.carbody.mass + bolster_mass;
        let total = mc + 2.0 * p.bogie.mass + 4.0 * p.wheelset.mass;
        // Combined centre-of-mass height above the rail: bolsters at the secondary height.
        let h = (p.carbody.mass * p.carbody.cg_height
            + bolster_mass * p.secondary.height
            + 2.0 * p.bogie.mass * p.bogie.cg_height
            + 4.0 * p.wheelset.mass * p.wheel_radius)
            / total;
        let b0 = p.contact.b0;
        let ds = p.secondary.semi_spacing;
        let yd = 2.0 * p.yaw_damper.c * p.yaw_damper.semi_spacing * p.yaw_damper.semi_spacing;
        let (k_yaw, c_yaw) = match p.bolster {
            // The centre pivot, in series with the much stiffer secondary (ignored).
            Some(b) => (b.yaw_k, b.yaw_c + yd),
            None => (
                2.0 * p.secondary.k[0] * ds * ds + p.secondary_yaw,
                2.0 * p.secondary.c[0] * ds * ds + yd,
            ),
        };
        let cg0 = m.profile.first(T::ZERO, m.r0).cos;
        let mut out = Self {
            inv_mc: r(1.0 / mc),
            inv_izc: r(1.0 / p.carbody.izz),
            k_sec_yaw: r(k_yaw),
            c_sec_yaw: r(c_yaw),
            c_yd_side: r(yd / 2.0),
            c_sx_side: r(if p.bolster.is_some() {
                0.0
            } else {
                p.secondary.c[0] * ds * ds
            }),
            m_share: r(total / 4.0),
            h_over_2b: r(h / (2.0 * b0)),
            inv_2b: r(1.0 / (2.0 * b0)),
            cg0,
            rail_y0: T::ZERO,
            m,
        };
        // The static lateral force on the left wheel (normal and spin-creep parts), from
        // this model's own evaluation at the centred state on level tangent, so the rails
        // start in equilibrium (the spin-creep part is speed-independent for
        // Shen–Hedrick–Elkins; evaluated at 10 m/s for Polach).
        let level = crate::track::geometry::GeometryPoint {
            cant_cos: T::ONE,
            ..Default::default()
        };
        let tp = crate::track::TrackPoint {
            geometry: level,
            ..Default::default()
        };
        let track = Forcing {
            g_c: level,
            g_b: [level; 2],
            g_sec_mid: [level; 2],
            g_prim_mid: [level; 4],
            tps: [tp; 4],
            zone: None,
            zone_at: [None; 4],
            support: None,
            support_at: Default::default(),
        };
        let v = T::from_f64(10.0);
        let fc = LateralForcing {
            wheels: out.loads(&track, v),
            track,
        };
        let mut e = crate::vehicle::model::Eval::default();
        let inp = Inputs {
            speed: v,
            ..Default::default()
        };
        out.evaluate(&fc, &inp, &[T::ZERO; NL], &mut [T::ZERO; NL], Some(&mut e));
        out.rail_y0 = -e.wheels[0].y;
        Ok(out)
    }

    /// The full model it was built from.
    pub fn model(&self) -> &Model<T> {
        &self.m
    }

    /// Largest admissible RK4 step [s] at speed `v` [m/s]: the lateral elements of
    /// [`Model::stability_limit`] (rail on flange and support, primary springs, interaxle
    /// stiffness, the creep "dampers" f/V), without the vertical contact chain; a massive
    /// rail in flange contact as the damped oscillator it is, and the dampers (the yaw
    /// dampers are dashpots here) as first-order rates (below).
    pub fn stability_limit(&self, v: T) -> T {
        let m = &self.m;
        let (a, b) = m.hertz.semi_axes(m.q0 / self.cg0);
        let mut w2 = T::TWO * m.kp[1] * m.inv_m[2];
        w2 = w2.max(T::TWO * m.kp[0] * m.dp * m.dp * m.inv_i_w[2]);
        w2 = w2.max(T::from_f64(4.0) * m.kp[1] * m.inv_m[1]);
        w2 = w2.max(T::from_f64(4.0) * m.k_shear * m.inv_m[2]);
        w2 = w2
            .max(T::from_f64(4.0) * (m.k_bend + m.k_shear * m.x_wb[0] * m.x_wb[0]) * m.inv_i_w[2]);
        w2 = w2.max(m.k_flange * m.inv_m[2]);
        let mut lam = T::ZERO;
        if m.massless[0] {
            lam = lam.max((m.k_r[0] + m.k_flange) * m.inv_c_r[0]);
        } else {
            w2 = w2.max((m.k_flange + m.k_r[0]) * m.inv_m_r[0]);
        }
        let ve = (v * v + m.v_eps2).sqrt();
        let gab = m.shear * a * b;
        // The creep damping f22/V also acts on a massive rail (its velocity is in ξy):
        // at 30 m/s on the 100 kg rails this limits RK4 to ~0.8 ms; at dt = 1 ms the
        // rail chattered (ΣY RMS 10.4 kN against a converged 4.5 kN on FRA 6).
        if !m.massless[0] && m.m_r[0] > T::ZERO {
            let creep = gab * m.elastic.c22 * m.inv_m_r[0] / ve;
            lam = lam.max(creep);
            // In flange contact the rail mass sits on k_r + k_flange with the support,
            // flange and creep dampings acting together: m·s² + c·s + k = 0. Taking the
            // terms one at a time (as above) missed the sum: the EMU with failed yaw
            // dampers hunting into the flange at 200 km/h (100 kg rails) has a rail
            // eigenvalue of −2 525 1/s in flange contact (−1 949 centred; Jacobian of
            // this model), so RK4 needs h ≤ 1.10 ms, while the terms one at a time
            // admitted 2.16 ms; at 1.5 ms the rails chattered (peak rail velocity
            // 0.44 m/s against 0.19 m/s, ΣY RMS +33 %). The faster root, over-damped
            // −c/2m − √((c/2m)² − k/m), under-damped |s| = √(k/m); for the EMU at
            // 200 km/h it is −3 143 1/s (h ≤ 0.89 ms): conservative by the coupling to
            // the wheelset, which the single-mass root leaves out.
            let half = (m.c_r[0] + m.c_flange) * m.inv_m_r[0] * T::HALF + creep * T::HALF;
            let k_m = (m.k_r[0] + m.k_flange) * m.inv_m_r[0];
            let disc = half * half - k_m;
            let rate = if disc > T::ZERO {
                half + disc.sqrt()
            } else {
                k_m.sqrt()
            };
            lam = lam.max(rate);
            // Off the flange, the rails with their own damping against the wheelset
            // (see `Model::stability_limit`: the US transit car's −6 071 1/s at 50 ft/s).
            lam = lam.max(crate::vehicle::model::rails_on_creep_rate(
                m.c_r[0] * m.inv_m_r[0],
                creep,
                T::TWO * creep * m.m_r[0] * m.inv_m[2],
            ));
        }
        // Dampers as first-order rates c·(1/I_a + 1/I_b). The reduced model's yaw dampers
        // are pure dashpots (their series stiffness, which bounds the full model's, is
        // dropped): the EMU's 2 × 2 450 kN·s/m at ±1.3 m on a 2 400 kg·m² bogie frame give
        // 3 456 1/s, h ≤ 0.81 ms; the healthy EMU at 200 km/h went non-finite at
        // dt = 0.88 ms (step 1 826) and 1 ms (step 734), both admitted before. The
        // lateral secondary and the primary dampers alongside (small for the presets).
        lam = lam.max(self.c_sec_yaw * (m.inv_i_b[2] + T::TWO * self.inv_izc));
        let c_sec = match m.dampers_s[1].get() {
            Some(c) => c.max_slope(),
            None => m.cs[1],
        };
        lam = lam.max(T::TWO * c_sec * (m.inv_m[1] + T::TWO * self.inv_mc));
        lam = lam.max(T::TWO * m.cp[1] * (m.inv_m[2] + T::TWO * m.inv_m[1]));
        lam = lam.max(T::TWO * m.cp[0] * m.dp * m.dp * (m.inv_i_w[2] + T::TWO * m.inv_i_b[2]));
        lam = lam.max(T::TWO * gab * m.elastic.c22 / (ve / m.inv_m[2]));
        lam = lam.max(T::TWO * gab * m.elastic.c11 * m.b0 * m.b0 * m.inv_i_w[2] / ve);
        crate::solver::rk4_stability_limit(w2.sqrt().max(lam))
    }

    /// Quasi-static wheel loads Q [N] and Hertz semi-axes (a, b) [m] at the forcing's
    /// geometry and speed `v` [m/s].
    fn loads(&self, f: &Forcing<'_, T>, v: T) -> [(T, T, T); 8] {
        let mut out = [(T::ZERO, T::ZERO, T::ZERO); 8];
        for i in 0..4 {
            let tp = &f.tps[i];
            let g = tp.geometry;
            // Cross level tilts the plane like cant (h = z_right − z_left as in the layout):
            // φ grows by (z_r − z_l)/(2b₀), sin φ by cos φ times that.
            let dphi = (tp.right_vertical.value - tp.left_vertical.value) * self.inv_2b;
            let (sp, cp) = (g.cant_sin + g.cant_cos * dphi, g.cant_cos);
            let v2k = v * v * g.curvature;
            let a_u = v2k * cp - self.m.g * sp;
            let a_z = self.m.g * cp + v2k * sp;
            // The inertial force −m·a_u loads the right wheel for a_u > 0 (left curve).
            let half = a_z * T::HALF;
            let tr = a_u * self.h_over_2b;
            for (wi, q) in [(0, half - tr), (1, half + tr)] {
                let q = (self.m_share * q).max(T::ZERO);
                let (a, b) = self.m.hertz.semi_axes(q / self.cg0);
                out[2 * i + wi] = (q, a, b);
            }
        }
        out
    }

    /// Derivative of the state; optionally the per-wheel results.
    pub fn evaluate(
        &self,
        fc: &LateralForcing<T>,
        inp: &Inputs<T>,
        x: &[T; NL],
        dx: &mut [T; NL],
        mut out: Option<&mut crate::vehicle::model::Eval<T>>,
    ) {
        let m = &self.m;
        let f = &fc.track;
        let v = inp.speed;
        let ve = (v * v + m.v_eps2).sqrt();
        let inv_ve = T::ONE / ve;
        let mu_w = inp.friction.unwrap_or([m.mu; 8]);
        let body = |o: usize| ([x[o], x[o + 1]], [x[o + 2], x[o + 3]]);
        // Loads (lateral force, yaw moment) per body.
        let mut lc = [T::ZERO; 2];
        let mut lb = [[T::ZERO; 2]; 2];
        let mut lw = [[T::ZERO; 2]; 4];
        let (qc, vc) = body(CARBODY);
        let v2 = v * v;

        // Secondary: carbody (A, attachment at ξ = x_b) – bogie k (B, at its centre).
        for k in 0..2 {
            let (qb, vb) = body(bogie(k));
            let rel = Model::rel(&f.g_c, &f.g_b[k], &f.g_sec_mid[k], m.x_b[k], v);
            let xb = m.x_b[k];
            let d = qb[0] + rel.q[0] - (qc[0] + qc[1] * xb);
            let dd = vb[0] + rel.v[0] - (vc[0] + vc[1] * xb);
            // Failed dampers (fault injection) lose their side's share. Healthy, the
            // factor is exactly 2: the same bits as without faults.
            let failed = Faults::pair(inp.faults.secondary_damper, k);
            let n_ok = intact::<T>(failed);
            let damp = match m.dampers_s[1].get() {
                Some(c) => n_ok * c.eval(dd),
                None => n_ok * m.cs[1] * dd,
            };
            let fy = -(T::TWO * m.ks[1] * d + damp) - m.bump.eval(d);
            let dpsi = qb[1] + rel.q[4] - qc[1];
            let dpsi_v = vb[1] + rel.v[4] - vc[1];
            // A failed yaw damper loses its c·d², a failed secondary damper (no bolster)
            // its longitudinal c·d_s² (healthy: c_sec_yaw − 0, exact).
            let yaw_failed = Faults::pair(inp.faults.yaw_damper, k);
            let lost = (T::TWO - intact::<T>(yaw_failed)) * self.c_yd_side
                + (T::TWO - intact::<T>(failed)) * self.c_sx_side;
            let c_yaw = self.c_sec_yaw - lost;
            let mz = -(self.k_sec_yaw * dpsi + c_yaw * dpsi_v);
            lb[k][0] += fy;
            lb[k][1] += mz;
            lc[0] -= fy;
            lc[1] -= mz + xb * fy;
        }

        // Interaxle shear and bending between the wheelsets of a bogie.
        if m.k_shear > T::ZERO || m.k_bend > T::ZERO {
            for k in 0..2 {
                let (ia, ib) = (2 * k, 2 * k + 1);
                let (qa, _) = body(wheelset(ia));
                let (qbb, _) = body(wheelset(ib));
                let d = m.x_wb[ib] - m.x_wb[ia];
                let rel = Model::rel(&f.tps[ia].geometry, &f.tps[ib].geometry, &f.g_b[k], d, v);
                let half = d * T::HALF;
                // Lateral offset at the midpoint between the axles.
                let dy = (qbb[0] + rel.q[0] - (qbb[1] + rel.q[4]) * half) - (qa[0] + qa[1] * half);
                let fs = -m.k_shear * dy;
                let tb = -m.k_bend * (qbb[1] + rel.q[4] - qa[1]);
                lw[ib][0] += fs;
                lw[ib][1] += tb - half * fs;
                lw[ia][0] -= fs;
                lw[ia][1] -= tb + half * fs;
            }
        }

        // Primary and contacts.
        let mut power = T::ZERO;
        let mut power_input = T::ZERO;
        for i in 0..4 {
            let k = i / 2;
            let o = wheelset(i);
            let (qw, vw) = body(o);
            let (qb, vb) = body(bogie(k));
            let tp = &f.tps[i];
            let rel = Model::rel(&f.g_b[k], &tp.geometry, &f.g_prim_mid[i], m.x_wb[i], v);
            let xw = m.x_wb[i];
            let d = qw[0] + rel.q[0] - (qb[0] + qb[1] * xw);
            let dd = vw[0] + rel.v[0] - (vb[0] + vb[1] * xw);
            let dpsi = qw[1] + rel.q[4] - qb[1];
            let dpsi_v = vw[1] + rel.v[4] - vb[1];
            // The intact springs and dampers of the axlebox pair (fault injection; healthy
            // both factors are exactly 2, and scaling by 2 is exact: the same bits).
            let nk = intact::<T>(Faults::pair(inp.faults.primary_spring, i));
            let nc = intact::<T>(Faults::pair(inp.faults.primary_damper, i));
            let dp2 = m.dp * m.dp;
            let fy = -(nk * m.kp[1] * d + nc * m.cp[1] * dd);
            let mz = -dp2 * (nk * m.kp[0] * dpsi + nc * m.cp[0] * dpsi_v);
            lw[i][0] += fy;
            lw[i][1] += mz;
            lb[k][0] -= fy;
            lb[k][1] -= mz + xw * fy;

            let kappa = tp.geometry.curvature;
            let yaw_rate = vw[1] * inv_ve + kappa;
            let mut sum_y = T::ZERO;
            for (wi, side) in [(0usize, T::ONE), (1usize, -T::ONE)] {
                // & 7 changes nothing (i < 4, wi < 2) but lets the compiler prove every
                // index below in bounds: no panic branch on the step path.
                let j = (2 * i + wi) & 7;
                let ro = rail(j);
                let lat = if wi == 0 {
                    tp.left_lateral
                } else {
                    tp.right_lateral
                };
                let yr = x[ro];
                let vyr = if m.massless[0] { T::ZERO } else { x[ro + 1] };
                let dy = side * (qw[0] - yr - lat.value);
                let ddy = side * (vw[0] - vyr - v * lat.slope);
                let (r, sg, cg, pos) = match (&m.profile, m.tread_trig) {
                    (RunProfile::Conical(c), Some((sg, cg))) => {
                        (c.r0 + c.tan_gamma * dy, sg, cg, dy)
                    }
                    _ => {
                        let p = m.profile.first(dy, m.r0);
                        (p.radius, p.sin, p.cos, p.position)
                    }
                };
                let (q, a, b) = fc.wheels[j];
                let nf = q / cg;
                // The tread forces act at the arm b₀ − Δy_c (below): the yaw-rate slip too.
                let lever = m.b0 - pos;
                let xi_x = -(r - m.r0) * m.inv_r0 - side * lever * yaw_rate;
                // In the contact plane (see the full model; no vertical slip here).
                let xi_y = cg * ((vw[0] - vyr - v * lat.slope) * inv_ve - qw[1]);
                let xi_sp = yaw_rate * cg - side * sg / r;
                let ci = CreepInputs {
                    xi_x,
                    xi_y,
                    xi_sp,
                    normal_force: nf,
                    mu: mu_w[j],
                    a,
                    b,
                    g_modulus: m.shear,
                    c11: m.elastic.c11,
                    c22: m.elastic.c22,
                    c23: m.elastic.c23,
                    speed: ve,
                };
                let cf = creep::creep_forces(m.law, ci);
                let mut p = cf.power;
                let mut fx = cf.fx;
                let mut fyw = -side * nf * sg + cf.fy * cg;
                // Yaw: the longitudinal force at its arm and the spin moment's vertical
                // component (see the full model).
                let mut mzw = -side * lever * cf.fx + cg * cf.mz;
                let mut flange = false;
                // The prescribed motion's power (outputs only; see Eval::power_input).
                let ddy_p = -side * v * lat.slope;
                let mut p_in = if out.is_some() {
                    let xi_x = -(r - m.r0) * m.inv_r0 - side * lever * kappa;
                    let xi_y = -cg * (v * lat.slope * inv_ve + qw[1]);
                    let xi_sp = kappa * cg - side * sg / r;
                    nf * sg * ddy_p - ve * (cf.fx * xi_x + cf.fy * xi_y + cf.mz * xi_sp)
                } else {
                    T::ZERO
                };
                if let Some(fc) =
                    m.flange_contact(dy, ddy, side, yaw_rate, T::ZERO, inv_ve, ve, mu_w[j])
                {
                    flange = true;
                    if out.is_some() {
                        let xi_x = -(fc.radius - m.r0) * m.inv_r0 - side * m.b0 * kappa;
                        p_in += fc.lateral * ddy_p - ve * fc.fx * xi_x;
                    }
                    fyw -= side * fc.lateral;
                    mzw -= side * m.b0 * fc.fx;
                    p -= ve * fc.fx * fc.xi_x;
                    fx += fc.fx;
                }
                lw[i][0] += fyw;
                lw[i][1] += mzw;
                power += p;
                power_input += p_in;
                sum_y += fyw;
                // Rail: the force on it less its static part (the spread force).
                let fry = -fyw + side * self.rail_y0;
                if m.massless[0] {
                    dx[ro] = (fry - m.k_r[0] * yr) * m.inv_c_r[0];
                } else {
                    dx[ro] = vyr;
                    dx[ro + 1] = (fry - m.k_r[0] * yr - m.c_r[0] * vyr) * m.inv_m_r[0];
                }
                if let Some(e) = out.as_deref_mut() {
                    // Always on the running rail (no zones here): the tread, and the
                    // flange spring when it touches.
                    let on = u8::from(q > T::ZERO);
                    let flanged = u8::from(flange);
                    e.wheels[j] = WheelOut {
                        contacts: on + flanged,
                        check_y: T::ZERO,
                        bodies: [BODY_RUNNING * on, BODY_RUNNING * flanged],
                        cp_wheel: pos,
                        cp_rail: dy - pos,
                        q,
                        y: -side * fyw,
                        fx,
                        fy: cf.fy,
                        dy,
                        penetration: T::ZERO,
                        power: p,
                        mz: cf.mz,
                        flange,
                    };
                }
            }
            if let Some(e) = out.as_deref_mut() {
                e.axle_sum_y[i] = sum_y;
            }
        }

        // Equations of motion: ÿ = F/m − a_u, ψ̈ = M/I − V²·dκ/ds.
        let mut rigid = |o: usize,
                         l: &[T; 2],
                         inv_m: T,
                         inv_i: T,
                         g: &crate::track::geometry::GeometryPoint<T>| {
            let a_u = v2 * g.curvature * g.cant_cos - m.g * g.cant_sin;
            dx[o] = x[o + 2];
            dx[o + 1] = x[o + 3];
            dx[o + 2] = l[0] * inv_m - a_u;
            dx[o + 3] = l[1] * inv_i - v2 * g.curvature_rate;
        };
        for i in 0..4 {
            rigid(
                wheelset(i),
                &lw[i],
                m.inv_m[2],
                m.inv_i_w[2],
                &f.tps[i].geometry,
            );
        }
        let [eb0, eb1, ec] = [&inp.body_loads[1], &inp.body_loads[2], &inp.body_loads[0]];
        for (k, e) in [eb0, eb1].into_iter().enumerate() {
            let l = [lb[k][0] + e[0], lb[k][1] + e[4]];
            rigid(bogie(k), &l, m.inv_m[1], m.inv_i_b[2], &f.g_b[k]);
        }
        let l = [lc[0] + ec[0], lc[1] + ec[4]];
        rigid(CARBODY, &l, self.inv_mc, self.inv_izc, &f.g_c);
        dx[ENERGY] = power;
        if let Some(e) = out {
            e.power = power;
            e.power_input = power_input;
        }
    }
}

/// The time-only inputs of the reduced model: the track seen by each body, and the
/// quasi-static wheel loads and ellipses that follow from it at the step's speed.
#[derive(Clone, Copy, Debug, Default)]
pub struct LateralForcing<T: Real> {
    /// (The reduced model has no contact zones.)
    pub track: Forcing<'static, T>,
    /// Per wheel: Q [N], semi-axes a, b [m].
    pub wheels: [(T, T, T); 8],
}

/// The reduced model over one step, as an ODE [`System`].
struct Stepping<'a, T: Real, const W: usize> {
    model: &'a LateralModel<T>,
    track: &'a Track<'static, T, W>,
    s0: Distance,
    inputs: Inputs<T>,
}

impl<T: Real, const W: usize> System<T, NL> for Stepping<'_, T, W> {
    type Error = TrackError;
    type Forcing = LateralForcing<T>;
    fn forcing(&self, _t: T, tau: T, f: &mut LateralForcing<T>) -> Result<(), TrackError> {
        // The stage point from τ (not from t − t0, which rounds): τ = h is exactly the
        // next step's start, s0 + V·dt.
        let s = self
            .s0
            .saturating_add(Distance::from_metres(self.inputs.speed * tau));
        self.model.m.forcing_into(self.track, s, &mut f.track)?;
        f.wheels = self.model.loads(&f.track, self.inputs.speed);
        Ok(())
    }
    fn derivative(
        &self,
        f: &LateralForcing<T>,
        x: &[T; NL],
        dx: &mut [T; NL],
    ) -> Result<(), TrackError> {
        self.model.evaluate(f, &self.inputs, x, dx, None);
        Ok(())
    }
}

/// The reduced-model simulation: same parameters, inputs and output channels as
/// [`crate::sim::Simulation`] (Q channels: the quasi-static loads; vertical
/// accelerations and penetrations: 0; the carbody lateral acceleration is the same at
/// every height, there is no roll).
#[derive(Clone, Debug)]
pub struct LateralSimulation<T: Real, const W: usize> {
    model: LateralModel<T>,
    track: Track<'static, T, W>,
    state: [T; NL],
    rk: Rk4<T, NL>,
    /// The last step's end forcing, the position and the speed it is for (the
    /// quasi-static wheel loads depend on V): reused by a step that starts there at that
    /// speed (see [`Rk4::step_reusing`]).
    forcing: LateralForcing<T>,
    forcing_at: Option<(Distance, T)>,
    dt: T,
    steps: u64,
    s0: Distance,
    s: Distance,
    reach: T,
    x_b: T,
    semi_wheelbase: T,
    nadal: T,
    last_inputs: Inputs<T>,
}

impl<T: Real, const W: usize> LateralSimulation<T, W> {
    /// Validates everything (as [`crate::sim::Simulation::new_checked`], with the reduced
    /// model's own stability limit) and starts centred at `start`. Adhesion zones are not
    /// supported by the reduced model (friction per wheel through [`Inputs::friction`]).
    pub fn new_checked(p: &SimParams<'_>) -> Result<Self, SimError> {
        if !(p.dt.is_finite()
            && p.dt > 0.0
            && p.start.is_finite()
            && p.min_speed.is_finite()
            && p.min_speed >= 0.0
            && p.body_sensor_height.is_finite()
            && p.fade_in.is_finite()
            && p.fade_in >= 0.0)
            || !p.adhesion_zones.is_empty()
        {
            return Err(SimError::BadInput);
        }
        let model = LateralModel::<T>::new_checked(p.vehicle).map_err(SimError::Model)?;
        crate::sim::params_plausible(p)?;
        let limit = model.stability_limit(T::from_f64(p.min_speed)).to_f64();
        crate::sim::check_dt(p.dt, limit)?;
        let (track, reach) = crate::sim::start_track(p)?;
        let s0 = Distance::from_metres(p.start);
        Ok(Self {
            model,
            track,
            state: [T::ZERO; NL],
            rk: Rk4::new(),
            forcing: LateralForcing::default(),
            forcing_at: None,
            dt: T::from_f64(p.dt),
            steps: 0,
            s0,
            s: s0,
            reach: T::from_f64(reach),
            x_b: T::from_f64(p.vehicle.bogie_semi_spacing),
            semi_wheelbase: T::from_f64(p.vehicle.semi_wheelbase),
            nadal: T::from_f64(crate::sim::nadal_limit(p.vehicle)),
            last_inputs: Inputs::default(),
        })
    }

    pub fn model(&self) -> &LateralModel<T> {
        &self.model
    }
    pub fn state(&self) -> &[T; NL] {
        &self.state
    }
    pub fn set_state(&mut self, x: [T; NL]) {
        self.state = x;
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// t = n·dt [s].
    pub fn time(&self) -> T {
        crate::solver::time_at(self.steps, self.dt)
    }
    pub fn position(&self) -> Distance {
        self.s
    }
    pub fn dt(&self) -> T {
        self.dt
    }

    /// One fixed step with `inputs` held over it; the same input checks and error
    /// contract as the full simulation (state untouched on error).
    pub fn step(&mut self, inputs: &Inputs<T>) -> Result<(), SimError> {
        crate::sim::check_inputs(inputs)?;
        let ds = Distance::from_metres(inputs.speed * self.dt);
        let reach = Distance::from_metres(self.reach);
        self.track
            .advance(
                self.s.saturating_sub(reach),
                self.s.saturating_add(ds).saturating_add(reach),
            )
            .map_err(SimError::Track)?;
        let sys = Stepping {
            model: &self.model,
            track: &self.track,
            s0: self.s,
            inputs: *inputs,
        };
        let t = self.time();
        // Bitwise speed comparison (−0 ≠ +0 is harmless, NaN cannot get here).
        let reuse = self
            .forcing_at
            .is_some_and(|(s, v)| s == self.s && v.to_bits_u64() == inputs.speed.to_bits_u64());
        self.forcing_at = None;
        self.rk.step_reusing(
            &sys,
            t,
            self.dt,
            &mut self.state,
            &mut self.forcing,
            reuse,
            None,
        )?;
        self.steps += 1;
        self.s = self.s.saturating_add(ds);
        self.forcing_at = Some((self.s, inputs.speed));
        self.last_inputs = *inputs;
        Ok(())
    }

    /// Outputs at the current state (one extra evaluation).
    pub fn outputs(&self) -> Result<Outputs<T>, SimError> {
        let sys = Stepping {
            model: &self.model,
            track: &self.track,
            s0: self.s,
            inputs: self.last_inputs,
        };
        let mut fc = LateralForcing::default();
        sys.forcing(self.time(), T::ZERO, &mut fc)
            .map_err(SimError::Track)?;
        let mut e = crate::vehicle::model::Eval::default();
        let mut dx = [T::ZERO; NL];
        self.model
            .evaluate(&fc, &self.last_inputs, &self.state, &mut dx, Some(&mut e));
        let x = &self.state;
        let q0 = self.model.m.q0;
        let mut o = Outputs {
            t: self.time(),
            s: self.s.metres_since(self.s0),
            v: self.last_inputs.speed,
            wheels: e.wheels,
            power_contact: e.power,
            power_input: e.power_input,
            energy_contact: x[ENERGY],
            sum_y: e.axle_sum_y,
            ..Outputs::default()
        };
        crate::sim::wheel_summary(&mut o, q0, self.nadal);
        o.wheel_lift = e.wheels.iter().any(|w| w.q <= T::ZERO);
        for i in 0..4 {
            o.ws_y[i] = x[wheelset(i)];
            o.ws_aoa[i] = x[wheelset(i) + 1];
        }
        let g = &fc.track.g_c;
        let v = self.last_inputs.speed;
        let a_u = v * v * g.curvature * g.cant_cos - self.model.m.g * g.cant_sin;
        for (k, xi) in [self.x_b, -self.x_b].into_iter().enumerate() {
            o.body_ay[k] = dx[CARBODY + 2] + xi * dx[CARBODY + 3] + a_u;
        }
        let b = bogie(0);
        o.bogie1_ay_fr = dx[b + 2] + self.semi_wheelbase * dx[b + 3];
        crate::sim::finite_outputs(o)
    }
}
