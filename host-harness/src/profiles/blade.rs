//! A movable blade closed against a running rail, as rail cross-sections along s: the
//! switch panel of a turnout (the switch rail against its stock rail) and a swing-nose
//! crossing (the nose rail against its wing rail), on the through route. The result is
//! a set of [`Slices`], which [`super::turnout::build`] turns into a contact zone exactly
//! as it does the published crossing slices.
//!
//! # The geometry (through route, the blade's side)
//!
//! In the rail frame of [`Profile`] (y towards the field side, z down, the plain rail's
//! top at z = 0):
//!
//! * The **blade**'s gauge face lies on the through route's gauge line: it is the plain
//!   rail `P` at its own place, cut off at its back and lowered by h.
//! * The **running rail** (the stock rail of a switch, the wing rail of a swing nose) is
//!   `P` moved towards the field side by d(x), the blade's width: its gauge point (the
//!   gauge face `gauge_depth` below the top) is where the blade's back is,
//!   y_b = y_g + d. Its part under the blade (y < y_b: the machined gauge side of a
//!   stock rail, a wing rail's face against the nose) is hidden.
//! * The wheel sees the upper envelope: the blade for y ≤ y_b, the running rail beyond;
//!   a vertical step at y_b; where neither has surface, [`NO_RAIL_DEPTH`] (the gap
//!   between a full-width blade and a running rail that has moved further out).
//! * **Planform** ([`Planform`]): a curved switch's stock rail follows the diverging
//!   route's gauge line, a circle of radius R tangent to the through one at the
//!   theoretical toe (x = −x₀): d = R − √(R² − (x + x₀)²); a nose widens at the crossing
//!   angle, d = (x + x₀)·tan α. x is measured from the blade's actual toe (tip), where its
//!   width is `toe_width`: x₀ = the distance from the theoretical toe to the actual one.
//!   Before the actual toe there is no blade (the running rail alone, moved by d).
//! * **Lowering** h(d): the blade's top below the running rail's, a piecewise-linear
//!   table over the blade width (constant beyond its ends). This is the design rule that
//!   protects a thin blade tip and sets where the wheel's load passes onto the blade.
//! * **Reach**: once the running rail's innermost point lies beyond `reach` (the wheel's
//!   field edge at the largest lateral displacement the tables cover), it cannot be
//!   touched and is left out: the section is then the blade alone, which at full width
//!   and no lowering is `P` itself, bit for bit, so the panel ends on the plain rail.
//!
//! What is not modelled: the open blade on the other side (beside the flange back of the
//! other wheel; no vertical contact is possible, and a lateral flange-back contact is not
//! found by the geometry's vertical-gap search — [`super::turnout`]), the blade's own
//! elasticity and its gap to the stock rail, a planed blade top other than a uniform
//! lowering, and the rails' bending in plan (the zone is contact geometry; the track
//! stays straight for the through route).
//!
//! # Sources and assumptions
//!
//! The planform follows from the turnout's name (56E1-R245-1:9.25: R = 245 m; a tangential
//! curved switch; CHN60-1100-1:18: R = 1100 m, tan α = 1/18). The switch and nose
//! **lowering tables and the toe width are assumed** (no published design drawing of
//! either turnout was available here): see the design files in `fixtures/turnouts/`,
//! which state each number's origin, and docs/turnouts.md for where the wheel's load
//! passes onto the blade with them (measured).

use super::bodies::BodyMap;
use super::geometry::gauge_point;
use super::points::{Profile, Side};
use super::slices::{NO_RAIL_DEPTH, Slices};

/// How the blade's width grows along the panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Planform {
    /// A curved switch: the stock rail follows a circle of radius `radius` [m] tangent
    /// to the through gauge line.
    Switch { radius: f64 },
    /// A nose: the width grows as `tan_angle` [1] per metre.
    Nose { tan_angle: f64 },
}

