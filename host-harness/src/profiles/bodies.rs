//! The **rail bodies** of a rail cross-section: which rail a contact point at lateral
//! position y lies on, where one side of the track has two rails side by side (the stock
//! rail and the switch rail, the wing rail and the crossing nose). The kernel's outputs
//! report the body under each contact (`railsim_kernel::contact::zone`, its numbering:
//! 1 the running rail — the field-most body, the only one of a plain rail — and 2, 3, …
//! the bodies beside it towards the gauge side).
//!
//! Where the bodies come from:
//!
//! * **a section built from a design** (a switch blade beside its stock rail,
//!   [`super::blade`]): the construction knows where the blade's back is
//!   ([`BodyMap::split_at`]);
//! * **a published slice** (the crossing panel's, [`super::slices`]): its surface seen
//!   from above splits into parts where it lies deeper than [`PART_DEPTH`] below the
//!   section's top ([`BodyMap::from_surface`]): the flangeway between the wing rail and
//!   the nose is 55 mm deep in the 56E1-R245-1:9.25 crossing, and where a section has no
//!   rail between two parts it runs at the no-rail depth (80 mm, [`super::slices`]).
//!   Where two rails touch without such a gap they are one body here (a wing rail and a
//!   nose that have merged).
//!
//! Frame: the rail profile's ([`super::points`]): y towards the field side.

use super::points::Profile;
use railsim_kernel::contact::zone::{BODY_RUNNING, MAX_BODY};

/// How far below a section's top its surface must lie to separate two bodies [m]:
/// 30 mm, deeper than the S1002 flange's 28 mm height **[chosen]** — a wheel resting
/// on the section cannot touch the surface there, so nothing a contact can reach is
/// split off.
pub const PART_DEPTH: f64 = 0.030;

/// The bodies of one cross-section along y: body `b_k` from `y_k` on (the first from
/// −∞), y increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMap {
    starts: Vec<(f64, u8)>,
}

impl BodyMap {
    /// One body: the running rail everywhere.
    pub fn single() -> BodyMap {
        BodyMap {
            starts: vec![(f64::NEG_INFINITY, BODY_RUNNING)],
        }
    }

    /// Two bodies meeting at `y` [m]: the running rail from `y` towards the field side,
    /// body 2 on the gauge side of it (a switch blade closed against its stock rail).
    pub fn split_at(y: f64) -> BodyMap {
        BodyMap {
            starts: vec![(f64::NEG_INFINITY, BODY_RUNNING + 1), (y, BODY_RUNNING)],
        }
    }

    /// The bodies of a section's surface (module docs): its parts, numbered from the
    /// field side, each reaching halfway into the gap to the next.
    pub fn from_surface(p: &Profile) -> BodyMap {
        let top = p.points.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
        // The parts' lateral extents, y increasing.
        let mut parts: Vec<(f64, f64)> = Vec::new();
        let mut open = false;
        for &(y, z) in &p.points {
            let on = z < top + PART_DEPTH;
            if on {
                match parts.last_mut() {
                    Some(part) if open => part.1 = y,
                    _ => parts.push((y, y)),
                }
            }
            open = on;
        }
        if parts.len() <= 1 {
            return BodyMap::single();
        }
        let n = parts.len();
        let body = |k: usize| (n - k).min(usize::from(MAX_BODY)) as u8;
        let mut starts = vec![(f64::NEG_INFINITY, body(0))];
        for k in 1..n {
            starts.push((0.5 * (parts[k - 1].1 + parts[k].0), body(k)));
        }
        BodyMap { starts }
    }

    /// The body at lateral position `y` [m].
    pub fn at(&self, y: f64) -> u8 {
        let k = self.starts.partition_point(|s| s.0 <= y);
        self.starts[k.saturating_sub(1)].1
    }

    /// How many bodies the section has.
    pub fn len(&self) -> usize {
        self.starts.len()
    }

    /// Never: a map has at least one body.
    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profiles::points::Side;

    fn profile(points: Vec<(f64, f64)>) -> Profile {
        Profile {
            points,
            side: Side::Rail,
            label: "test".into(),
        }
    }

    #[test]
    fn a_plain_rail_is_one_body() {
        let p = profile(vec![
            (-0.035, 0.04),
            (-0.03, 0.0),
            (0.03, 0.0),
            (0.035, 0.02),
        ]);
        let m = BodyMap::from_surface(&p);
        assert_eq!(m, BodyMap::single());
        assert_eq!((m.at(-1.0), m.at(0.0), m.at(1.0)), (1, 1, 1));
    }

    /// A nose (gauge side, 4 mm low) and a wing rail (field side) across a 55 mm deep
    /// flangeway, as slice 60 of the 56E1 crossing: the wing rail is 1, the nose 2, the
    /// boundary halfway across the flangeway's top.
    #[test]
    fn a_flangeway_splits_the_nose_from_the_wing_rail() {
        let p = profile(vec![
            (-0.042, 0.042),
            (-0.035, 0.004),
            (-0.015, 0.004),
            (-0.012, 0.020),
            (-0.010, 0.055),
            (0.020, 0.055),
            (0.024, 0.020),
            (0.026, -0.003),
            (0.090, -0.003),
        ]);
        let m = BodyMap::from_surface(&p);
        assert_eq!(m.len(), 2);
        // Parts: −35 … −12 mm (z < 27 mm below the top at −3 mm) and 24 … 90 mm.
        assert_eq!(
            (m.at(-0.030), m.at(0.005), m.at(0.0065), m.at(0.05)),
            (2, 2, 1, 1)
        );
        // Points far apart on the top are still one surface.
        let q = profile(vec![(-0.03, 0.0), (0.03, 0.0)]);
        assert_eq!(BodyMap::from_surface(&q), BodyMap::single());
    }

    #[test]
    fn a_split_puts_the_blade_on_the_gauge_side() {
        let m = BodyMap::split_at(0.01);
        assert_eq!((m.at(0.0), m.at(0.01), m.at(0.02)), (2, 1, 1));
    }
}
