//! One wheel's contact evaluation: its tread kinematics and forces (Hertz normal force,
//! saturated creep forces, spin moment), the tabulated and contact-zone first points, two
//! points of one wheel on one quasi-static rail, and the flange contact.

use super::model::{Model, WheelSupport};
use crate::contact::creep::{self, CreepInputs};
use crate::contact::elastic::PointElastic;
use crate::contact::tabulated::{Lookup, PointAt, RunProfile};
use crate::contact::zone::{Bracket, ZoneRows};
use crate::scalar::Real;

impl<T: Real> Model<T> {
    /// The flange's contact point and its lateral spring–damper force [N] (> 0) at the
    /// wheel's displacement `dy` [m] towards the flange and rate `ddy` [m/s]; `None`
    /// without flange contact or when the damper lifts it off.
    #[inline]
    pub(super) fn flange_force(
        &self,
        dy: T,
        ddy: T,
    ) -> Option<(crate::contact::profile::ContactPoint<T>, T)> {
        let (fp, fpen) = self.profile.flange(dy)?;
        let lateral = (self.k_flange * fpen + self.c_flange * ddy).max(T::ZERO);
        if lateral <= T::ZERO {
            return None;
        }
        Some((fp, lateral))
    }

    /// Flange contact of one wheel (`side` +1 left, −1 right) at its lateral displacement
    /// `dy` [m] towards the flange and rate `ddy` [m/s]: the lateral spring–damper force
    /// on the rail, the normal force it implies, and the longitudinal creep force with its
    /// creepage (yaw rate term `yaw_rate` [1/m], wheelset spin perturbation `spin`
    /// [rad/s], 1/V and V [s/m, m/s], friction `mu`). `None` without contact. Shared by
    /// the full and the reduced model.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn flange_contact(
        &self,
        dy: T,
        ddy: T,
        side: T,
        yaw_rate: T,
        spin: T,
        inv_ve: T,
        ve: T,
        mu: T,
    ) -> Option<FlangeContact<T>> {
        let (fp, lateral) = self.flange_force(dy, ddy)?;
        let (sf, cos) = self
            .flange_trig
            .unwrap_or_else(|| (fp.angle.sin(), fp.angle.cos()));
        let normal = lateral / sf;
        let xi_x = -(fp.radius - self.r0) * self.inv_r0
            - side * self.b0 * yaw_rate
            - spin * fp.radius * inv_ve;
        let (a, b) = self.hertz.semi_axes(normal);
        let ff = creep::creep_forces(
            self.law,
            CreepInputs {
                xi_x,
                xi_y: T::ZERO,
                xi_sp: T::ZERO,
                normal_force: normal,
                mu,
                a,
                b,
                g_modulus: self.shear,
                c11: self.elastic.c11,
                c22: self.elastic.c22,
                c23: self.elastic.c23,
                speed: ve,
            },
        );
        Some(FlangeContact {
            lateral,
            normal,
            cos,
            radius: fp.radius,
            fx: ff.fx,
            xi_x,
            f11: self.shear * a * b * self.elastic.c11,
        })
    }

    /// A tabulated first contact point at `dy` (and the lookup, for the second point).
    /// Out of line: the conical step path stays as small as it was.
    #[inline(never)]
    pub(super) fn table_contact(&self, dy: T) -> (PointAt<T>, Option<Lookup<'_, T>>) {
        match &self.profile {
            RunProfile::Table(t) => match t.lookup(dy) {
                Some(l) => (t.first(&l, self.r0), Some(l)),
                None => (PointAt::default(), None),
            },
            RunProfile::Conical(_) => (self.profile.first(dy, self.r0), None),
        }
    }

    /// Two points of one wheel pressed into one quasi-static (massless) rail: both see
    /// the rail's one deflection z = (cos γ₁·N₁ + cos γ₂·N₂)/k [m], so
    /// δ_k = A_k − cos γ_k·z with the rigid-rail approaches A_k; solved for z by Newton
    /// from the first point's own solution (`u1` = its √δ), where F(z) = z − Σ cos γ_k
    /// N_k(z)/k ≤ 0: F is concave and increasing, so the iterates rise monotonically to
    /// the root (at most 8 steps, usually 3: quadratic convergence from a start within
    /// the second point's share of the load). Both points then get the single point's
    /// first-order damping (see the caller) with their own contact stiffness.
    #[inline(never)]
    pub(super) fn two_point_on_pad(
        &self,
        a1: T,
        u1: T,
        sup: &WheelSupport<T>,
        c_h: [T; 2],
        c1: &mut ContactKin<T>,
        c2: &mut ContactKin<T>,
    ) {
        let inv_k = sup.inv_k_v;
        let a2 = c2.delta;
        let (g1, g2) = (c1.cg, c2.cg);
        // Each point's own c_h (a contact zone's points may differ).
        let [ch1, ch2] = c_h;
        let mut z = g1 * ch1 * u1 * u1 * u1 * inv_k;
        for _ in 0..8 {
            let d1 = (a1 - g1 * z).max(T::ZERO);
            let d2 = (a2 - g2 * z).max(T::ZERO);
            let (s1, s2) = (d1.sqrt(), d2.sqrt());
            let f = z - (g1 * ch1 * d1 * s1 + g2 * ch2 * d2 * s2) * inv_k;
            let df = T::ONE + T::from_f64(1.5) * (ch1 * g1 * g1 * s1 + ch2 * g2 * g2 * s2) * inv_k;
            let dz = f / df;
            z -= dz;
            // Converged to rounding (usually after 3 steps): the rest would not move it.
            if dz.abs() <= T::EPSILON * z.abs() {
                break;
            }
        }
        for (c, a, ch) in [(c1, a1, ch1), (c2, a2, ch2)] {
            let d = (a - c.cg * z).max(T::ZERO);
            let u = d.sqrt();
            let kh = T::from_f64(1.5) * ch * u;
            let beta = c.cg * c.cg * inv_k;
            let q = T::ONE / (T::ONE + beta * kh);
            let rk = c.cg * kh * inv_k;
            c.delta = d;
            c.root = u;
            c.c_n = q * q * (self.c_contact + sup.c[1] * rk * rk);
        }
    }

    /// One wheel's tread contact from its kinematics and its point's elastic constants
    /// `el`: the normal force, the creep forces
    /// and their power at friction `mu` and regularised speed `ve` [m/s], and the tangent
    /// lateral creep coefficient −∂T_y/∂ξy = τ·G·a·b·C22 [N]. Inlined: it runs eight
    /// times per evaluation (24 with massless lateral rails).
    #[inline(always)]
    pub(super) fn tread(
        &self,
        c: &ContactKin<T>,
        el: &PointElastic<T>,
        mu: T,
        ve: T,
    ) -> (ContactForces<T>, T) {
        // One √δ for both the Hertz force and the ellipse (N_e^{1/3} = c_h^{1/3}·√δ).
        let sd = c.root;
        let nf = if c.delta > T::ZERO {
            let n = el.normal_force_with_root(c.delta, sd) + c.c_n * c.ddelta;
            n.max(T::ZERO)
        } else {
            T::ZERO
        };
        let ci = CreepInputs {
            xi_x: c.xi_x,
            xi_y: c.xi_y,
            xi_sp: c.xi_sp,
            normal_force: nf,
            mu,
            a: el.a_pen * sd,
            b: el.b_pen * sd,
            g_modulus: self.shear,
            c11: el.c11,
            c22: el.c22,
            c23: el.c23,
            speed: ve,
        };
        let sab = el.sab_pen * sd;
        // G, C11, C22, C23 were validated in new_checked; a, b > 0 whenever N > 0.
        let cf = creep::creep_forces_validated(self.law, &ci, sab);
        let forces = ContactForces {
            normal: nf,
            tx: cf.fx,
            ty: cf.fy,
            mz: cf.mz,
            power: cf.power,
        };
        // The tangent lateral creep coefficient −∂T_y/∂ξy = τ·G·a·b·C22 [N].
        (forces, cf.slope_y * self.shear * sab * sab * el.c22)
    }

    /// Kalker's longitudinal creep coefficient G·a·b·C11 [N] of a point with the normal
    /// force `normal` [N] from [`Self::tread`] (0 without contact): only the final
    /// evaluation's, for the spin's creep damping (`tread` runs up to three times a
    /// wheel per evaluation).
    #[inline(always)]
    pub(super) fn f11(&self, c: &ContactKin<T>, el: &PointElastic<T>, normal: T) -> T {
        let sab = el.sab_pen * c.root;
        if normal > T::ZERO {
            self.shear * sab * sab * el.c11
        } else {
            T::ZERO
        }
    }
}