/// The blade's design (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub planform: Planform,
    /// The blade's width at its actual toe (tip) [m], ≥ 0.
    pub toe_width: f64,
    /// (width [m], lowering [m]): the blade's top below the running rail's over its
    /// width; widths strictly increasing, lowerings ≥ 0.
    pub lowering: Vec<(f64, f64)>,
    /// Depth below the top at which the gauge face is measured [m].
    pub gauge_depth: f64,
    /// The running rail is left out once its innermost point lies beyond this y [m]
    /// (rail frame).
    pub reach: f64,
    /// Largest change between neighbouring sections of the width and of the lowering
    /// [m], and the section spacing's bounds [m].
    pub max_width_step: f64,
    pub max_lowering_step: f64,
    pub spacing: (f64, f64),
}

impl Design {
    /// Checks the numbers (the reason names the field).
    pub fn check(&self) -> Result<(), String> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        match self.planform {
            Planform::Switch { radius } if !(pos(radius) && radius < 1e5) => {
                return Err(format!("radius: {radius} m is not in (0, 100 km)"));
            }
            Planform::Nose { tan_angle } if !(pos(tan_angle) && tan_angle < 1.0) => {
                return Err(format!("angle: tan α = {tan_angle} is not in (0, 1)"));
            }
            _ => {}
        }
        if !(self.toe_width.is_finite() && (0.0..0.05).contains(&self.toe_width)) {
            return Err(format!(
                "toe_width: {} mm is not in [0, 50) mm",
                self.toe_width * 1e3
            ));
        }
        if self.lowering.is_empty() {
            return Err("lowering: no (width, lowering) pair".into());
        }
        for (i, &(w, h)) in self.lowering.iter().enumerate() {
            if !(w.is_finite() && h.is_finite() && w >= 0.0 && (0.0..0.05).contains(&h)) {
                return Err(format!(
                    "lowering[{i}]: ({} mm, {} mm): the width must be ≥ 0 and the lowering in [0, 50) mm",
                    w * 1e3,
                    h * 1e3
                ));
            }
            if i > 0 && w <= self.lowering[i - 1].0 {
                return Err(format!(
                    "lowering[{i}]: width {} mm does not follow {} mm",
                    w * 1e3,
                    self.lowering[i - 1].0 * 1e3
                ));
            }
        }
        for (name, v) in [
            ("gauge_depth", self.gauge_depth),
            ("max_width_step", self.max_width_step),
            ("max_lowering_step", self.max_lowering_step),
            ("spacing[0]", self.spacing.0),
        ] {
            if !pos(v) {
                return Err(format!("{name}: {v} m is not positive"));
            }
        }
        if !(self.spacing.1.is_finite() && self.spacing.1 >= self.spacing.0) {
            return Err("spacing: the largest is below the smallest".into());
        }
        if !self.reach.is_finite() {
            return Err("reach: not finite".into());
        }
        Ok(())
    }

    /// Distance from the theoretical toe to the actual one [m].
    fn x0(&self) -> f64 {
        match self.planform {
            // R − √(R² − x₀²) = b  ⇔  x₀ = √(b (2R − b)).
            Planform::Switch { radius } => {
                (self.toe_width * (2.0 * radius - self.toe_width)).sqrt()
            }
            Planform::Nose { tan_angle } => self.toe_width / tan_angle,
        }
    }

    /// The running rail's offset d [m] from the through gauge line at x [m] from the
    /// actual toe (0 before the theoretical toe).
    pub fn offset(&self, x: f64) -> f64 {
        let u = x + self.x0();
        if u <= 0.0 {
            return 0.0;
        }
        match self.planform {
            Planform::Switch { radius } => {
                let u = u.min(radius);
                radius - (radius * radius - u * u).sqrt()
            }
            Planform::Nose { tan_angle } => u * tan_angle,
        }
    }

    /// The blade's lowering [m] at width `w` [m] (the table, linear between its rows,
    /// constant beyond its ends).
    pub fn lowering_at(&self, w: f64) -> f64 {
        let t = &self.lowering;
        if w <= t[0].0 {
            return t[0].1;
        }
        for p in t.windows(2) {
            let ((w0, h0), (w1, h1)) = (p[0], p[1]);
            if w <= w1 {
                return h0 + (h1 - h0) * (w - w0) / (w1 - w0);
            }
        }
        t[t.len() - 1].1
    }
}

