//! The full model's largest admissible RK4 step: the fastest rates of its stiffest
//! elements (contact, rail supports, flange, primary springs) and of the first-order
//! creep "dampers" f/V.

use super::model::Model;
use crate::contact::tabulated::RunProfile;
use crate::scalar::Real;

impl<T: Real> Model<T> {
    /// Largest admissible RK4 step [s] at speed `v` [m/s]: 2.785 over the fastest rate of
    /// the stiffest elements (contact on the rail mass, rail supports, flange, primary
    /// springs, and the first-order creep "dampers" f/V).
    pub fn stability_limit(&self, v: T) -> T {
        /// Wheel load [× Q₀] up to which the creep rates are covered.
        const DYNAMIC_LOAD: f64 = 1.0;
        let (a, b) = self.hertz.semi_axes(self.q0);
        let kh = T::from_f64(1.5) * self.hertz.normal_force(self.delta0) / self.delta0;
        let mut w2 = T::ZERO;
        if self.massless[1] {
            // Quasi-static rail: the wheelset bounces and rolls on two series springs
            // k_s = k_H/(1 + β₀·k_H) (β₀ = cos²γ₀/k).
            let ks = kh / (T::ONE + self.beta0 * kh);
            w2 = w2.max(T::TWO * ks / self.m_w);
            w2 = w2.max(T::TWO * ks * self.b0 * self.b0 / self.i_w[0]);
        } else {
            let inv_mr = if self.m_r[1] > T::ZERO {
                T::ONE / self.m_r[1]
            } else {
                T::ZERO
            };
            w2 = w2.max((kh + self.k_r[1]) * inv_mr + kh / self.m_w);
        }
        // The vertical rail mass's own damping rate (its support and the contact damper):
        // 1 966 1/s on the presets' track, far below their other rates; a support
        // profile's stiff, heavily damped stretch (a factor 100: 98 600 1/s) makes it the
        // fastest (it let a 0.25 ms step diverge before it was counted).
        let mut lam_rail = T::ZERO;
        if !self.massless[1] && self.m_r[1] > T::ZERO {
            lam_rail = (self.c_r[1] + self.c_contact) / self.m_r[1];
        }
        // The flange's lateral stiffness on the rail: the cone's spring, or a two-point
        // table's Hertz contact at its steepest angle, k_H·sin²γ (S1002/60E1: 68°, 0.86
        // of k_H, twenty times the cone's 40 MN/m spring).
        let k_flange = self.k_flange.max(kh * self.flange_sin2);
        if self.m_r[0] > T::ZERO {
            w2 = w2.max((k_flange + self.k_r[0]) / self.m_r[0]);
        }
        w2 = w2.max(T::TWO * self.kp[1] / self.m_w);
        w2 = w2.max(T::TWO * self.kp[0] * self.dp * self.dp / self.i_w[2]);
        w2 = w2.max(T::from_f64(4.0) * self.kp[2] / self.m_b);
        w2 = w2.max(T::from_f64(4.0) * self.k_shear * self.inv_m[2]);
        w2 = w2.max(
            T::from_f64(4.0)
                * (self.k_bend + self.k_shear * self.x_wb[0] * self.x_wb[0])
                * self.inv_i_w[2],
        );
        w2 = w2.max(T::from_f64(4.0) * self.k_yd * self.d_yd * self.d_yd * self.inv_i_b[2]);
        w2 = w2.max((self.bl[2] + T::TWO * self.ks[1]) * self.bl[0]);
        let ve = (v * v + self.v_eps2).sqrt();
        let gab = self.shear * a * b;
        // A two-point table puts a second creep contact on each wheel where the flange
        // part touches: up to twice the creep damping on the wheelset and on the rail.
        // Counted once, S3's curve B (UIC-Z on S1002, R 400 m, 80 km/h, ERRI high) was
        // admitted up to 0.48 ms; its runs are right at 0.3 ms (Q 79…96 kN, ΔQ/Q ≤ 0.24
        // at 0.3, 0.2, 0.1 and 0.05 ms alike) and lift wheels from 0.33 ms (ΔQ/Q 1.0, Q
        // 270 kN at 0.4 ms). Counted twice: 0.265 ms there.
        let points = if self.two_point { T::TWO } else { T::ONE };
        let f11 = points * gab * self.elastic.c11;
        let f22 = points * gab * self.elastic.c22;
        let mut lam = T::TWO * f22 / (ve * self.m_w);
        // The spin perturbation against both wheels' longitudinal creep,
        // 2·f11·r₀²/(V·I_y) (`railsim modes`: 1 276 1/s at 100 km/h for the Manchester
        // vehicle, twice that on two points), is integrated exponentially
        // (`Stepping::derivative_diagonal`): it sets no limit. The wheelset's yaw on the
        // same creep does.
        lam = lam.max(T::TWO * f11 * self.b0 * self.b0 / (ve * self.i_w[2]));
        // A massive rail's lateral velocity is in ξy: the same creep damping f22/V acts
        // on the rail mass (100 kg against a 1.8 t wheelset: usually the fastest rate at
        // low speed). At the dynamic load DYNAMIC_LOAD·Q₀ (f22 ∝ (ab) ∝ N^{2/3}): a wheel
        // loaded to 1.9·Q₀ (a broken corner spring, fault injection) at 10 m/s went
        // unstable at a dt the static-load limit accepted.
        //
        // The creep damper d = f22/V acts between rail and wheel, and the rail has its
        // own damper c_r to the ground: the wheelset's two rails moving together against
        // it are a two-body system with damping rates whose larger root is
        // T/2 + √(T²/4 − D), T = (c_r + d)/m_r + 2d/m_w, D = (c_r/m_r)·(2d/m_w) (the
        // wheelset's own suspension only slows it; the rails moving against each other
        // give (c_r + d)/m_r, less). Taking d/m_r alone missed the rest: the US transit
        // car at 50 ft/s has a rail eigenvalue of −6 071 1/s (`railsim modes`; the root
        // here 6 320, h ≤ 0.441 ms), and at the 0.495 ms that d/m_r alone admitted, RK4
        // left the symmetric steady state for a spurious one with Y/Q ±0.07 on every
        // wheel (the S1 fixtures at 0.5 ms in a 1000 km curve).
        if self.m_r[0] > T::ZERO && !self.massless[0] {
            let overload = T::from_f64(libm::cbrt(DYNAMIC_LOAD * DYNAMIC_LOAD));
            let d = overload * f22 / ve;
            lam = lam.max(rails_on_creep_rate(
                self.c_r[0] / self.m_r[0],
                d / self.m_r[0],
                T::TWO * d / self.m_w,
            ));
        }
        // A massless lateral rail's position relaxes at most at (k_support + k_flange)/c
        // on a cone (the creep and flange damping in its balance only slow it). On a
        // table it is integrated exponentially relative to its wheel
        // (`Stepping::derivative_diagonal`): it sets no limit (S1002's flange point
        // held the step to 2.38 ms at 30 m/s).
        if self.massless[0] && matches!(self.profile, RunProfile::Conical(_)) {
            lam = lam.max((self.k_r[0] + k_flange) * self.inv_c_r[0]);
        }
        let w = w2.sqrt().max(lam).max(lam_rail);
        crate::solver::rk4_stability_limit(w)
    }
}

