//! The run-time form of a contact table ([`super::profile::Table`]) in a simulation's
//! scalar: per row the sine and cosine of the contact angles instead of the angles, so a
//! step interpolates them and calls no trigonometry (measured, callgrind, Manchester on
//! S1002/60E1 at dt = 2 ms on the quasi-static track: sin and cos of two interpolated
//! angles per wheel cost 5 k of 63 k instructions a step), and a segment found from the
//! spacing when the rows are equally spaced (the harness's are).
//!
//! Interpolating sin γ and cos γ linearly and normalising (a Newton step) instead of
//! interpolating γ gives the direction atan2 of the chord: it differs from lerp γ by
//! O((Δγ)³) between two rows (Δγ the rows' angle difference: < 1e-6 rad for the tread's
//! 0.01 rad; where the contact point jumps onto the flange the table jumps anyway). The
//! semi-axes of a table (its optional `a, b`) are not used by the model and not kept.
//!
//! Same size as the user's table in the same scalar: 11 numbers a row.

use super::profile::{Profile, Table};
use crate::scalar::Real;
use heapless::Vec;

/// One row: Δy, then per point r, sin γ, cos γ, position, rise [m, 1, 1, m, m].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Row<T: Real> {
    dy: T,
    first: [T; 5],
    second: [T; 5],
}

/// A validated contact table in the run-time form (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated<T: Real, const N: usize> {
    rows: Vec<Row<T>, N>,
    has_rise: bool,
    has_second: bool,
    /// 1/spacing [1/m] of equally spaced rows (to 1e-6).
    inv_step: Option<T>,
}

/// Geometry of one contact point at a Δy: rolling radius [m], sin γ, cos γ, contact
/// position on the wheel [m], rise [m] and its slope d(rise)/dΔy [1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointAt<T: Real> {
    pub radius: T,
    pub sin: T,
    pub cos: T,
    pub position: T,
    pub rise: T,
    pub rise_slope: T,
}

/// The bracketing rows of one Δy, the weight of the upper one and 1/(their spacing).
#[derive(Clone, Copy, Debug)]
pub struct Lookup<'a, T: Real> {
    r0: &'a Row<T>,
    r1: &'a Row<T>,
    w: T,
    inv_h: T,
}

impl<T: Real, const N: usize> Tabulated<T, N> {
    /// The run-time form of `t` (rounded to `T`; sines and cosines taken in f64).
    pub fn new(t: &Table<f64, N>) -> Self {
        let mut rows = Vec::new();
        let r = T::from_f64;
        for i in 0..t.len() {
            let Some(u) = t.row(i) else { break };
            let point = |radius: f64, angle: f64, position: f64, rise: f64| {
                [
                    r(radius),
                    r(libm::sin(angle)),
                    r(libm::cos(angle)),
                    r(position),
                    r(rise),
                ]
            };
            let s = u.second.unwrap_or_default();
            // Same capacity N as the table: the push cannot fail.
            let _ = rows.push(Row {
                dy: r(u.dy),
                first: point(u.radius, u.angle, u.position, u.rise.unwrap_or(0.0)),
                second: point(s.radius, s.angle, s.position, s.rise),
            });
        }
        let inv_step = uniform_inv_step(&rows);
        Self {
            rows,
            has_rise: t.has_rise(),
            has_second: t.has_second(),
            inv_step,
        }
    }

    /// Whether the table has a second point per row.
    pub fn has_second(&self) -> bool {
        self.has_second
    }

