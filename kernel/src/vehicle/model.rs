//! Equations of motion of the four-axle vehicle on the streamed track.
//!
//! Bodies and degrees of freedom (state layout below): carbody and two bogie frames
//! (lateral y, vertical z, roll φ, pitch θ, yaw ψ); four wheelsets (y, z, φ, ψ and the
//! spin perturbation ω about the nominal V/r₀); under each of the eight wheels an
//! equivalent rail mass with lateral and vertical spring–damper support (the co-running
//! track of studies.md S2/S3) — or a massless rail in equilibrium at every instant
//! (laterally with its velocity solved into the creepage; vertically Hertz and pad in
//! series, solved per contact, no state) — and the accumulated contact energy.
//!
//! Suspension: primary per axlebox and secondary per side as linear spring–dampers in
//! x, y, z at their lateral spacing and height; anti-roll bar and secondary yaw stiffness
//! per bogie; the lateral bump stop as a piecewise-linear characteristic (datasheet §4).
//! Small-angle point kinematics u = q_trans + ω × r; the vertical preload of each spring
//! is exchanged as a collinear action–reaction pair at the lower body's displaced
//! attachment, which keeps the gravity (P–Δ) roll moment of a high centre of mass and the
//! momentum balance of the whole vehicle. Forces exchanged between bodies at different s are not rotated
//! between their frames (error of order Δθ·F, Δθ ≲ 0.03 rad).
//!
//! Contact per wheel σ (+1 left, −1 right), wheel-to-rail lateral displacement
//! Δy = σ·(y_w − y_rail − η_lat) towards the flange:
//! * geometry from the profile (rolling radius r, contact angle γ), penetration
//!   δ = δ₀ + cos γ·[(z_rail + η_vert) − (z_w + σ·b₀·φ_w) + (r − r₀)] (normal approach);
//! * normal force N = C_H·δ^{3/2} + c·δ̇ (unilateral, wheel lift possible);
//! * creepages (Kalker, small angles, regularised speed V_e = √(V² + V_ε²)):
//!   ξx = −(r − r₀)/r₀ − σ(b₀ − Δy_c)(ψ̇/V_e + κ) − ω·r/V_e (Δy_c the contact position:
//!   the arm at which the forces act),
//!   ξy = cos γ·[(ẏ_w + r·φ̇_w − ẏ_rail − V·η′_lat)/V_e − ψ_w] (along the contact
//!   tangent, the lateral slip's share; the vertical slip's is left out),
//!   ξsp = (ψ̇/V_e + κ)·cos γ − σ·sin γ·(1/r + ω/V_e);
//! * creep forces by Kalker's linear theory saturated by Shen–Hedrick–Elkins or Polach;
//! * flange, conical profile: when Δy exceeds the flange clearance, a second contact on
//!   the flange face, modelled as a lateral spring–damper (studies.md S3) whose normal
//!   force at the flange angle adds to Q and carries a saturated longitudinal creep force;
//! * flange, two-point table (docs/contact-geometry.md): a second Hertz contact — the
//!   flange part's lowest point, with its own geometry and rise — like the first in
//!   every respect, both on the wheel's one rigid-body motion; a vehicle on a table rolls
//!   at the table's centred radius r₀;
//! * spin moment M_z = s·G·(ab)^{3/2}·C23·ξy (Kalker reciprocity; creep.rs), its vertical
//!   component cos γ·M_z on the wheelset yaw;
//! * dissipated power P = −V_e·(T_x·ξx + T_y·ξy + M_z·ξsp) ≥ 0 at every contact (flange:
//!   its T_x·ξx), integrated into the energy state; and the power the prescribed motion
//!   feeds in ([`Eval::power_input`]), which closes the mechanical energy balance.
//!
//! Split by concept into sibling modules whose public items are re-exported here: the
//! state layout (`layout.rs`), the inputs (`inputs.rs`) and outputs (`outputs.rs`), the
//! construction (`construction.rs`), the body kinematics and spring–dampers
//! (`kinematics.rs`), one wheel's contact (`wheel_contact.rs`) and the step-size limit
//! (`stability.rs`); the equations of motion (`evaluate_impl`) stay here in one piece.

use super::characteristic::{Characteristic, OptionalCharacteristic};
use super::params::PROFILE_ROWS;
use crate::contact::creep::CreepLaw;
use crate::contact::elastic::PointElastic;
use crate::contact::hertz::HertzConstants;
use crate::contact::tabulated::RunProfile;
use crate::contact::zone::{BODY_RUNNING, Bracket, ZoneRows};
use crate::distance::Distance;
use crate::scalar::Real;
use crate::solver::System;
use crate::stiff::{Anchors, Diagonal, MAX_STIFF};
use crate::track::geometry::GeometryPoint;
use crate::track::{Track, TrackError};

pub use super::construction::ModelError;
pub use super::inputs::{Faults, Inputs};
use super::kinematics::{Load, cross, point, preload_pair, preload_pairs};
pub use super::layout::{
    CARBODY, ENERGY, N, bogie, bolster, rail, state_envelope, wheelset, yaw_damper,
};
pub use super::outputs::{Eval, WheelOut};
pub(crate) use super::stability::rails_on_creep_rate;
use super::wheel_contact::{ContactForces, ContactKin, zone_contact};

/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;
/// Speed regularisation V_ε [m/s]: creepages divide by √(V² + V_ε²), so V → 0 stays finite.
pub const V_EPS: f64 = 0.1;

/// The validated vehicle: parameters rounded to `T` and derived constants.
#[derive(Clone, Debug)]
pub struct Model<T: Real> {
    pub(crate) m_b: T,
    pub(crate) m_w: T,
    pub(crate) i_w: [T; 3],
    pub(crate) r0: T,
    pub(crate) b0: T,
    /// Longitudinal positions relative to the carbody centre [m].
    pub(crate) x_b: [T; 2],
    pub(crate) x_w: [T; 4],
    /// Wheelset positions relative to their bogie [m].
    pub(crate) x_wb: [T; 4],
    /// The same offsets, and their halves, as fixed-point distances (no rounding per call).
    pub(crate) d_b: [Distance; 2],
    pub(crate) d_w: [Distance; 4],
    pub(crate) d_b_half: [Distance; 2],
    pub(crate) d_wb_half: [Distance; 4],
    /// sin/cos of the tread and flange contact angles when they are constant (conical),
    /// computed once. Kept here rather than derived per call inside the profile: measured,
    /// deriving them from tan γ on every evaluation costs 4 % of a step on the Cortex-M4F
    /// (libm's sqrtf is software there, ~80 instructions) for no change in results.
    pub(crate) tread_trig: Option<(T, T)>,
    pub(crate) flange_trig: Option<(T, T)>,
    pub(crate) kp: [T; 3],
    pub(crate) cp: [T; 3],
    pub(crate) dp: T,
    pub(crate) zeta_pb: T,
    pub(crate) zeta_pw: T,
    pub(crate) ks: [T; 3],
    pub(crate) cs: [T; 3],
    pub(crate) ds: T,
    pub(crate) zeta_sc: T,
    pub(crate) zeta_sb: T,
    pub(crate) k_roll: T,
    pub(crate) k_yaw: T,
    /// Yaw damper: damping [N·s/m], lateral semi-spacing [m], heights relative to the
    /// carbody and bogie centres of mass [m].
    pub(crate) c_yd: T,
    pub(crate) k_yd: T,
    pub(crate) d_yd: T,
    pub(crate) k_shear: T,
    pub(crate) k_bend: T,
    pub(crate) zeta_yc: T,
    pub(crate) zeta_yb: T,
    pub(crate) bump: Characteristic<T>,
    /// Non-linear secondary dampers (force vs velocity) per axis, replacing `cs`.
    pub(crate) dampers_s: [OptionalCharacteristic<T>; 3],
    pub(crate) m_r: [T; 2],
    pub(crate) k_r: [T; 2],
    pub(crate) c_r: [T; 2],
    /// Static preloads: primary per axlebox, secondary per side, wheel load [N].
    pub(crate) fp0: T,
    pub(crate) fs0: T,
    pub(crate) q0: T,
    /// Static Hertz penetration δ₀ [m].
    pub(crate) delta0: T,
    /// Static lateral force of the rails on the left wheel at state zero [N] (the right
    /// wheel's is its negative).
    pub(crate) rail_y0: T,
    pub(crate) hertz: HertzConstants<T>,
    /// The nominal contact's elastic constants (c_h, the semi-axes per √δ a₁·c_h^{1/3},
    /// b₁·c_h^{1/3} and √ of their product, Kalker's coefficients): every contact point's
    /// but a contact zone's with its own ([`crate::contact::elastic`]).
    pub(crate) elastic: PointElastic<T>,
    pub(crate) profile: RunProfile<T, PROFILE_ROWS>,
    /// The profile is a table with a second (flange-part) contact point: every wheel has
    /// two elastic contacts ([`Model::table_contact`] and the lookup it returns).
    pub(crate) two_point: bool,
    /// sin² of the steepest angle a table's second point can touch at (0 without one):
    /// the flange's Hertz spring seen laterally, for [`Model::stability_limit`].
    pub(crate) flange_sin2: T,
    /// Static vertical approach δ₀/cos γ₀ [m]: a second point's normal approach is
    /// cos γ₂·(this + the vertical motion + its rise).
    pub(crate) delta0_v: T,
    pub(crate) law: CreepLaw<T>,
    pub(crate) shear: T,
    pub(crate) mu: T,
    pub(crate) c_contact: T,
    pub(crate) k_flange: T,
    pub(crate) c_flange: T,
    pub(crate) g: T,
    pub(crate) v_eps2: T,
    /// Bolster: present, 1/mass, 1/yaw inertia, pivot lateral k, c, yaw k, c.
    pub(crate) has_bolster: bool,
    pub(crate) bl: [T; 6],
    /// 1/(carbody + bolsters) mass for the vertical equation.
    pub(crate) inv_m_cz: T,
    /// Reciprocals of the masses, inertias, r₀ and rail masses: the step path multiplies
    /// instead of dividing.
    pub(crate) inv_m: [T; 3],
    pub(crate) inv_i_c: [T; 3],
    pub(crate) inv_i_b: [T; 3],
    pub(crate) inv_i_w: [T; 3],
    pub(crate) inv_r0: T,
    pub(crate) inv_m_r: [T; 2],
    /// Massless rail directions (lateral, vertical) and 1/c of the supports. A massless
    /// lateral rail is in equilibrium with its own velocity in the creepage (solved in the
    /// contact passes); a massless vertical rail is quasi-static (below).
    pub(crate) massless: [bool; 2],
    pub(crate) inv_c_r: [T; 2],
    /// Quasi-static vertical rail: 1/k of its support [m/N], the static normal force's
    /// vertical component N₀·cos γ₀ [N] (the pad's preload), and the secant start
    /// 1/√(1 + cos²γ₀·k_sec/k) of the series solve (k_sec = N₀/δ₀, the Hertz secant
    /// stiffness at the static load), which makes the start exact at the static load.
    pub(crate) inv_k_rv: T,
    pub(crate) n0_cg0: T,
    pub(crate) qs_start: T,
    /// cos²γ₀·k_sec/k [1] (`qs_start` = 1/√(1 + this), at a support factor f: 1/√(1 +
    /// this/f)).
    pub(crate) qs_c: T,
    /// cos²γ₀/k of the vertical support [m/N] (the series compliance at γ₀).
    pub(crate) beta0: T,
}

