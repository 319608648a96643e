//! Small-angle point kinematics u = q_trans + ω × r and the loads it accumulates on each
//! body; the relative frame of bodies at different s along the track; the linear
//! spring–dampers and the collinear preload pairs between bodies.

use super::model::Model;
use crate::scalar::Real;
use crate::track::geometry::GeometryPoint;

/// Small-angle displacement of the body point r = (ξ, η, ζ) for body coordinates
/// q = (y, z, φ, θ, ψ): u = (θζ − ψη, y + ψξ − φζ, z − θξ + φη).
#[inline]
pub(super) fn point<T: Real>(q: &[T; 5], r: &[T; 3]) -> [T; 3] {
    [
        q[3] * r[2] - q[4] * r[1],
        q[0] + q[4] * r[0] - q[2] * r[2],
        q[1] - q[3] * r[0] + q[2] * r[1],
    ]
}

/// Moment r × F.
#[inline]
pub(super) fn cross<T: Real>(r: &[T; 3], f: &[T; 3]) -> [T; 3] {
    [
        r[1] * f[2] - r[2] * f[1],
        r[2] * f[0] - r[0] * f[2],
        r[0] * f[1] - r[1] * f[0],
    ]
}

/// Body loads accumulated during an evaluation: force and moment in its own frame.
#[derive(Clone, Copy, Default)]
pub(super) struct Load<T: Real> {
    pub(super) f: [T; 3],
    pub(super) m: [T; 3],
}

impl<T: Real> Load<T> {
    /// A left/right pair of forces at (ξ, ±η, ζ): Σ r × f without two full cross products.
    #[inline]
    pub(super) fn add_pair(&mut self, r: &[T; 3], fl: &[T; 3], fr: &[T; 3], sign: T) {
        let (sx, sy, sz) = (
            (fl[0] + fr[0]) * sign,
            (fl[1] + fr[1]) * sign,
            (fl[2] + fr[2]) * sign,
        );
        let (dx, dz) = ((fl[0] - fr[0]) * sign, (fl[2] - fr[2]) * sign);
        self.f[0] += sx;
        self.f[1] += sy;
        self.f[2] += sz;
        self.m[0] += r[1] * dz - r[2] * sy;
        self.m[1] += r[2] * sx - r[0] * sz;
        self.m[2] += r[0] * sy - r[1] * dx;
    }
    /// A lateral force `fy` at `r`: r × (0, fy, 0) = (−r_z·fy, 0, r_x·fy).
    #[inline]
    pub(super) fn add_y(&mut self, r: &[T; 3], fy: T) {
        self.f[1] += fy;
        self.m[0] -= r[2] * fy;
        self.m[2] += r[0] * fy;
    }
    /// A vertical force `fz` at `r`: r × (0, 0, fz) = (r_y·fz, −r_x·fz, 0).
    #[inline]
    pub(super) fn add_z(&mut self, r: &[T; 3], fz: T) {
        self.f[2] += fz;
        self.m[0] += r[1] * fz;
        self.m[1] -= r[0] * fz;
    }
    #[inline]
    pub(super) fn add(&mut self, r: &[T; 3], f: &[T; 3]) {
        let m = cross(r, f);
        for i in 0..3 {
            self.f[i] += f[i];
            self.m[i] += m[i];
        }
    }
    /// [`Load::add`] with a yaw moment `mz` [N·m] added to r × f first.
    #[inline]
    pub(super) fn add_with_yaw(&mut self, r: &[T; 3], f: &[T; 3], mz: T) {
        let mut m = cross(r, f);
        m[2] += mz;
        for i in 0..3 {
            self.f[i] += f[i];
            self.m[i] += m[i];
        }
    }
}

/// A vertical spring preload exchanged between the upper body A and the lower body B
/// as a collinear action–reaction pair: `fz_a` [N] upward on A, −`fz_a` on B, both at
/// B's displaced attachment point — the upper body's weight is carried where it sits on
/// the lower one. A lateral offset of A's centre of mass relative to that support then
/// produces the gravity (P–Δ) moment m·g·Δy that destabilises a high body in roll, while
/// a pure roll of A about its own centre of mass does not; and the vehicle's momentum
/// balance stays exact.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn preload_pair<T: Real>(
    la: &mut Load<T>,
    qa: &[T; 5],
    ra: &[T; 3],
    lb: &mut Load<T>,
    qb: &[T; 5],
    rb: &[T; 3],
    fz_a: T,
) {
    let y_support = point(qb, rb)[1] + rb[1];
    // Arms from each body's centre of mass to the support point (lateral), nominal x.
    let arm_a = [ra[0], y_support - qa[0], ra[2]];
    let arm_b = [rb[0], y_support - qb[0], rb[2]];
    la.add_z(&arm_a, fz_a);
    lb.add_z(&arm_b, -fz_a);
}