/// The cross-section at x [m] from the actual toe: `plain` with the blade and the
/// running rail as the design has them there (module docs), and its rail bodies: the
/// running (stock) rail from the blade's back towards the field side, the blade on the
/// gauge side of it, one body where only one of them is in reach.
pub fn section(plain: &Profile, d: &Design, x: f64) -> Result<(Profile, BodyMap), String> {
    let off = d.offset(x);
    let (y_min, y_max) = plain.y_range();
    let y_g = gauge_point(plain, d.gauge_depth).ok_or_else(|| {
        format!(
            "rail {}: no gauge face reaches {} mm below its top",
            plain.label,
            d.gauge_depth * 1e3
        )
    })?;
    let stock_in_reach = y_min + off <= d.reach;
    let stock = |keep: &dyn Fn(f64) -> bool| -> Vec<(f64, f64)> {
        plain
            .points
            .iter()
            .map(|&(y, z)| (y + off, z))
            .filter(|p| keep(p.0))
            .collect()
    };
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(2 * plain.points.len() + 4);
    let mut bodies = BodyMap::single();
    if x < 0.0 {
        // No blade yet: the running rail alone (the plain rail itself where off = 0).
        if off == 0.0 {
            return Ok((plain.clone(), BodyMap::single()));
        }
        pts = stock(&|_| true);
    } else {
        let h = d.lowering_at(off);
        let y_b = y_g + off;
        pts.extend(
            plain
                .points
                .iter()
                .filter(|p| p.0 < y_b)
                .map(|&(y, z)| (y, z + h)),
        );
        if y_b <= y_max {
            // The blade's back: its top corner, a vertical step to the running rail's
            // gauge point, then the running rail.
            let zb = plain.z_at(y_b).ok_or("blade back outside the rail")? + h;
            pts.push((y_b, zb));
            if stock_in_reach {
                let top = plain
                    .points
                    .iter()
                    .map(|p| p.1)
                    .fold(f64::INFINITY, f64::min);
                let zg = top + d.gauge_depth;
                pts.push((y_b, zg));
                bodies = BodyMap::split_at(y_b);
                pts.extend(
                    plain
                        .points
                        .iter()
                        .map(|&(y, z)| (y + off, z))
                        .filter(|&(y, z)| y > y_b || (y == y_b && z < zg)),
                );
            }
        } else if stock_in_reach {
            // A full-width blade, a gap, then the running rail (its part inside the
            // blade's range hidden).
            let last = plain.points[plain.points.len() - 1];
            pts.push((last.0, NO_RAIL_DEPTH));
            let first = y_min + off;
            if first > y_max {
                pts.push((first, NO_RAIL_DEPTH));
                pts.extend(stock(&|_| true));
                bodies = BodyMap::split_at(0.5 * (y_max + first));
            } else {
                let z = plain.z_at(y_max - off).ok_or("running rail outside")?;
                pts.push((y_max, z));
                pts.extend(stock(&|y| y > y_max));
                bodies = BodyMap::split_at(y_max);
            }
        } else if h == 0.0 {
            // The blade at full width and height, the running rail out of reach: the
            // plain rail, bit for bit.
            return Ok((plain.clone(), BodyMap::single()));
        }
    }
    pts.dedup();
    let p = Profile {
        points: pts,
        side: Side::Rail,
        label: format!("{} with the blade at x = {x:.4} m", plain.label),
    };
    Ok((p, bodies))
}