/// The rail support under one wheel: the vehicle's, scaled by the track's support
/// profile there ([`crate::track::support`]; every factor 1 on plain track, where these
/// are the vehicle's own numbers, bit for bit).
#[derive(Clone, Copy, Debug)]
pub(super) struct WheelSupport<T: Real> {
    /// Support stiffness [N/m] and damping [N·s/m] (lateral, vertical).
    pub k: [T; 2],
    pub c: [T; 2],
    /// The static lateral spread force and vertical load the support carries at the
    /// rail's static place on plain track, times the stiffness factor [N] (the rail's
    /// unloaded place does not move: its support force is f·k·(unloaded − deflected)).
    pub y0: T,
    pub q0: T,
    /// Quasi-static vertical rail: 1/(f·k) [m/N] and the series solve's start.
    pub inv_k_v: T,
    pub qs_start: T,
}

/// Where the evaluation gets each wheel's [`WheelSupport`]: the vehicle's one support
/// for every wheel ([`PlainSupport`], plain track: nothing per wheel to build or read,
/// the step costs what it cost before support profiles existed) or one per wheel
/// ([`ScaledSupport`]). The evaluation is compiled for each (see `evaluate_dispatch`).
pub(super) trait SupportAt<T: Real>: Copy {
    fn at(&self, j: usize) -> WheelSupport<T>;
}

/// The vehicle's own support, read from the model where it is used (not copied into
/// the evaluation: eight more live floats cost the Cortex-M4F's register file 4 % of a
/// step, QEMU icount).
#[derive(Clone, Copy, Debug)]
pub(super) struct PlainSupport<'m, T: Real>(&'m Model<T>);

impl<T: Real> SupportAt<T> for PlainSupport<'_, T> {
    #[inline(always)]
    fn at(&self, _j: usize) -> WheelSupport<T> {
        self.0.plain_support()
    }
}

#[derive(Clone, Copy, Debug)]
pub(super) struct ScaledSupport<T: Real>([WheelSupport<T>; 8]);

impl<T: Real> SupportAt<T> for ScaledSupport<T> {
    #[inline(always)]
    fn at(&self, j: usize) -> WheelSupport<T> {
        self.0[j & 7]
    }
}

impl<T: Real> Model<T> {
    /// The friction coefficient parameter [1].
    pub fn friction(&self) -> T {
        self.mu
    }

    /// Static wheel load Q₀ [N].
    pub fn static_wheel_load(&self) -> T {
        self.q0
    }

    /// Total vehicle weight [N].
    pub fn weight(&self) -> T {
        (self.fs0 * T::from_f64(4.0)) + (T::TWO * self.m_b + T::from_f64(4.0) * self.m_w) * self.g
    }

    /// Longitudinal positions of the wheelsets relative to the carbody centre [m].
    pub fn wheelset_offsets(&self) -> [T; 4] {
        self.x_w
    }

    /// The derivative of the state, and optionally the per-wheel results. `dx` must be
    /// all zeros on entry (the integrator zeroes it before every call; some entries are
    /// accumulated, and those of absent elements are left untouched).
    pub fn evaluate<const W: usize>(
        &self,
        track: &Track<'_, T, W>,
        s_c: Distance,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
    ) -> Result<(), TrackError> {
        self.evaluate_rates(track, s_c, inp, x, dx, out)?;
        Ok(())
    }

    /// [`Model::evaluate`], also returning the rates the step's first stage names
    /// stiff ([`StiffRates`], [`push_stiff`]).
    pub(crate) fn evaluate_rates<const W: usize>(
        &self,
        track: &Track<'_, T, W>,
        s_c: Distance,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
    ) -> Result<StiffRates<T>, TrackError> {
        let f = self.forcing(track, s_c)?;
        Ok(self.evaluate_forced(&f, inp, x, dx, out))
    }