/// [`preload_pair`] for the left/right pair at (ξ, ±η, ζ) (`ra`, `rb` given for the left
/// side), each side carrying `fz_a`: the lateral support position is the same on both
/// sides up to ±η, so the pair sums to 2·f_z with the roll arm (y_support − y_body) of
/// the pair's centre — one point evaluation instead of two.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn preload_pairs<T: Real>(
    la: &mut Load<T>,
    qa: &[T; 5],
    ra: &[T; 3],
    lb: &mut Load<T>,
    qb: &[T; 5],
    rb: &[T; 3],
    fz_a: T,
) {
    // point(q, r)[1] does not depend on η.
    let y_centre = point(qb, rb)[1];
    let f2 = fz_a + fz_a;
    la.add_z(&[ra[0], y_centre - qa[0], ra[2]], f2);
    lb.add_z(&[rb[0], y_centre - qb[0], rb[2]], -f2);
}

/// Relative frame of body B (at s_B) as seen from body A's frame (at s_A).
#[derive(Clone, Copy, Default)]
pub(crate) struct Rel<T: Real> {
    /// Offsets added to B's (y, z, φ, θ, ψ) and their rates.
    pub(crate) q: [T; 5],
    pub(crate) v: [T; 5],
}

impl<T: Real> Model<T> {
    /// Frame of B relative to A from their geometry `ga`, `gb` and the midpoint's `gm`,
    /// `d` = s_B − s_A [m].
    #[inline]
    pub(crate) fn rel(
        ga: &GeometryPoint<T>,
        gb: &GeometryPoint<T>,
        gm: &GeometryPoint<T>,
        d: T,
        v: T,
    ) -> Rel<T> {
        let dth = gb.heading - ga.heading;
        // Simpson on the heading (exact for the clothoid's cubic heading).
        let dy = d / T::from_f64(6.0) * (T::from_f64(4.0) * (gm.heading - ga.heading) + dth);
        let dphi = gb.cant - ga.cant;
        let mut r = Rel::default();
        r.q[0] = dy;
        r.q[2] = dphi;
        r.q[4] = dth;
        r.v[0] = v * (dth - d * ga.curvature);
        r.v[2] = v * (gb.cant_rate - ga.cant_rate);
        r.v[4] = v * (gb.curvature - ga.curvature);
        r
    }

    /// Spring–damper between attachment `ra` on A and `rb` on B (B seen in A's frame):
    /// returns the force on B.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn spring(
        k: &[T; 3],
        c: &[T; 3],
        qa: &[T; 5],
        va: &[T; 5],
        ra: &[T; 3],
        qb: &[T; 5],
        vb: &[T; 5],
        rb: &[T; 3],
    ) -> [T; 3] {
        let (ua, ub) = (point(qa, ra), point(qb, rb));
        let (wa, wb) = (point(va, ra), point(vb, rb));
        let mut f = [T::ZERO; 3];
        for i in 0..3 {
            f[i] = -(k[i] * (ub[i] - ua[i]) + c[i] * (wb[i] - wa[i]));
        }
        f
    }

    /// The left/right pair of spring–dampers at lateral ±η, attachments (ξ_a, ±η, ζ_a) on
    /// A and (ξ_b, ±η, ζ_b) on B (B seen in A's frame): the forces on B, left then right.
    /// Same result as two [`Model::spring`] calls, with the side-independent parts of the
    /// point kinematics computed once.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn spring_pair(
        k: &[T; 3],
        c: &[T; 3],
        qa: &[T; 5],
        va: &[T; 5],
        ra: &[T; 3],
        qb: &[T; 5],
        vb: &[T; 5],
        rb: &[T; 3],
    ) -> ([T; 3], [T; 3]) {
        let eta = ra[1];
        // Relative displacement (B − A) of the pair: common parts and ±η parts.
        let rel = |a: &[T; 5], b: &[T; 5]| {
            let cx = b[3] * rb[2] - a[3] * ra[2];
            let sx = (b[4] - a[4]) * eta;
            let y = (b[0] + b[4] * rb[0] - b[2] * rb[2]) - (a[0] + a[4] * ra[0] - a[2] * ra[2]);
            let cz = (b[1] - b[3] * rb[0]) - (a[1] - a[3] * ra[0]);
            let sz = (b[2] - a[2]) * eta;
            ([cx - sx, y, cz + sz], [cx + sx, y, cz - sz])
        };
        let (dl, dr) = rel(qa, qb);
        let (wl, wr) = rel(va, vb);
        let mut fl = [T::ZERO; 3];
        let mut fr = [T::ZERO; 3];
        for i in 0..3 {
            fl[i] = -(k[i] * dl[i] + c[i] * wl[i]);
            fr[i] = -(k[i] * dr[i] + c[i] * wr[i]);
        }
        (fl, fr)
    }
}