/// One wheel's tread contact kinematics, between the two passes of
/// [`Model::evaluate_forced`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ContactKin<T: Real> {
    /// +1 left, −1 right.
    pub(super) side: T,
    /// Wheel-to-rail lateral displacement towards the flange [m] and its rate [m/s].
    pub(super) dy: T,
    pub(super) ddy: T,
    /// ∂(normal approach rate)/∂(ddy) [1]: cos γ × the rise's slope per Δy (a cone's
    /// sin γ). A massless lateral rail's velocity enters the approach rate through it.
    pub(super) ddelta_dy: T,
    /// Rolling radius [m], sine and cosine of the contact angle, contact position [m].
    pub(super) r: T,
    pub(super) sg: T,
    pub(super) cg: T,
    pub(super) pos: T,
    /// Normal approach [m] and its rate [m/s] (a quasi-static rail: the penetration and
    /// the rigid-rail approach rate).
    pub(super) delta: T,
    pub(super) ddelta: T,
    /// √δ [m^½] (0 without contact) and the normal damping on `ddelta` [N·s/m].
    pub(super) root: T,
    pub(super) c_n: T,
    /// Longitudinal, lateral [1] and spin [1/m] creepages.
    pub(super) xi_x: T,
    pub(super) xi_y: T,
    pub(super) xi_sp: T,
}