    /// The track as the vehicle sees it with its carbody centre at `s_c`: geometry at
    /// every body, at the suspension midpoints (for the Simpson heading in [`Model::rel`])
    /// and at every wheelset with its irregularities. Depends on position only, so one
    /// serves both RK4 midpoint stages ([`crate::solver::System`]).
    pub fn forcing<'z, const W: usize>(
        &self,
        track: &Track<'z, T, W>,
        s_c: Distance,
    ) -> Result<Forcing<'z, T>, TrackError> {
        let mut f = Forcing::default();
        self.forcing_into(track, s_c, &mut f)?;
        Ok(f)
    }

    /// The rail support under each wheel (2i left, 2i + 1 right): the vehicle's, or
    /// scaled by the factors of the track's support profile at the wheelsets.
    #[inline(always)]
    fn plain_support(&self) -> WheelSupport<T> {
        WheelSupport {
            k: self.k_r,
            c: self.c_r,
            y0: self.rail_y0,
            q0: self.q0,
            inv_k_v: self.inv_k_rv,
            qs_start: self.qs_start,
        }
    }

    /// The per-wheel support under a support profile's factors at the wheelsets.
    #[inline(always)]
    fn wheel_support(
        &self,
        rows: &crate::track::support::SupportRows<'_, T>,
        at: &[crate::track::support::SupportAt<T>; 4],
    ) -> ScaledSupport<T> {
        let mut sup = [self.plain_support(); 8];
        {
            let f = [
                rows.factors(&at[0]),
                rows.factors(&at[1]),
                rows.factors(&at[2]),
                rows.factors(&at[3]),
            ];
            for (j, w) in sup.iter_mut().enumerate() {
                // [k_y, c_y, k_z, c_z] of wheelset j/2's rail on side j%2.
                let a = f[(j / 2) & 3][j & 1];
                w.k = [self.k_r[0] * a[0], self.k_r[1] * a[2]];
                w.c = [self.c_r[0] * a[1], self.c_r[1] * a[3]];
                w.y0 = self.rail_y0 * a[0];
                w.q0 = self.q0 * a[2];
                w.inv_k_v = self.inv_k_rv / a[2];
                w.qs_start = T::ONE / (T::ONE + self.qs_c / a[2]).sqrt();
            }
        }
        ScaledSupport(sup)
    }

    /// [`Model::forcing`] written in place (the step path: no copies of the struct).
    pub fn forcing_into<'z, const W: usize>(
        &self,
        track: &Track<'z, T, W>,
        s_c: Distance,
        f: &mut Forcing<'z, T>,
    ) -> Result<(), TrackError> {
        let s_b = [
            s_c.saturating_add(self.d_b[0]),
            s_c.saturating_add(self.d_b[1]),
        ];
        // Every point read lies between the rear and the front wheelset (validated:
        // semi-wheelbase < bogie semi-spacing). On one constant section (tangent or
        // curve body: most of any run) their geometry needs no search per point; the
        // result is bit for bit that of `layout.at`.
        let s_w = [
            s_c.saturating_add(self.d_w[0]),
            s_c.saturating_add(self.d_w[1]),
            s_c.saturating_add(self.d_w[2]),
            s_c.saturating_add(self.d_w[3]),
        ];
        let span = track.layout.constant_span(s_w[3], s_w[0]);
        let geo = |s: Distance| match &span {
            Some(c) => c.at(s),
            None => track.layout.at(s),
        };
        f.g_c = geo(s_c);
        for k in 0..2 {
            f.g_b[k] = geo(s_b[k]);
            f.g_sec_mid[k] = geo(s_c.saturating_add(self.d_b_half[k]));
        }
        for i in 0..4 {
            f.g_prim_mid[i] = geo(s_b[i / 2].saturating_add(self.d_wb_half[i]));
            track.at_into_with(s_w[i], geo(s_w[i]), &mut f.tps[i])?;
            f.zone_at[i] = track.contact_zone().and_then(|z| z.locate(s_w[i]));
        }
        f.zone = track.contact_zone().map(|z| z.rows());
        f.support = track.support().map(|p| p.rows());
        if let Some(p) = track.support() {
            for i in 0..4 {
                f.support_at[i] = p.locate(s_w[i]);
            }
        }
        Ok(())
    }

    /// [`Model::evaluate`] with the track already read: the state-dependent dynamics.
    /// `dx` must be all zeros on entry. Cannot fail (non-finite results are the caller's
    /// check, see [`crate::solver`]).
    #[inline(never)]
    pub fn evaluate_forced(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
    ) -> StiffRates<T> {
        self.evaluate_dispatch(fc, inp, x, dx, out)
    }

    /// The step path's evaluation (specialised to "no outputs"), returning the spin
    /// rates: out of line, so that both integrator calls ([`Stepping::derivative`] and
    /// `derivative_diagonal`) share one copy. With an inlined copy in each, the M4F
    /// image was 1.66 MB against 1.11 MB (docs/rigs.md). Only the first stage uses the
    /// rates, but summing them there only saved 0.5 % of a step on x86_64 and cost
    /// 1.5 % on the M4F, so every stage sums them (docs/performance.md).
    #[inline(never)]
    fn evaluate_step(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
    ) -> StiffRates<T> {
        self.evaluate_dispatch(fc, inp, x, dx, None)
    }

    /// The two compiled versions of the evaluation, so that the co-running one carries
    /// nothing of the massless lateral rail's solve (600 instructions per step less,
    /// callgrind). Inlined: the step path ([`Stepping`]) gets both specialised to "no
    /// outputs", the outputs path ([`Model::evaluate_forced`]) its own.
    #[inline(always)]
    fn evaluate_dispatch(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
    ) -> StiffRates<T> {
        // Monomorphised per track and contact kind: the one-point path carries none of
        // the second points' arrays and branches (measured: 1.8 k instructions a step
        // when it did, callgrind).
        // A support profile (`track::support`): its own, unspecialised evaluation (one
        // copy per track and contact kind, shared by the step and the outputs path), so
        // that plain track keeps its code and the image its size.
        if let Some(rows) = &fc.support {
            return self.evaluate_supported(fc, inp, x, dx, out, rows);
        }
        if self.two_point && fc.zone.as_ref().is_some_and(|z| z.elastic()) {
            return self.evaluate_elastic(fc, inp, x, dx, out);
        }
        let s = PlainSupport(self);
        match (self.massless[0], self.two_point) {
            (true, false) => self.evaluate_impl::<true, false, false, _>(fc, inp, x, dx, out, s),
            (false, false) => self.evaluate_impl::<false, false, false, _>(fc, inp, x, dx, out, s),
            (true, true) => self.evaluate_impl::<true, true, false, _>(fc, inp, x, dx, out, s),
            (false, true) => self.evaluate_impl::<false, true, false, _>(fc, inp, x, dx, out, s),
        }
    }

    /// [`Model::evaluate_dispatch`] in a contact zone whose points carry their own
    /// elastic constants: its own copy, out of line, so that every other path keeps its
    /// code (with the constants' arrays in the plain path a step cost 1.5 k instructions
    /// more on S1002, 3.2 k on the quasi-static track, callgrind).
    #[cold]
    #[inline(never)]
    fn evaluate_elastic(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
    ) -> StiffRates<T> {
        let s = PlainSupport(self);
        if self.massless[0] {
            self.evaluate_impl::<true, true, true, _>(fc, inp, x, dx, out, s)
        } else {
            self.evaluate_impl::<false, true, true, _>(fc, inp, x, dx, out, s)
        }
    }

    /// [`Model::evaluate_dispatch`] under a support profile. Cold: the step path's
    /// call to it is then laid out of the way (without, the plain track's step cost 3 %
    /// more on the Cortex-M4F, QEMU icount; with, what it cost before profiles existed).
    #[cold]
    #[inline(never)]
    fn evaluate_supported(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        out: Option<&mut Eval<T>>,
        rows: &crate::track::support::SupportRows<'_, T>,
    ) -> StiffRates<T> {
        // (With a two-point table the copy that reads a zone's elastic constants where it
        // has them: this path is unspecialised anyway.)
        let s = self.wheel_support(rows, &fc.support_at);
        match (self.massless[0], self.two_point) {
            (true, false) => self.evaluate_impl::<true, false, false, _>(fc, inp, x, dx, out, s),
            (false, false) => self.evaluate_impl::<false, false, false, _>(fc, inp, x, dx, out, s),
            (true, true) => self.evaluate_impl::<true, true, true, _>(fc, inp, x, dx, out, s),
            (false, true) => self.evaluate_impl::<false, true, true, _>(fc, inp, x, dx, out, s),
        }
    }

    #[inline(always)]
    fn evaluate_impl<
        const MASSLESS_LATERAL: bool,
        const TWO_POINT: bool,
        const ELASTIC: bool,
        S: SupportAt<T>,
    >(
        &self,
        fc: &Forcing<'_, T>,
        inp: &Inputs<T>,
        x: &[T; N],
        dx: &mut [T; N],
        mut out: Option<&mut Eval<T>>,
        sup: S,
    ) -> StiffRates<T> {
        let v = inp.speed;
        let ve = (v * v + self.v_eps2).sqrt();
        let inv_ve = T::ONE / ve;
        let g = self.g;
        let mu_w = inp.friction.unwrap_or([self.mu; 8]);

        let body = |o: usize| -> ([T; 5], [T; 5]) {
            let mut q = [T::ZERO; 5];
            let mut w = [T::ZERO; 5];
            q.copy_from_slice(&x[o..o + 5]);
            w.copy_from_slice(&x[o + 5..o + 10]);
            (q, w)
        };
        let (qc, vc) = body(CARBODY);
        let qb = [body(bogie(0)), body(bogie(1))];
        let mut lc = Load::default();
        let mut lb = [Load::default(); 2];
        let mut lw = [Load::default(); 4];

        let (g_c, g_b, tps) = (&fc.g_c, &fc.g_b, &fc.tps);

        // Secondary suspension: carbody (A) – bogie k (B).
        for k in 0..2 {
            let rel = Self::rel(g_c, &g_b[k], &fc.g_sec_mid[k], self.x_b[k], v);
            let (mut q, mut w) = qb[k];
            for i in 0..5 {
                q[i] += rel.q[i];
                w[i] += rel.v[i];
            }
            // The secondary's upper body: the carbody, or the bolster (its lateral and yaw,
            // the carbody's vertical, roll and pitch): q_u = (y_bl − ψ_bl·x_b, z, φ, θ, ψ_bl)
            // puts the bolster's lateral position at the bogie centre.
            let ob = bolster(k);
            let (qu, vu) = if self.has_bolster {
                let xb = self.x_b[k];
                (
                    [x[ob] - x[ob + 1] * xb, qc[1], qc[2], qc[3], x[ob + 1]],
                    [x[ob + 2] - x[ob + 3] * xb, vc[1], vc[2], vc[3], x[ob + 3]],
                )
            } else {
                (qc, vc)
            };
            let mut lbl: Load<T> = Load::default();
            let sec_faults = Faults::pair(inp.faults.secondary_damper, k);
            let linear = !self.has_bolster
                && self.dampers_s.iter().all(|d| d.get().is_none())
                && sec_faults == 0;
            if linear {
                // Both sides at once (attachments differ only in the sign of η).
                let ra = [self.x_b[k], self.ds, self.zeta_sc];
                let rb = [T::ZERO, self.ds, self.zeta_sb];
                let (fl, fr) = Self::spring_pair(&self.ks, &self.cs, &qc, &vc, &ra, &q, &w, &rb);
                lb[k].add_pair(&rb, &fl, &fr, T::ONE);
                lc.add_pair(&ra, &fl, &fr, -T::ONE);
                preload_pairs(&mut lc, &qc, &ra, &mut lb[k], &q, &rb, self.fs0);
            }
            // Otherwise side by side (the bolster, non-linear damper and failed damper
            // cases).
            let sides: &[(usize, T)] = if linear {
                &[]
            } else {
                &[(0, T::ONE), (1, -T::ONE)]
            };
            for &(si, side) in sides {
                let ra = [self.x_b[k], side * self.ds, self.zeta_sc];
                let rb = [T::ZERO, side * self.ds, self.zeta_sb];
                let failed = Faults::has(inp.faults.secondary_damper, 2 * k + si);
                let cs = if failed { [T::ZERO; 3] } else { self.cs };
                let mut f = Self::spring(&self.ks, &cs, &qu, &vu, &ra, &q, &w, &rb);
                // Non-linear dampers: swap the linear term c·v for F(v) on those axes.
                for (ax, d) in self.dampers_s.iter().enumerate() {
                    if let (Some(d), false) = (d.get(), failed) {
                        let rel_v = point(&w, &rb)[ax] - point(&vc, &ra)[ax];
                        f[ax] += self.cs[ax] * rel_v - d.eval(rel_v);
                    }
                }
                lb[k].add(&rb, &f);
                if self.has_bolster {
                    // Lateral force and the yaw moment of the longitudinal force act on the
                    // bolster (its centre at ξ = 0); the rest on the carbody.
                    lbl.f[1] -= f[1];
                    lbl.m[2] += side * self.ds * f[0];
                    let fc = [-f[0], T::ZERO, -f[2]];
                    let mut m = cross(&ra, &fc);
                    // No yaw moment on the carbody: it went to the bolster.
                    m[2] = T::ZERO;
                    for i in 0..3 {
                        lc.f[i] += fc[i];
                        lc.m[i] += m[i];
                    }
                } else {
                    lc.add(&ra, &[-f[0], -f[1], -f[2]]);
                }
                preload_pair(&mut lc, &qc, &ra, &mut lb[k], &q, &rb, self.fs0);
            }
            if self.has_bolster {
                // Centre pivot between carbody and bolster at the bogie centre, at the
                // secondary height: lateral spring–damper and yaw spring–damper.
                let [inv_m, inv_i, kp, cp, ky, cy] = self.bl;
                let rc = [self.x_b[k], T::ZERO, self.zeta_sc];
                let d = x[ob] - point(&qc, &rc)[1] - qc[2] * self.zeta_sc;
                let dv = x[ob + 2] - point(&vc, &rc)[1] - vc[2] * self.zeta_sc;
                let fp = -(kp * d + cp * dv);
                let my = -(ky * (x[ob + 1] - qc[4]) + cy * (x[ob + 3] - vc[4]));
                lbl.f[1] += fp;
                lbl.m[2] += my;
                lc.add_y(&rc, -fp);
                lc.m[2] -= my;
                let gp = &g_b[k];
                let a_u = v * v * gp.curvature * gp.cant_cos - g * gp.cant_sin;
                dx[ob] = x[ob + 2];
                dx[ob + 1] = x[ob + 3];
                dx[ob + 2] = lbl.f[1] * inv_m - a_u;
                dx[ob + 3] = lbl.m[2] * inv_i - v * v * gp.curvature_rate;
            }
            // Yaw dampers (longitudinal, between carbody and bogie): a dashpot, or a
            // Maxwell element (series stiffness k_s) with internal displacement x_d:
            // F = −k_s·(Δ − x_d) on the bogie, ẋ_d = k_s·(Δ − x_d)/c.
            if self.c_yd > T::ZERO {
                for (si, side) in [(0usize, T::ONE), (1usize, -T::ONE)] {
                    if Faults::has(inp.faults.yaw_damper, 2 * k + si) {
                        // No force; dx of a series stiffness's state stays 0 (frozen).
                        continue;
                    }
                    let ra = [self.x_b[k], side * self.d_yd, self.zeta_yc];
                    let rb = [T::ZERO, side * self.d_yd, self.zeta_yb];
                    let f = if self.k_yd > T::ZERO {
                        let delta = point(&q, &rb)[0] - point(&qc, &ra)[0];
                        let xd = x[yaw_damper(k, si)];
                        let fx = -self.k_yd * (delta - xd);
                        dx[yaw_damper(k, si)] = -fx / self.c_yd;
                        [fx, T::ZERO, T::ZERO]
                    } else {
                        Self::spring(
                            &[T::ZERO; 3],
                            &[self.c_yd, T::ZERO, T::ZERO],
                            &qc,
                            &vc,
                            &ra,
                            &q,
                            &w,
                            &rb,
                        )
                    };
                    lb[k].add(&rb, &f);
                    lc.add(&ra, &[-f[0], -f[1], -f[2]]);
                }
            }
            // Bump stop on the lateral deflection at the bogie centre.
            let ra = [self.x_b[k], T::ZERO, self.zeta_sc];
            let rb = [T::ZERO, T::ZERO, self.zeta_sb];
            let d = point(&q, &rb)[1] - point(&qu, &ra)[1];
            let fb = -self.bump.eval(d);
            lb[k].add_y(&rb, fb);
            if self.has_bolster {
                // The bump stop between bogie and bolster.
                let [inv_m, ..] = self.bl;
                dx[bolster(k) + 2] -= fb * inv_m;
            } else {
                lc.add_y(&ra, -fb);
            }
            // Anti-roll bar and secondary yaw stiffness.
            let mr = -self.k_roll * (q[2] - qc[2]);
            let my = -self.k_yaw * (q[4] - qu[4]);
            lb[k].m[0] += mr;
            lc.m[0] -= mr;
            lb[k].m[2] += my;
            if self.has_bolster {
                let [_, inv_i, ..] = self.bl;
                dx[bolster(k) + 3] -= my * inv_i;
            } else {
                lc.m[2] -= my;
            }
        }

        // Interaxle shear and bending stiffness between the two wheelsets of a bogie
        // (front A, rear B seen in A's frame), acting at the bogie centre.
        if self.k_shear > T::ZERO || self.k_bend > T::ZERO {
            for k in 0..2 {
                let (ia, ib) = (2 * k, 2 * k + 1);
                let ws = |i: usize| {
                    let o = wheelset(i);
                    (
                        [x[o], x[o + 1], x[o + 2], T::ZERO, x[o + 3]],
                        [x[o + 4], x[o + 5], x[o + 6], T::ZERO, x[o + 7]],
                    )
                };
                let (qa, va) = ws(ia);
                let (mut qbb, mut vbb) = ws(ib);
                let d = self.x_wb[ib] - self.x_wb[ia];
                let rel = Self::rel(&tps[ia].geometry, &tps[ib].geometry, &g_b[k], d, v);
                for j in 0..5 {
                    qbb[j] += rel.q[j];
                    vbb[j] += rel.v[j];
                }
                let ra = [
                    self.x_wb[ib] * T::HALF - self.x_wb[ia] * T::HALF,
                    T::ZERO,
                    T::ZERO,
                ];
                let rb = [-ra[0], T::ZERO, T::ZERO];
                let f = Self::spring(
                    &[T::ZERO, self.k_shear, T::ZERO],
                    &[T::ZERO; 3],
                    &qa,
                    &va,
                    &ra,
                    &qbb,
                    &vbb,
                    &rb,
                );
                lw[ib].add(&rb, &f);
                lw[ia].add(&ra, &[-f[0], -f[1], -f[2]]);
                let tb = -self.k_bend * (qbb[4] - qa[4]);
                lw[ib].m[2] += tb;
                lw[ia].m[2] -= tb;
            }
        }

        // Primary suspension: bogie (A) – wheelset i (B), and the contact kinematics of
        // its two wheels.
        let mut ck = [ContactKin::<T>::default(); 8];
        let mut cfs = [ContactForces::<T>::default(); 8];
        // Second contact points (two-point tables only; left at no contact otherwise).
        let mut ck2 = [ContactKin::<T>::default(); 8];
        // The lateral force of a zone's check rail on each wheel's flange back [N] (≥ 0,
        // outwards; `contact::zone`).
        let mut check = [T::ZERO; 8];
        let mut cfs2 = [ContactForces::<T>::default(); 8];
        // The elastic constants of every point, [point][wheel], only in a contact zone
        // whose points carry their own (`contact::elastic`); elsewhere every point has
        // the vehicle's nominal ones (`el` below), and nothing is copied for them.
        let mut zel: Option<[[PointElastic<T>; 8]; 2]> = match &fc.zone {
            Some(z) if ELASTIC && TWO_POINT && z.elastic() => Some([[self.elastic; 8]; 2]),
            _ => None,
        };
        for i in 0..4 {
            let k = i / 2;
            let o = wheelset(i);
            let qw = [x[o], x[o + 1], x[o + 2], T::ZERO, x[o + 3]];
            let vw = [x[o + 4], x[o + 5], x[o + 6], T::ZERO, x[o + 7]];
            let rel = Self::rel(
                &g_b[k],
                &tps[i].geometry,
                &fc.g_prim_mid[i],
                self.x_wb[i],
                v,
            );
            let (mut q, mut w) = (qw, vw);
            for j in 0..5 {
                q[j] += rel.q[j];
                w[j] += rel.v[j];
            }
            let (qa, va) = &qb[k];
            if Faults::pair(inp.faults.primary_spring | inp.faults.primary_damper, i) == 0 {
                // Both axleboxes at once (attachments differ only in the sign of η).
                let ra = [self.x_wb[i], self.dp, self.zeta_pb];
                let rb = [T::ZERO, self.dp, self.zeta_pw];
                let (fl, fr) = Self::spring_pair(&self.kp, &self.cp, qa, va, &ra, &q, &w, &rb);
                lw[i].add_pair(&rb, &fl, &fr, T::ONE);
                lb[k].add_pair(&ra, &fl, &fr, -T::ONE);
                preload_pairs(&mut lb[k], qa, &ra, &mut lw[i], &q, &rb, self.fp0);
            } else {
                // A failed element: axlebox by axlebox.
                for (si, side) in [(0usize, T::ONE), (1usize, -T::ONE)] {
                    let broken = Faults::has(inp.faults.primary_spring, 2 * i + si);
                    let failed = Faults::has(inp.faults.primary_damper, 2 * i + si);
                    let kp = if broken { [T::ZERO; 3] } else { self.kp };
                    let cp = if failed { [T::ZERO; 3] } else { self.cp };
                    let ra = [self.x_wb[i], side * self.dp, self.zeta_pb];
                    let rb = [T::ZERO, side * self.dp, self.zeta_pw];
                    let f = Self::spring(&kp, &cp, qa, va, &ra, &q, &w, &rb);
                    lw[i].add(&rb, &f);
                    lb[k].add(&ra, &[-f[0], -f[1], -f[2]]);
                    if !broken {
                        preload_pair(&mut lb[k], qa, &ra, &mut lw[i], &q, &rb, self.fp0);
                    }
                }
            }

            let tp = &tps[i];
            let yaw_rate = vw[4] * inv_ve + tp.geometry.curvature;
            let spin = x[o + 8];
            for (wi, side) in [(0usize, T::ONE), (1usize, -T::ONE)] {
                // & 7 changes nothing (i < 4, wi < 2) but lets the compiler prove every
                // index below in bounds: no panic branch on the step path.
                let j = (2 * i + wi) & 7;
                let ro = rail(j);
                let (lat, vert) = if wi == 0 {
                    (tp.left_lateral, tp.left_vertical)
                } else {
                    (tp.right_lateral, tp.right_vertical)
                };
                // A massless rail's velocity is not a state: left out here (the lateral
                // one is solved below); a quasi-static vertical rail has no position state
                // either (its deflection is in the contact solve).
                let yr = x[ro];
                let zr = if self.massless[1] { T::ZERO } else { x[ro + 1] };
                let vyr = if self.massless[0] { T::ZERO } else { x[ro + 2] };
                let vzr = if self.massless[1] { T::ZERO } else { x[ro + 3] };
                let dy = side * (qw[0] - yr - lat.value);
                let ddy = side * (vw[0] - vyr - v * lat.slope);
                // With the contact point: how far the nominal contact point rises into
                // contact, and its rate per Δy. A cone's (or a table's without a rise)
                // r − r₀ and tan γ; a table's rise from the rigid-wheelset geometry where
                // it has one, which stays continuous where the contact point (and r)
                // jumps onto the flange.
                // In a contact zone (a turnout panel: only with a two-point table, see
                // `Simulation::set_contact_zone`) the wheel's rows there; the rise's rate
                // along the track, V·∂rise/∂s, joins its rate per Δy.
                let zl = match (TWO_POINT, &fc.zone, &fc.zone_at[i]) {
                    (true, Some(z), Some(at)) => zone_contact(z, at, wi, dy),
                    _ => None,
                };
                // The check rail is fixed to the track: the wheel's inward displacement
                // from it is the wheelset's, not relative to the running rail. The
                // vehicle's flange spring–damper where that exceeds the gap.
                if let Some((l, _, _)) = &zl {
                    let pen = -side * (qw[0] - lat.value) - l.check_gap();
                    if pen > T::ZERO {
                        let rate = -side * (vw[0] - v * lat.slope);
                        check[j] = (self.k_flange * pen + self.c_flange * rate).max(T::ZERO);
                    }
                }
                let mut zone_rate = T::ZERO;
                let (r, sg, cg, pos, rise, rise_slope, look) = match (&zl, self.tread_trig) {
                    (Some((_, p, rate)), _) => {
                        zone_rate = *rate;
                        (
                            p.radius,
                            p.sin,
                            p.cos,
                            p.position,
                            p.rise,
                            p.rise_slope,
                            None,
                        )
                    }
                    // Conical: the angle is constant (no per-call atan/sin/cos).
                    (None, Some((sg, cg))) => match &self.profile {
                        RunProfile::Conical(k) => {
                            let r = k.r0 + k.tan_gamma * dy;
                            (r, sg, cg, dy, r - self.r0, sg / cg, None)
                        }
                        RunProfile::Table(_) => {
                            let (p, l) = self.table_contact(dy);
                            (p.radius, p.sin, p.cos, p.position, p.rise, p.rise_slope, l)
                        }
                    },
                    (None, None) => {
                        let (p, l) = self.table_contact(dy);
                        (p.radius, p.sin, p.cos, p.position, p.rise, p.rise_slope, l)
                    }
                };
                // One contact point's kinematics from its geometry (radius, sin γ, cos γ,
                // position, rise and its rate with the wheel's motion) and its static
                // approach `d0` [m].
                #[allow(clippy::too_many_arguments)]
                let kin = |r: T, sg: T, cg: T, pos: T, rise: T, slope: T, rise_rate: T, d0: T| {
                    // Lateral arm of the contact point from the wheelset centre [m]: the
                    // tread forces act there (below), so the yaw-rate slip uses it too.
                    let lever = self.b0 - pos;
                    // Normal approach = vertical approach · cos γ (the vertical overlap,
                    // including the cone's rise tan γ·Δy, projected on the contact
                    // normal): then N along the normal is the gradient of the Hertz
                    // potential (2/5)·c_h·δ^{5/2}, i.e. the contact force is
                    // conservative.
                    let ddelta = cg
                        * ((vzr + v * vert.slope) - (vw[1] + side * self.b0 * vw[2]) + rise_rate);
                    let delta =
                        d0 + cg * ((zr + vert.value) - (qw[1] + side * self.b0 * qw[2]) + rise);
                    let (delta, root, c_n) = if self.massless[1] {
                        // Quasi-static rail: the total approach A (the rigid-rail approach
                        // and the pad's static deflection) for now; solved for all eight
                        // wheels below.
                        // (the preload's deflection on the plain support: the rail's
                        // unloaded place is the plain track's; its support factor is in
                        // the series compliance below.)
                        (delta + cg * self.n0_cg0 * self.inv_k_rv, T::ZERO, T::ZERO)
                    } else {
                        (delta, delta.max(T::ZERO).sqrt(), self.c_contact)
                    };
                    ContactKin {
                        side,
                        dy,
                        ddy,
                        ddelta_dy: cg * slope,
                        r,
                        sg,
                        cg,
                        pos,
                        delta,
                        ddelta,
                        root,
                        c_n,
                        xi_x: -(r - self.r0) * self.inv_r0
                            - side * lever * yaw_rate
                            - spin * r * inv_ve,
                        // Lateral creepage along the contact tangent (0, cos γ, σ·sin γ),
                        // in which T_y acts (below): cos γ × the lateral slip of the
                        // contact point. Its vertical part σ·sin γ·(ż_w − ż_rail + …) is
                        // left out: with it the f32 run of S1's 5° curve entry left the
                        // f64 one (an excursion of w4r_fy from 0.46 s, rms 0.35 of the
                        // range against 0.009), and T_y's vertical component then does
                        // work the creepage does not see (tests/tests/energy_balance.rs
                        // integrates it: P_tan).
                        xi_y: cg * ((vw[0] + r * vw[2] - vyr - v * lat.slope) * inv_ve - qw[4]),
                        // n·Ω/V_e with the normal n = (0, −σ sin γ, cos γ): the nominal
                        // spin at the rolling radius (Kalker's −σ sin γ/r) and the
                        // perturbation ω.
                        xi_sp: yaw_rate * cg - side * sg * (T::ONE / r + spin * inv_ve),
                    }
                };
                let rise_rate = match &zl {
                    Some(_) => rise_slope * ddy + v * zone_rate,
                    None => rise_slope * ddy,
                };
                ck[j] = kin(r, sg, cg, pos, rise, rise_slope, rise_rate, self.delta0);
                // A zone point's own elastic constants, if the zone has them.
                if ELASTIC
                    && let (Some(e), Some((l, _, _))) = (zel.as_mut(), &zl)
                    && let Some(c) = l.first_elastic(&self.elastic)
                {
                    e[0][j] = c;
                }
                // The second (flange-part) point of a two-point table: its static
                // approach is the vertical one δ₀/cos γ₀ on its own normal (its rise
                // holds its gap, so it is clear of the rail at the centred wheelset).
                // Its geometry (and the angle's sine and cosine) only where it is pressed
                // in: by its vertical interpenetration, whose sign is the approach's.
                // (A zone's and the table's second point are written out twice: merged
                // through one match they cost 600 instructions a step more, callgrind.)
                if TWO_POINT && let Some((z, _, _)) = &zl {
                    let (rise2, slope2, rate2) = z.second_rise();
                    let mut v2 = self.delta0_v + (zr + vert.value)
                        - (qw[1] + side * self.b0 * qw[2])
                        + rise2;
                    if self.massless[1] {
                        v2 += self.n0_cg0 * self.inv_k_rv;
                    }
                    ck2[j].delta = v2.min(T::ZERO);
                    if v2 > T::ZERO {
                        let (p, _) = z.second();
                        ck2[j] = kin(
                            p.radius,
                            p.sin,
                            p.cos,
                            p.position,
                            rise2,
                            slope2,
                            slope2 * ddy + v * rate2,
                            p.cos * self.delta0_v,
                        );
                        if ELASTIC
                            && let Some(e) = zel.as_mut()
                            && let Some(c) = z.second_elastic(&self.elastic)
                        {
                            e[1][j] = c;
                        }
                    }
                } else if TWO_POINT && let (RunProfile::Table(t), Some(l)) = (&self.profile, &look)
                {
                    let (rise2, slope2) = t.second_rise(l);
                    let mut v2 = self.delta0_v + (zr + vert.value)
                        - (qw[1] + side * self.b0 * qw[2])
                        + rise2;
                    if self.massless[1] {
                        v2 += self.n0_cg0 * self.inv_k_rv;
                    }
                    // Clear of the rail: no force; the gap kept for the lift flag.
                    ck2[j].delta = v2.min(T::ZERO);
                    if v2 > T::ZERO {
                        let p = t.second(l);
                        ck2[j] = kin(
                            p.radius,
                            p.sin,
                            p.cos,
                            p.position,
                            rise2,
                            slope2,
                            slope2 * ddy,
                            p.cos * self.delta0_v,
                        );
                    }
                }
            }
        }

        // A point's elastic constants: `p` 0 the tread, 1 the second point; `j` the wheel.
        // (A reborrow, not a move: moving the array is a 900-byte copy each evaluation.)
        let zel = &zel;
        let el = |p: usize, j: usize| -> &PointElastic<T> {
            if !ELASTIC {
                return &self.elastic;
            }
            match zel {
                Some(z) => &z[p & 1][j & 7],
                None => &self.elastic,
            }
        };
        if self.massless[1] {
            // Quasi-static rail: massless on its pad (k ∥ c) under the Hertz spring. The
            // rail deflects by z_r = (N₀·cos γ₀ − N·cos γ)/k (its preload carries the
            // static load), so δ = A − β·N with the rigid-rail approach A and
            // β = cos²γ/k: solved for √δ, the eight wheels together (series_roots).
            // Damping to first order in the rail's relaxation time c/(k + k_H) (≈ 70 µs,
            // below any step): the approach rate Ȧ splits into the contact's share
            // q = 1/(1 + β·k_H) and the rail's 1 − q, so the contact damper sees q·Ȧ and
            // the pad damper ż_r = ((1 − q)/cos γ)·Ȧ, and both dissipate as one damper
            // c_n = q²·(c_c + c·(cos γ·k_H/k)²) on Ȧ. The creep force's vertical component
            // (σ·T_y·sin γ) is not in the rail's load: it goes to ground as if the rail
            // were rigid for it.
            let mut approach = [T::ZERO; 8];
            let mut beta = [T::ZERO; 8];
            let mut start = [T::ZERO; 8];
            for j in 0..8 {
                approach[j] = ck[j].delta;
                beta[j] = ck[j].cg * ck[j].cg * sup.at(j).inv_k_v;
                start[j] = approach[j].max(T::ZERO).sqrt() * sup.at(j).qs_start;
            }
            // A zone point with its own c_h: β·c_h = β′·c_h,nominal with β′ = β·c_h/c_h,nominal
            // in the solve (the nominal points' β unchanged, bit for bit).
            let mut beta_n = beta;
            if let (true, Some(e)) = (ELASTIC, zel) {
                for j in 0..8 {
                    beta_n[j] = beta[j] * e[0][j].c_h / self.hertz.c_h;
                }
            }
            let u = self.hertz.series_roots(&approach, &beta_n, &start);
            for j in 0..8 {
                let c = &mut ck[j];
                let kh = T::from_f64(1.5) * el(0, j).c_h * u[j];
                let q = T::ONE / (T::ONE + beta[j] * kh);
                let rk = c.cg * kh * sup.at(j).inv_k_v;
                c.delta = u[j] * u[j];
                c.root = u[j];
                c.c_n = q * q * (self.c_contact + sup.at(j).c[1] * rk * rk);
            }
            if TWO_POINT {
                for j in 0..8 {
                    if ck2[j].delta > T::ZERO {
                        self.two_point_on_pad(
                            approach[j],
                            u[j],
                            &sup.at(j),
                            [el(0, j).c_h, el(1, j).c_h],
                            &mut ck[j],
                            &mut ck2[j],
                        );
                    } else {
                        ck2[j].delta = T::ZERO;
                    }
                }
            }
        }

        // Normal and tread creep forces of the eight wheels. No wheel depends on another
        // here, so their √ and ÷ latency chains overlap instead of queueing behind each
        // other's accumulation; the sums below keep their order (bit-identical).
        let mut f22t = [T::ZERO; 8];
        for j in 0..8 {
            (cfs[j], f22t[j]) = self.tread(&ck[j], el(0, j), mu_w[j], ve);
        }
        let mut f22t2 = [T::ZERO; 8];
        if TWO_POINT {
            for j in 0..8 {
                if ck2[j].delta > T::ZERO {
                    (cfs2[j], f22t2[j]) = self.tread(&ck2[j], el(1, j), mu_w[j], ve);
                }
            }
        }
        // Massless lateral rail: in equilibrium at every instant, R(v) = c·v + k·y_r −
        // F_r(v) = 0, where the rail's load F_r depends on its own velocity v through the
        // lateral creepage (ξy ∋ −cos γ·v/V) and the flange damper; R increases with v.
        // The wheels above were evaluated at v = 0; one Newton step with the creep law's
        // tangent, R′ = c + cos²γ·τ·f22/V + c_flange (creep.rs, `slope_y`), gives v, and
        // the contact is re-evaluated there: the wheel, the rail's position (ẏ_r = v) and
        // the dissipated power all see that velocity. Measured on S2's T43 against the
        // 100 kg rail, both at dt 0.1 ms (tests/tests/quasi_static.rs has the budget):
        // max Y/Q 0.435 against 0.441; a second (secant) step gave 0.439 for 25 % more
        // work per step; with v left out of the creepage (a first-order rail
        // c·ẏ + k·y = F(0)) 0.475. The rail's mass itself hardly matters there: 5 kg and
        // 100 kg give 0.442 and 0.441.
        let mut v_rail = [T::ZERO; 8];
        // Each massless lateral rail's relaxation rate and its anchor's rate
        // ([`StiffRates`]).
        let mut rail_rate = [T::ZERO; 8];
        let mut anchor = [T::ZERO; MAX_STIFF];
        if MASSLESS_LATERAL {
            // The rail's load F_r [N] and the flange damping engaged [N·s/m] of a contact.
            let load = |c: &ContactKin<T>, f: &ContactForces<T>, y0: T| -> (T, T) {
                let (f_fl, c_fl) = match self.flange_force(c.dy, c.ddy) {
                    Some((_, l)) => (l, self.c_flange),
                    None => (T::ZERO, T::ZERO),
                };
                let fy = -c.side * f.normal * c.sg + f.ty * c.cg - c.side * f_fl;
                (-fy + c.side * y0, c_fl)
            };
            // A second point's lateral force on the wheel [N].
            let lateral =
                |c: &ContactKin<T>, f: &ContactForces<T>| -c.side * f.normal * c.sg + f.ty * c.cg;
            // The three fields of a contact's kinematics that the rail's velocity moves:
            // their values at v = 0, and the contact at rail velocity v from them,
            // written in place (copying the whole struct for each pass cost 3.7 k
            // instructions a step, callgrind, quasi-static S1002).
            let rest = |c: &ContactKin<T>| [c.ddy, c.ddelta, c.xi_y];
            let at = |c: &mut ContactKin<T>, at_rest: &[T; 3], v: T| {
                c.ddy = at_rest[0] - c.side * v;
                c.ddelta = at_rest[1] - c.side * c.ddelta_dy * v;
                c.xi_y = at_rest[2] - c.cg * v * inv_ve;
            };
            // On a table (one point or two) the balance below is solved exactly in the
            // normal forces and with a secant step; on a cone by the Newton step alone.
            // A table's second point that never touches then changes nothing, bit for
            // bit (tests/tests/two_point_contact.rs).
            let exact = TWO_POINT || matches!(self.profile, RunProfile::Table(_));
            // Wheel by wheel in two phases, so that the eight chains of divisions and
            // square roots overlap (the same operations per wheel).
            for j in 0..8 {
                let (mut f0, c_fl) = load(&ck[j], &cfs[j], sup.at(j).y0);
                let cg = ck[j].cg;
                let mut slope = sup.at(j).c[0] + cg * cg * f22t[j] * inv_ve + c_fl;
                if exact {
                    // The second point's creep damping; its normal force below.
                    let cg2 = ck2[j].cg;
                    f0 -= lateral(&ck2[j], &cfs2[j]);
                    slope += cg2 * cg2 * f22t2[j] * inv_ve;
                    // The normal forces, exactly: the approach rate holds σ·sin γ·v, so
                    // a point's N = max(0, n − c_n·σ·sin γ·v), n its value at v = 0
                    // unclamped, and its lateral load on the rail σ·sin γ·N. The balance
                    // is then piecewise linear and increasing in v; it is solved on the
                    // set of points in contact at v, found in at most two passes from the
                    // set at v = 0. Linearised at v = 0 instead (a point's c_n·sin²γ
                    // counted only if it touched at v = 0, the tread's never), a flange
                    // part's steep contact on the massless rail lifted T43's leading
                    // wheel (ΔQ/Q 1.0) that a 1 kg rail keeps down (0.31).
                    let pts = [&ck[j], &ck2[j]];
                    let mut n = [T::ZERO; 2];
                    for (p, c) in pts.iter().enumerate() {
                        if c.delta > T::ZERO {
                            n[p] =
                                el(p, j).normal_force_with_root(c.delta, c.root) + c.c_n * c.ddelta;
                        }
                    }
                    // f0 holds both points' clamped normal loads at v = 0: take them out.
                    f0 -= ck[j].side * (ck[j].sg * cfs[j].normal + ck2[j].sg * cfs2[j].normal);
                    let base = f0 - sup.at(j).k[0] * x[rail(j & 7)];
                    let mut active = [n[0] > T::ZERO, n[1] > T::ZERO];
                    let mut v = T::ZERO;
                    let mut den_v = slope;
                    for _ in 0..3 {
                        let (mut num, mut den) = (base, slope);
                        for (p, c) in pts.iter().enumerate() {
                            if active[p] {
                                num += c.side * c.sg * n[p];
                                den += c.c_n * c.sg * c.ddelta_dy;
                            }
                        }
                        v = num / den;
                        den_v = den;
                        let now = [0, 1].map(|p| {
                            let c = pts[p];
                            c.delta > T::ZERO && n[p] - c.c_n * c.side * c.ddelta_dy * v > T::ZERO
                        });
                        if now == active {
                            break;
                        }
                        active = now;
                    }
                    v_rail[j] = v;
                    // A table's rail (one point or two) is integrated exponentially
                    // relative to its wheel (`StiffRates`, `crate::stiff`): its rate
                    // ∂v/∂y_r from the support and each pressed point's normal stiffness
                    // seen laterally, sin γ·∂δ/∂Δy·k_n (k_n the Hertz tangent
                    // 3/2·c_h·√δ, in series with a quasi-static pad), over the balance's
                    // ∂R/∂v; its anchor's rate is the wheel's lateral velocity less the
                    // irregularity's, σ·Δẏ at v = 0. (The creep forces' change with the
                    // contact geometry is left out of the rate: N carries it. A table has
                    // no flange spring: its points are all the contact there is.)
                    let mut stiff = sup.at(j).k[0];
                    for (p, c) in pts.iter().enumerate() {
                        if active[p] {
                            let kh = T::from_f64(1.5) * el(p, j).c_h * c.root;
                            let kn = if self.massless[1] {
                                kh / (T::ONE + c.cg * c.cg * sup.at(j).inv_k_v * kh)
                            } else {
                                kh
                            };
                            stiff += c.sg * c.ddelta_dy * kn;
                        }
                    }
                    rail_rate[j] = -stiff / den_v;
                    anchor[j] = ck[j].side * ck[j].ddy;
                } else {
                    v_rail[j] = (f0 - sup.at(j).k[0] * x[rail(j & 7)]) / slope;
                }
            }
            // The creep law is linearised at v = 0 above. A two-point wheel's steep
            // flange-part contact makes v large (the rail follows the flange), far
            // beyond the tangent's range: one secant step on the balance, re-evaluated,
            // corrects it. Measured on S2's T43 (S1002, quasi-static lateral rail, 100 kg
            // vertical, dt 0.05 ms): max Y/Q, ΔQ/Q 0.554, 0.380 with the one Newton
            // step, 0.540, 0.310 with the secant, and a 1 kg co-running rail at 2 µs
            // 0.540, 0.310. On a cone the Newton step alone is within 1.4 % (Y/Q 0.435
            // against 0.441) and the secant's 25 % more work is not spent (`exact`).
            if !exact {
                // The cone: the Newton step alone, the contact re-evaluated in place (no
                // copies: 1.7 k instructions a step less than through the loop below).
                for j in 0..8 {
                    let r = rest(&ck[j]);
                    at(&mut ck[j], &r, v_rail[j]);
                }
                for j in 0..8 {
                    (cfs[j], _) = self.tread(&ck[j], el(0, j), mu_w[j], ve);
                }
            } else {
                let rest_1 = ck.map(|c| rest(&c));
                let rest_2 = ck2.map(|c| rest(&c));
                // The balance's residual R = lead − F_r, lead = k·y_r (+ c·v), both points'
                // loads at the contacts given.
                let residual =
                    |lead: T,
                     c: &ContactKin<T>,
                     f: &ContactForces<T>,
                     c2: &ContactKin<T>,
                     f2: &ContactForces<T>,
                     y0: T| { lead - load(c, f, y0).0 + lateral(c2, f2) };
                let mut r_0 = [T::ZERO; 8];
                for j in 0..8 {
                    let lead = sup.at(j).k[0] * x[rail(j & 7)];
                    r_0[j] = residual(lead, &ck[j], &cfs[j], &ck2[j], &cfs2[j], sup.at(j).y0);
                }
                for pass in 0..2 {
                    for j in 0..8 {
                        at(&mut ck[j], &rest_1[j], v_rail[j]);
                        // A second point clear of the rail is not used (no forces).
                        if TWO_POINT && ck2[j].delta > T::ZERO {
                            at(&mut ck2[j], &rest_2[j], v_rail[j]);
                        }
                    }
                    for j in 0..8 {
                        (cfs[j], _) = self.tread(&ck[j], el(0, j), mu_w[j], ve);
                    }
                    if TWO_POINT {
                        for j in 0..8 {
                            if ck2[j].delta > T::ZERO {
                                (cfs2[j], _) = self.tread(&ck2[j], el(1, j), mu_w[j], ve);
                            }
                        }
                    }
                    if pass == 1 {
                        break;
                    }
                    // Secant through the residuals at 0 and at v:
                    // R(v) = c·v + k·y_r − F_r(v).
                    for j in 0..8 {
                        let lead = sup.at(j).c[0] * v_rail[j] + sup.at(j).k[0] * x[rail(j & 7)];
                        let r_v = residual(lead, &ck[j], &cfs[j], &ck2[j], &cfs2[j], sup.at(j).y0);
                        let dr = r_v - r_0[j];
                        if dr != T::ZERO {
                            v_rail[j] -= r_v * v_rail[j] / dr;
                        }
                    }
                }
            }
        }

        // Flange contacts, the contact forces on wheelsets and rails, and the wheelset
        // equations.
        let mut power = T::ZERO;
        let mut power_input = T::ZERO;
        // Each wheelset spin's own creep damping ∂ω̇/∂ω [1/s] (`spin_rate`, for the
        // integrator).
        let mut spin_rate = [T::ZERO; 4];
        for i in 0..4 {
            let o = wheelset(i);
            // Σ f11·r² [N·m²] over the points in contact.
            let mut spin_damping = T::ZERO;
            let vw = [x[o + 4], x[o + 5], x[o + 6], T::ZERO, x[o + 7]];
            let tp = &tps[i];
            let kappa = tp.geometry.curvature;
            let spin = x[o + 8];
            let yaw_rate = vw[4] * inv_ve + kappa;
            let mut sum_y = T::ZERO;
            for wi in 0..2 {
                let j = (2 * i + wi) & 7;
                let ro = rail(j);
                let c = &ck[j];
                let (side, nf) = (c.side, cfs[j].normal);
                let (tx, ty) = (cfs[j].tx, cfs[j].ty);
                let mut p = cfs[j].power;
                let mut fx = tx;
                let mut fy = -side * nf * c.sg + ty * c.cg;
                let mut fz = nf * c.cg + side * ty * c.sg;
                let mut flange = false;
                // The flange spring's normal force [N] (outputs only).
                let mut n_spring = T::ZERO;
                // What the prescribed motion feeds in (outputs only): the parts of the
                // approach rate and of the creepages that do not come from the state's
                // velocities — forward speed and nominal spin (r ≠ r₀, ψ), the curve's
                // rotation (κ) and the track's irregularities moving under the wheel.
                let (lat, vert) = if wi == 0 {
                    (tp.left_lateral, tp.left_vertical)
                } else {
                    (tp.right_lateral, tp.right_vertical)
                };
                let ddy_p = -side * v * lat.slope;
                let prescribed = |c: &ContactKin<T>, f: &ContactForces<T>| {
                    let ddelta_p = c.cg * v * vert.slope + c.sg * ddy_p;
                    let xi_x = -(c.r - self.r0) * self.inv_r0 - side * (self.b0 - c.pos) * kappa;
                    let xi_y = -c.cg * (v * lat.slope * inv_ve + x[o + 3]);
                    let xi_sp = kappa * c.cg - side * c.sg / c.r;
                    f.normal * ddelta_p - ve * (f.tx * xi_x + f.ty * xi_y + f.mz * xi_sp)
                };
                let mut p_in = if out.is_some() {
                    prescribed(c, &cfs[j])
                } else {
                    T::ZERO
                };
                if let Some(fc) =
                    self.flange_contact(c.dy, c.ddy, side, yaw_rate, spin, inv_ve, ve, mu_w[j])
                {
                    flange = true;
                    n_spring = fc.normal;
                    if out.is_some() {
                        let xi_x = -(fc.radius - self.r0) * self.inv_r0 - side * self.b0 * kappa;
                        p_in += fc.lateral * ddy_p - ve * fc.fx * xi_x;
                    }
                    fy -= side * fc.lateral;
                    fz += fc.normal * fc.cos;
                    lw[i].add(
                        &[T::ZERO, side * self.b0, -fc.radius],
                        &[fc.fx, T::ZERO, T::ZERO],
                    );
                    dx[o + 8] -= fc.radius * fc.fx * self.inv_i_w[1];
                    spin_damping += fc.f11 * fc.radius * fc.radius;
                    p -= ve * fc.fx * fc.xi_x;
                    fx += fc.fx;
                }
                // Tread forces on the wheelset at the contact point: it stays on the rail
                // head, so it lies at σ·(b₀ − Δy_c) from the wheelset centre (Δy_c the
                // contact position on the wheel, = Δy for the cone), r below the axle. The
                // flange's longitudinal force was added above.
                // The spin moment about the contact normal (0, −σ sin γ, cos γ): its
                // vertical component yaws the wheelset, its axle component brakes or
                // drives the spin (the creepage's ψ̇·cos γ and −σ·sin γ·ω terms). Added
                // to the wheel's own moment before accumulating, so that a symmetric
                // state's left and right moments still cancel bit for bit.
                lw[i].add_with_yaw(
                    &[T::ZERO, side * (self.b0 - c.pos), -c.r],
                    &[tx, fy, fz],
                    c.cg * cfs[j].mz,
                );
                dx[o + 8] -= (c.r * tx + side * c.sg * cfs[j].mz) * self.inv_i_w[1];
                spin_damping += self.f11(c, el(0, j), nf) * c.r * c.r;
                // A two-point table's second (flange-part) point: its forces at its own
                // point, like the tread's; Q and Y below are the wheel's totals.
                if TWO_POINT && cfs2[j].normal > T::ZERO {
                    let (c2, f2) = (&ck2[j], &cfs2[j]);
                    flange = true;
                    let fy2 = -side * f2.normal * c2.sg + f2.ty * c2.cg;
                    let fz2 = f2.normal * c2.cg + side * f2.ty * c2.sg;
                    lw[i].add_with_yaw(
                        &[T::ZERO, side * (self.b0 - c2.pos), -c2.r],
                        &[f2.tx, fy2, fz2],
                        c2.cg * f2.mz,
                    );
                    dx[o + 8] -= (c2.r * f2.tx + side * c2.sg * f2.mz) * self.inv_i_w[1];
                    spin_damping += self.f11(c2, el(1, j), f2.normal) * c2.r * c2.r;
                    if out.is_some() {
                        p_in += prescribed(c2, f2);
                    }
                    p += f2.power;
                    fx += f2.tx;
                    fy += fy2;
                    fz += fz2;
                }
                // The check rail's force on the wheelset (at the rail's level), its
                // reaction to the track's bearers, not the running rail; in ΣY.
                if TWO_POINT && check[j] > T::ZERO {
                    let f_check = side * check[j];
                    lw[i].add_y(&[T::ZERO, side * self.b0, -c.r], f_check);
                    sum_y += f_check;
                    if out.is_some() {
                        p_in -= check[j] * ddy_p;
                    }
                }
                power += p;
                power_input += p_in;
                sum_y += fy;
                // Rail: the opposite of the force on the wheel, minus its static part (the
                // preloads Q₀ vertically and the spread force laterally).
                let (yr, zr) = (x[ro], x[ro + 1]);
                let vyr = if self.massless[0] { T::ZERO } else { x[ro + 2] };
                let vzr = if self.massless[1] { T::ZERO } else { x[ro + 3] };
                let (fry, frz) = (-fy + side * sup.at(j).y0, -fz + sup.at(j).q0);
                if self.massless[0] {
                    // Its velocity from the balance above (the one the contact saw).
                    dx[ro] = v_rail[j];
                } else {
                    dx[ro] = vyr;
                    dx[ro + 2] =
                        (fry - sup.at(j).k[0] * yr - sup.at(j).c[0] * vyr) * self.inv_m_r[0];
                }
                // A quasi-static vertical rail has no state: its deflection is in the
                // contact solve.
                if !self.massless[1] {
                    dx[ro + 1] = vzr;
                    dx[ro + 3] =
                        (frz - sup.at(j).k[1] * zr - sup.at(j).c[1] * vzr) * self.inv_m_r[1];
                }
                if let Some(e) = out.as_deref_mut() {
                    // The points carrying load: the tread's, and the second point's or
                    // the flange spring's, each on its rail body.
                    let n2 = if TWO_POINT { cfs2[j].normal } else { n_spring };
                    let (on1, on2) = (nf > T::ZERO, n2 > T::ZERO);
                    let labels = match (TWO_POINT, &fc.zone, &fc.zone_at[i]) {
                        (true, Some(z), Some(at)) => z.bodies(at, wi, c.dy),
                        _ => [BODY_RUNNING; 2],
                    };
                    let on = |pressed: bool, body: u8| if pressed { body } else { 0 };
                    e.wheels[j] = WheelOut {
                        contacts: u8::from(on1) + u8::from(on2) + u8::from(check[j] > T::ZERO),
                        check_y: check[j],
                        bodies: [on(on1, labels[0]), on(on2, labels[1])],
                        cp_wheel: c.pos,
                        cp_rail: c.dy - c.pos,
                        q: fz,
                        y: -side * fy,
                        fx,
                        fy: ty,
                        dy: c.dy,
                        // The deeper of a two-point wheel's points: it lifts only when
                        // both are clear.
                        penetration: if TWO_POINT {
                            c.delta.max(ck2[j].delta)
                        } else {
                            c.delta
                        },
                        power: p,
                        mz: cfs[j].mz,
                        flange,
                    };
                }
            }
            if let Some(e) = out.as_deref_mut() {
                e.axle_sum_y[i] = sum_y;
            }

            // Wheelset equations in its own frame.
            let gp = &tp.geometry;
            let (sp, cpz) = (gp.cant_sin, gp.cant_cos);
            let a_u = v * v * kappa * cpz - g * sp;
            let a_z = g * cpz + v * v * kappa * sp;
            let l = &lw[i];
            let omega = v * self.inv_r0 + spin;
            dx[o] = vw[0];
            dx[o + 1] = vw[1];
            dx[o + 2] = vw[2];
            dx[o + 3] = vw[4];
            dx[o + 4] = l.f[1] * self.inv_m[2] - a_u;
            dx[o + 5] = l.f[2] * self.inv_m[2] - a_z;
            dx[o + 6] = (l.m[0] + self.i_w[1] * omega * (vw[4] + v * kappa)) * self.inv_i_w[0];
            dx[o + 7] = (l.m[2] - self.i_w[1] * omega * vw[2]) * self.inv_i_w[2]
                - v * v * gp.curvature_rate;
            dx[o + 8] += inp.torque[i] * self.inv_i_w[1] - inp.accel * self.inv_r0;
            // The spin enters each point's ξx as −ω·r/V: ∂(−r·T_x/I_y)/∂ω = −f11·r²/(V·I_y)
            // with Kalker's unsaturated f11 (a saturated law's tangent is below it: the
            // integrator is stable with the rate over-estimated, `stiff`).
            spin_rate[i] = -spin_damping * inv_ve * self.inv_i_w[1];
        }

        // Bogie and carbody equations.
        let mut rigid = |o: usize,
                         m: T,
                         mz: T,
                         inertia: &[T; 3], // reciprocals
                         l: &Load<T>,
                         gp: &GeometryPoint<T>,
                         w: &[T; 5]| {
            let (sp, cpz) = (gp.cant_sin, gp.cant_cos);
            let a_u = v * v * gp.curvature * cpz - g * sp;
            let a_z = g * cpz + v * v * gp.curvature * sp;
            dx[o..o + 5].copy_from_slice(w);
            dx[o + 5] = l.f[1] * m - a_u;
            dx[o + 6] = l.f[2] * mz - a_z;
            dx[o + 7] = l.m[0] * inertia[0];
            dx[o + 8] = l.m[1] * inertia[1];
            dx[o + 9] = l.m[2] * inertia[2] - v * v * gp.curvature_rate;
        };
        // External loads (e.g. actuators).
        let [lb0, lb1] = &mut lb;
        for (l, e) in [&mut lc, lb0, lb1].into_iter().zip(&inp.body_loads) {
            l.f[1] += e[0];
            l.f[2] += e[1];
            l.m[0] += e[2];
            l.m[1] += e[3];
            l.m[2] += e[4];
        }
        // The bodies' weights are carried by the preloads, which sum to m·g on each body.
        for k in 0..2 {
            rigid(
                bogie(k),
                self.inv_m[1],
                self.inv_m[1],
                &self.inv_i_b,
                &lb[k],
                &g_b[k],
                &qb[k].1,
            );
        }
        rigid(
            CARBODY,
            self.inv_m[0],
            self.inv_m_cz,
            &self.inv_i_c,
            &lc,
            g_c,
            &vc,
        );
        dx[ENERGY] = power;
        if let Some(e) = out {
            e.power = power;
            e.power_input = power_input;
        }
        StiffRates {
            spin: spin_rate,
            rail: rail_rate,
            anchor,
        }
    }
}