impl<T: Real> Model<T> {
    /// [`Model::stability_limit`] with the rail support scaled by a support profile's
    /// largest and smallest factors (k_y, c_y, k_z, c_z) [1]: the smaller of the limits
    /// with the stiffest support and the most, and the least, damped one (the rates grow
    /// with stiffness; with damping, the massive rail's creep-coupled rate grows and the
    /// massless rail's relaxation k/c falls).
    /// (Temporarily scales this model's support and restores it: no copy of the model
    /// on a small target's stack.)
    pub fn stability_limit_with_support(&mut self, v: T, max: &[T; 4], min: &[T; 4]) -> T {
        let saved = (self.k_r, self.c_r, self.inv_c_r, self.beta0);
        let (k_r, c_r, inv_c_r, beta0) = saved;
        let mut limit = T::from_f64(f64::MAX);
        for c in [[max[1], max[3]], [min[1], min[3]]] {
            self.k_r = [k_r[0] * max[0], k_r[1] * max[2]];
            self.c_r = [c_r[0] * c[0], c_r[1] * c[1]];
            self.inv_c_r = [inv_c_r[0] / c[0], inv_c_r[1] / c[1]];
            self.beta0 = beta0 / max[2];
            limit = limit.min(self.stability_limit(v));
        }
        (self.k_r, self.c_r, self.inv_c_r, self.beta0) = saved;
        limit
    }
}

/// The faster damping rate [1/s] of a wheelset's two rails moving together against it
/// through the creep damper (see [`Model::stability_limit`]): the larger root of
/// s² − T·s + D = 0 with T = `rail` + `creep` + `wheel` and D = `rail`·`wheel`, where
/// `rail` = c_r/m_r, `creep` = d/m_r and `wheel` = 2d/m_w [1/s], d = f22/V.
pub(crate) fn rails_on_creep_rate<T: Real>(rail: T, creep: T, wheel: T) -> T {
    let half = (rail + creep + wheel) * T::HALF;
    half + (half * half - rail * wheel).sqrt()
}