/// The panel's cross-sections from `start` [m] (≤ 0, before the toe) to the first one at
/// which the section is the plain rail again (the running rail out of reach, the blade
/// full); positions are x from the actual toe. Spacing: the largest within the design's
/// bounds that changes the width by at most `max_width_step` and the lowering by at most
/// `max_lowering_step`.
pub fn slices(plain: &Profile, d: &Design, start: f64, label: &str) -> Result<Slices, String> {
    d.check()?;
    if !(start.is_finite() && start < -d.x0()) {
        return Err(format!(
            "start: {start} m must lie before the theoretical toe (x = {} m)",
            -d.x0()
        ));
    }
    let mut positions = vec![start];
    let (first, first_bodies) = section(plain, d, start)?;
    let mut profiles = vec![first];
    let mut bodies = vec![first_bodies];
    // The theoretical and the actual toe are sections of their own.
    let mut marks = vec![-d.x0(), 0.0];
    let mut x = start;
    loop {
        let (lo, hi) = d.spacing;
        let w = d.offset(x);
        let ok = |dx: f64| {
            let w1 = d.offset(x + dx);
            (w1 - w).abs() <= d.max_width_step
                && (d.lowering_at(w1) - d.lowering_at(w)).abs() <= d.max_lowering_step
        };
        // The largest admissible step (halving from the largest spacing).
        let mut dx = hi;
        while dx > lo && !ok(dx) {
            dx = (dx * 0.5).max(lo);
        }
        let mut next = x + dx;
        if let Some(&m) = marks.first()
            && m <= next + 1e-9
        {
            next = m;
            marks.remove(0);
        }
        // Positions rounded to 0.1 µm so the CSV reproduces them exactly.
        let next = (next * 1e7).round() / 1e7;
        if next <= x {
            continue;
        }
        let (p, b) = section(plain, d, next)?;
        let done = next > 0.0 && p.points == plain.points;
        positions.push(next);
        profiles.push(p);
        bodies.push(b);
        x = next;
        if done {
            break;
        }
        if positions.len() > 100_000 {
            return Err("more than 100 000 sections: the spacing is too fine".into());
        }
    }
    let n = positions.len();
    Ok(Slices {
        positions,
        profiles,
        bodies,
        label: label.to_string(),
        files: vec![std::path::PathBuf::new(); n],
        lines: vec![0; n],
        u_offset: 0.0,
        u_scale: 1000.0,
        point_unit: 1.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rail head: a flat top 60 mm wide on a vertical gauge face and field face
    /// 20 mm deep (y from −30 to +30 mm).
    fn box_rail() -> Profile {
        Profile {
            points: vec![
                (-0.030, 0.020),
                (-0.030, 0.000),
                (0.030, 0.000),
                (0.030, 0.020),
            ],
            side: Side::Rail,
            label: "box".into(),
        }
    }

    fn design(planform: Planform) -> Design {
        Design {
            planform,
            toe_width: 0.0,
            lowering: vec![(0.0, 0.010), (0.040, 0.0)],
            gauge_depth: 0.014,
            reach: 0.100,
            max_width_step: 0.002,
            max_lowering_step: 0.0005,
            spacing: (0.005, 0.25),
        }
    }

    /// The circle and the straight nose: offsets, the lowering table.
    #[test]
    fn planform_and_lowering() {
        let d = design(Planform::Switch { radius: 245.0 });
        assert_eq!(d.offset(-1.0), 0.0);
        // At 5 m the circle is 5²/(2·245) = 51.02 mm off, plus its 5.3 µm.
        let w = d.offset(5.0);
        assert!((w - 0.051025).abs() < 1e-5, "{w}");
        assert_eq!(d.lowering_at(0.020), 0.005);
        assert_eq!(d.lowering_at(0.1), 0.0);
        let mut t = d.clone();
        t.toe_width = 0.003;
        // The actual toe is where the blade is 3 mm wide.
        assert!((t.offset(0.0) - 0.003).abs() < 1e-12);
        let n = Design {
            toe_width: 0.010,
            ..design(Planform::Nose {
                tan_angle: 1.0 / 18.0,
            })
        };
        assert!((n.offset(0.9) - (0.010 + 0.05)).abs() < 1e-12);
    }

    /// The section: blade and stock rail as the module docs say, at a width where both
    /// show, and the plain rail itself once the stock rail is out of reach.
    #[test]
    fn sections() {
        let p = box_rail();
        let d = design(Planform::Nose { tan_angle: 0.01 });
        // x = 2 m: width 20 mm, lowering 5 mm. Blade y −30 … −10 mm at z = 5 mm (its
        // gauge face from 5 mm down: the box's, lowered), a step up at its back to the
        // stock rail, whose top spans −10 … +50 mm.
        let (s, bodies) = section(&p, &d, 2.0).unwrap();
        // The blade (y < −10 mm) is body 2, the stock rail from its back on body 1.
        assert_eq!((bodies.at(-0.0101), bodies.at(-0.0099)), (2, 1));
        let want = [
            (-0.030, 0.025),
            (-0.030, 0.005),
            (-0.010, 0.005),
            (-0.010, 0.014),
            (-0.010, 0.000),
            (0.050, 0.000),
            (0.050, 0.020),
        ];
        assert_eq!(s.points.len(), want.len(), "{:?}", s.points);
        for (a, b) in s.points.iter().zip(want) {
            assert!(
                (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                "{:?}",
                s.points
            );
        }
        // Before the toe with no width: the plain rail.
        assert_eq!(section(&p, &d, -0.5).unwrap().0.points, p.points);
        // Width 140 mm: stock innermost at −30 + 140 = 110 mm > reach: the plain rail,
        // one body.
        let (plain, one) = section(&p, &d, 14.0).unwrap();
        assert_eq!((plain.points, one), (p.points.clone(), BodyMap::single()));
        // Width 80 mm: full blade (to +30 mm), a gap to the stock rail at +50 mm; the
        // bodies meet halfway across it.
        let (g, gb) = section(&p, &d, 8.0).unwrap();
        assert_eq!((gb.at(0.0399), gb.at(0.0401)), (2, 1));
        assert!(g.points.contains(&(0.030, NO_RAIL_DEPTH)));
        assert!(
            g.points
                .iter()
                .any(|q| (q.0 - 0.050).abs() < 1e-12 && q.1 == NO_RAIL_DEPTH)
        );
    }

    /// The panel: starts and ends on the plain rail, no section changes the width or the
    /// lowering by more than the steps, and the toes are sections.
    #[test]
    fn panel_steps() {
        let p = box_rail();
        let d = design(Planform::Switch { radius: 245.0 });
        let sl = slices(&p, &d, -0.5, "test").unwrap();
        assert_eq!(sl.profiles[0].points, p.points);
        assert_eq!(sl.profiles.last().unwrap().points, p.points);
        assert!(sl.positions.contains(&0.0));
        for w in sl.positions.windows(2) {
            let (a, b) = (d.offset(w[0]), d.offset(w[1]));
            assert!((b - a).abs() <= d.max_width_step + 1e-9, "{w:?}");
            assert!(
                (d.lowering_at(b) - d.lowering_at(a)).abs() <= d.max_lowering_step + 1e-9,
                "{w:?}"
            );
        }
        // It ends where the stock rail's innermost point passes the reach:
        // −30 + d > 100 mm ⇔ d > 130 mm ⇔ x > √(2·245·0.13) ≈ 7.98 m.
        let end = *sl.positions.last().unwrap();
        assert!((7.98..8.3).contains(&end), "{end}");
        let bad = Design {
            lowering: vec![(0.02, 0.0), (0.01, 0.0)],
            ..d
        };
        assert!(
            slices(&p, &bad, -0.5, "x")
                .unwrap_err()
                .contains("lowering[1]")
        );
    }
}