/// The time-only part of the vehicle's right-hand side: the track seen by each body
/// ([`Model::forcing`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Forcing<'z, T: Real> {
    /// Geometry at the carbody centre.
    pub g_c: GeometryPoint<T>,
    /// Geometry at the bogie centres.
    pub g_b: [GeometryPoint<T>; 2],
    /// Geometry midway between carbody and each bogie centre.
    pub g_sec_mid: [GeometryPoint<T>; 2],
    /// Geometry midway between each wheelset and its bogie centre.
    pub g_prim_mid: [GeometryPoint<T>; 4],
    /// Geometry and irregularities at each wheelset.
    pub tps: [crate::track::TrackPoint<T>; 4],
    /// The track's contact zone (turnout panel), if it has one, and each wheelset's
    /// place in it, if it is in it.
    pub zone: Option<ZoneRows<'z, T>>,
    pub zone_at: [Option<Bracket<T>>; 4],
    /// The track's rail support profile, if it has one, and each wheelset's place in it.
    pub support: Option<crate::track::support::SupportRows<'z, T>>,
    pub support_at: [crate::track::support::SupportAt<T>; 4],
}

/// The model on a given track over one step, as an ODE [`System`].
pub struct Stepping<'a, 'z, T: Real, const W: usize> {
    pub model: &'a Model<T>,
    pub track: &'a Track<'z, T, W>,
    /// Carbody position at the step start.
    pub s0: Distance,
    pub inputs: Inputs<T>,
}