    /// The rows bracketing `dy` (clamped outside the range): from the spacing if the rows
    /// are equally spaced and the guess brackets `dy`, else by a bounded binary search.
    /// `None` only for a table of fewer than 2 rows (never: validated).
    #[inline]
    pub fn lookup(&self, dy: T) -> Option<Lookup<'_, T>> {
        let rows = self.rows.as_slice();
        let n = rows.len();
        let first = rows.first()?;
        let last = rows.last()?;
        let at = |i: usize| -> Option<Lookup<'_, T>> {
            let (r0, r1) = (rows.get(i)?, rows.get(i + 1)?);
            let inv_h = T::ONE / (r1.dy - r0.dy);
            Some(Lookup {
                r0,
                r1,
                w: (dy - r0.dy) * inv_h,
                inv_h,
            })
        };
        if dy <= first.dy {
            let r1 = rows.get(1)?;
            return Some(Lookup {
                r0: first,
                r1,
                w: T::ZERO,
                inv_h: T::ONE / (r1.dy - first.dy),
            });
        }
        if dy >= last.dy {
            let r0 = rows.get(n.checked_sub(2)?)?;
            return Some(Lookup {
                r0,
                r1: last,
                w: T::ONE,
                inv_h: T::ONE / (last.dy - r0.dy),
            });
        }
        if let Some(inv) = self.inv_step {
            let k = ((dy - first.dy) * inv).to_f64() as usize;
            if let (Some(a), Some(b)) = (rows.get(k), rows.get(k + 1))
                && a.dy <= dy
                && dy < b.dy
            {
                // Equally spaced: the spacing's reciprocal, no division.
                return Some(Lookup {
                    r0: a,
                    r1: b,
                    w: (dy - a.dy) * inv,
                    inv_h: inv,
                });
            }
        }
        // Invariant: rows[lo].dy ≤ dy < rows[hi].dy.
        let (mut lo, mut hi) = (0usize, n - 1);
        for _ in 0..usize::BITS {
            if hi - lo <= 1 {
                break;
            }
            let mid = lo + (hi - lo) / 2;
            match rows.get(mid) {
                Some(m) if m.dy <= dy => lo = mid,
                _ => hi = mid,
            }
        }
        at(lo)
    }

    /// The first (tread) point at `dy`; without a rise column the rise is r − `r0` and
    /// its slope tan γ (a cone's).
    #[inline]
    pub fn first(&self, l: &Lookup<'_, T>, r0: T) -> PointAt<T> {
        let p = l.point(&l.r0.first, &l.r1.first);
        if self.has_rise {
            p
        } else {
            PointAt {
                rise: p.radius - r0,
                rise_slope: p.sin / p.cos,
                ..p
            }
        }
    }

    /// The second point's rise [m] and its slope at the lookup's Δy.
    #[inline]
    pub fn second_rise(&self, l: &Lookup<'_, T>) -> (T, T) {
        let (a, b) = (l.r0.second[4], l.r1.second[4]);
        (lerp(a, b, l.w), (b - a) * l.inv_h)
    }

    /// The second point at the lookup's Δy (meaningful when [`Self::has_second`]).
    #[inline]
    pub fn second(&self, l: &Lookup<'_, T>) -> PointAt<T> {
        l.point(&l.r0.second, &l.r1.second)
    }
}

impl<T: Real> Lookup<'_, T> {
    fn point(&self, a: &[T; 5], b: &[T; 5]) -> PointAt<T> {
        interpolate_point(a, b, self.w, self.inv_h)
    }
}

/// The point between rows `a` and `b` (r, sin γ, cos γ, position, rise) at weight `w`
/// of `b`, their spacing's reciprocal `inv_h` [1/m] for the rise's slope.
#[inline]
pub(crate) fn interpolate_point<T: Real>(a: &[T; 5], b: &[T; 5], w: T, inv_h: T) -> PointAt<T> {
    let (s, c) = (lerp(a[1], b[1], w), lerp(a[2], b[2], w));
    // Back onto the unit circle: across a jump of the angle (the flange) the chord
    // is shorter than 1 by up to 12 % for 1 rad. One Newton step of 1/√x about 1,
    // (3 − x)/2 with x = s² + c²: for x = 1 − e the length then errs by 3e²/8, 0.5 %
    // there and 4e-11 for the tread's 0.01 rad, without a square root or a division.
    let n = T::HALF * (T::from_f64(3.0) - (s * s + c * c));
    PointAt {
        radius: lerp(a[0], b[0], w),
        sin: s * n,
        cos: c * n,
        position: lerp(a[3], b[3], w),
        rise: lerp(a[4], b[4], w),
        rise_slope: (b[4] - a[4]) * inv_h,
    }
}

/// (1 − w)·v₀ + w·v₁: exact at w = 0 and w = 1.
#[inline]
fn lerp<T: Real>(v0: T, v1: T, w: T) -> T {
    (T::ONE - w) * v0 + w * v1
}

/// 1/spacing of rows equally spaced to 1e-6 of the spacing, else `None`.
fn uniform_inv_step<T: Real>(rows: &[Row<T>]) -> Option<T> {
    let (first, last) = (rows.first()?.dy.to_f64(), rows.last()?.dy.to_f64());
    let h = (last - first) / (rows.len().checked_sub(1)?) as f64;
    let even = rows
        .windows(2)
        .all(|w| libm::fabs((w[1].dy.to_f64() - w[0].dy.to_f64()) - h) <= 1e-6 * h);
    (even && h > 0.0).then(|| T::from_f64(1.0 / h))
}