/// One wheel's tread forces: normal N [N], creep forces on the wheel [N], spin moment
/// [N·m], dissipated power [W].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ContactForces<T: Real> {
    pub(super) normal: T,
    pub(super) tx: T,
    pub(super) ty: T,
    /// Spin moment about the contact normal [N·m].
    pub(super) mz: T,
    pub(super) power: T,
}

/// A flange contact ([`Model::flange_contact`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FlangeContact<T: Real> {
    /// Lateral force between flange and rail [N] (≥ 0, pushing the wheel off the rail).
    pub(crate) lateral: T,
    /// Normal force [N] and cosine of the flange angle.
    pub(crate) normal: T,
    pub(crate) cos: T,
    /// Rolling radius at the flange contact [m].
    pub(crate) radius: T,
    /// Longitudinal creep force on the wheel [N] and its creepage [1].
    pub(crate) fx: T,
    pub(crate) xi_x: T,
    /// Kalker's longitudinal creep coefficient G·a·b·C11 [N].
    pub(crate) f11: T,
}

/// A wheel's rows in a contact zone and its first point (with its rise's rate along s),
/// out of line: the plain step path stays as it was (callgrind).
#[inline(never)]
pub(super) fn zone_contact<'a, T: Real>(
    z: &ZoneRows<'a, T>,
    at: &Bracket<T>,
    side: usize,
    dy: T,
) -> Option<(crate::contact::zone::ZoneLookup<'a, T>, PointAt<T>, T)> {
    let l = z.lookup(at, side, dy)?;
    let (p, rate) = l.first();
    Some((l, p, rate))
}