impl<'z, T: Real, const W: usize> System<T, N> for Stepping<'_, 'z, T, W> {
    type Error = TrackError;
    type Forcing = Forcing<'z, T>;
    fn forcing(&self, _t: T, tau: T, f: &mut Forcing<'z, T>) -> Result<(), TrackError> {
        // The stage point from τ (not from t − t0, which rounds): τ = h is exactly the
        // next step's start, s0 + V·dt.
        let s = self
            .s0
            .saturating_add(Distance::from_metres(self.inputs.speed * tau));
        self.model.forcing_into(self.track, s, f)
    }
    fn derivative(
        &self,
        f: &Forcing<'z, T>,
        x: &[T; N],
        dx: &mut [T; N],
    ) -> Result<(), TrackError> {
        // The step path: one out-of-line copy for both integrator calls.
        self.model.evaluate_step(f, &self.inputs, x, dx);
        Ok(())
    }
    /// The wheelsets' spin perturbations are stiff (their own creep damping
    /// Σ f11·r²/(V·I_y), ≈ 1 300 1/s for the Manchester vehicle at 100 km/h on one point
    /// a wheel, twice that on two), and so is a table's massless lateral rail under a
    /// pressed flange (≈ 900 1/s on S1002/60E1): named with their rates at the step's
    /// start, the rails relative to their wheels (anchors), they are integrated
    /// exponentially ([`crate::stiff`]) and set no step limit.
    fn derivative_diagonal(
        &self,
        f: &Forcing<'z, T>,
        x: &[T; N],
        dx: &mut [T; N],
        d: &mut Diagonal<T, N>,
    ) -> Result<(), TrackError> {
        push_stiff(d, &self.model.evaluate_step(f, &self.inputs, x, dx));
        Ok(())
    }
    fn derivative_anchored(
        &self,
        f: &Forcing<'z, T>,
        x: &[T; N],
        dx: &mut [T; N],
        w: &mut Anchors<T>,
    ) -> Result<(), TrackError> {
        *w = self.model.evaluate_step(f, &self.inputs, x, dx).anchor;
        Ok(())
    }
}