/// A vehicle model's wheel–rail geometry: a cone, or a table in its run-time form.
#[derive(Clone, Debug, PartialEq)]
pub enum RunProfile<T: Real, const N: usize> {
    Conical(super::profile::Conical<T>),
    Table(Tabulated<T, N>),
}

impl<T: Real, const N: usize> RunProfile<T, N> {
    /// The run-time form of `p`.
    pub fn new(p: &Profile<f64, N>) -> Self {
        match p {
            Profile::Conical(c) => RunProfile::Conical(c.cast()),
            Profile::Table(t) => RunProfile::Table(Tabulated::new(t)),
        }
    }

    /// The cone's flange contact ([`super::profile::WheelRailGeometry::flange`]); a table
    /// has its flange in its rows.
    #[inline]
    pub fn flange(&self, dy: T) -> Option<(super::profile::ContactPoint<T>, T)> {
        use super::profile::WheelRailGeometry;
        match self {
            RunProfile::Conical(c) => c.flange(dy),
            RunProfile::Table(_) => None,
        }
    }

    /// Whether it is a table with a second point.
    pub fn has_second(&self) -> bool {
        matches!(self, RunProfile::Table(t) if t.has_second())
    }

    /// The first contact point at `dy` (a cone's: r₀ + tan γ·Δy, its rise tan γ·Δy).
    pub fn first(&self, dy: T, r0: T) -> PointAt<T> {
        match self {
            RunProfile::Conical(c) => {
                let g = c.tan_gamma.atan();
                PointAt {
                    radius: c.r0 + c.tan_gamma * dy,
                    sin: g.sin(),
                    cos: g.cos(),
                    position: dy,
                    rise: c.r0 + c.tan_gamma * dy - r0,
                    rise_slope: c.tan_gamma,
                }
            }
            RunProfile::Table(t) => match t.lookup(dy) {
                Some(l) => t.first(&l, r0),
                None => PointAt::default(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::profile::{SecondPoint, TableRow};

    #[test]
    fn matches_the_table_and_finds_segments_without_a_search() {
        let rows: [TableRow; 21] = core::array::from_fn(|i| {
            let dy = -0.01 + 0.001 * i as f64;
            TableRow {
                dy,
                radius: 0.46 + 0.1 * dy * dy,
                angle: 0.02 + 3.0 * dy,
                position: dy,
                semi_axes: None,
                rise: Some(0.05 * dy),
                second: Some(SecondPoint {
                    radius: 0.47,
                    angle: 1.0 + dy,
                    position: 0.04,
                    rise: -(0.006 - dy) * 1.7,
                }),
            }
        });
        let t: Table<f64, 32> = Table::new_checked(&rows).unwrap();
        let k: Tabulated<f64, 32> = Tabulated::new(&t);
        assert!(k.inv_step.is_some() && k.has_second());
        for i in 0..=400 {
            let dy = -0.011 + 0.022 * i as f64 / 400.0;
            let l = k.lookup(dy).unwrap();
            let p = k.first(&l, 0.46);
            let q = crate::contact::profile::WheelRailGeometry::tread(&t, dy);
            assert!((p.radius - q.radius).abs() < 1e-15 && (p.position - q.position).abs() < 1e-15);
            // The chord's direction: within (Δγ)³/12 = (0.003)³/12 rad of lerp γ, and its
            // length² 1 − e (e ≤ (Δγ)²/4) after the Newton step 1 − (3/4)e² (4e-12).
            assert!((libm::atan2(p.sin, p.cos) - q.angle).abs() < 3e-9, "{dy}");
            assert!((p.sin * p.sin + p.cos * p.cos - 1.0).abs() < 5e-12);
            let (h, s) = t.rise(dy).unwrap();
            assert!((p.rise - h).abs() < 1e-17 && (p.rise_slope - s).abs() < 1e-12);
            let (h2, s2) = k.second_rise(&l);
            let (_, th2, ts2) = t.second(dy).unwrap();
            assert!((h2 - th2).abs() < 1e-17 && (s2 - ts2).abs() < 1e-12);
        }
        // Unequal spacing: the binary search, same answers.
        let mut r2 = rows;
        r2[5].dy += 2e-4;
        let t2: Table<f64, 32> = Table::new_checked(&r2).unwrap();
        let k2: Tabulated<f32, 32> = Tabulated::new(&t2);
        assert!(k2.inv_step.is_none());
        let l = k2.lookup(-0.0049).unwrap();
        assert!(l.r0.dy < -0.0049 && l.r1.dy > -0.0049);
    }
}