/// What an evaluation returns for the integrator's stiff states
/// ([`Stepping::derivative_diagonal`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct StiffRates<T: Real> {
    /// Each wheelset spin's own creep damping ∂ω̇/∂ω [1/s].
    pub spin: [T; 4],
    /// Each massless lateral rail's relaxation rate ∂ẏ_r/∂y_r [1/s] (0 where it is not
    /// integrated exponentially: co-running rails and cones).
    pub rail: [T; 8],
    /// The rate of each rail's anchor, the wheel's lateral velocity less the rail
    /// irregularity's, ẏ_w − V·η′_lat [m/s], by slot (rail j in slot j).
    pub anchor: Anchors<T>,
}

/// Length of [`StiffRates::to_array`].
pub(crate) const RATES: usize = 12 + MAX_STIFF;

impl<T: Real> StiffRates<T> {
    /// Flat, for the integrator's kept first stage ([`crate::solver::Rk4::first_stage_mut`]).
    pub(crate) fn to_array(self) -> [T; RATES] {
        let mut a = [T::ZERO; RATES];
        let all = self.spin.iter().chain(&self.rail).chain(&self.anchor);
        for (a, v) in a.iter_mut().zip(all) {
            *a = *v;
        }
        a
    }

    /// From [`StiffRates::to_array`].
    pub(crate) fn from_array(a: &[T; RATES]) -> Self {
        let mut r = Self::default();
        let all = r.spin.iter_mut().chain(&mut r.rail).chain(&mut r.anchor);
        for (v, a) in all.zip(a) {
            *v = *a;
        }
        r
    }
}

/// Names each wheelset's spin stiff in `d` with its own creep damping, and each massless
/// rail with its rate and anchor (rail j in anchor slot j), from `rates`
/// ([`Stepping::derivative_diagonal`]; a rate ≥ 0, a wheelset without contact or a rail
/// left to RK4, is not named).
pub(crate) fn push_stiff<T: Real>(d: &mut Diagonal<T, N>, rates: &StiffRates<T>) {
    for i in 0..4 {
        d.push(wheelset(i) + 8, rates.spin[i]);
    }
    for j in 0..8 {
        d.push_anchored(rail(j), rates.rail[j], j, rates.anchor[j]);
    }
}
