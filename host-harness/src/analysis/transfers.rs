//! **Contact transfers** in a turnout: where a wheel's tread contact passes from one rail
//! body to another (the stock rail to the switch rail, the wing rail to the crossing
//! nose), and how far its point on the rail jumps there — the "contact point jump" of
//! turnout studies, the jump of the contact position on the rail at the load transfer.
//!
//! Per wheel, from the output samples: the rail body under the tread point (`wNs_body`,
//! the kernel's numbering in `railsim_kernel::contact::zone`; 0 while the tread carries
//! no load) and its position on the rail (`wNs_cp_rail`, + towards the field side). A
//! **transfer** is a change of that body between two samples with the tread in contact
//! (a wheel that flies over the flangeway and lands on the nose makes one transfer;
//! samples without tread contact are skipped). The flange point is not followed: a
//! flange pressing the switch rail's gauge face while the tread still runs on the stock
//! rail is not a transfer.
//!
//! **Its jump** is measured across the zone's section interval where the body changes:
//! the kernel interpolates the geometry linearly between two sections, so a contact on
//! one body at section k and on the other at section k+1 moves across between s_k and
//! s_{k+1} (the body label, which is not interpolated, flips halfway). The jump is
//! cp_rail at the first sample at or past s_{k+1} less cp_rail at the last sample on the
//! old body at or before s_k. Outside the zone's sections the two samples of the change
//! are used. Where a panel's second rail becomes the running rail (the stock rail out of
//! reach at a switch panel's end, the nose merged with the wing rail), the label goes
//! back to 1 with the contact in place: a transfer with a jump near 0.

use super::peaks::wheel_name;
use railsim_kernel::Real;
use railsim_kernel::sim::Outputs;
use std::collections::VecDeque;

/// How far back [m] each wheel's samples are kept for a transfer's "before" value: more
/// than a section interval plus a flight over a crossing's flangeway (S4's leading wheel
/// flies 3.5 m across its switch's transfer); a tread without load for longer (the
/// flange alone in a curve) makes no transfer when it touches again.
const HISTORY_M: f64 = 5.0;
/// Transfers recorded per run at most (a run that keeps flipping is reported by count).
pub const MAX_TRANSFERS: usize = 256;

/// One transfer of a wheel's tread contact.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Transfer {
    /// The wheel: `w1l` … `w4r`.
    pub wheel: String,
    /// Track position of the wheel [m] and time [s] where its body changed.
    pub at_m: f64,
    pub t_s: f64,
    /// The rail bodies before and after.
    pub from: u8,
    pub to: u8,
    /// The tread contact's position on the rail [m] before and after the section interval
    /// (module docs), and their difference.
    pub cp_before_m: f64,
    pub cp_after_m: f64,
    pub jump_m: f64,
}

/// A transfer waiting for its "after" sample: at the first sample at or past `until` [m].
#[derive(Clone, Debug)]
struct Pending {
    wheel: usize,
    until: f64,
    transfer: Transfer,
}

/// Collects the transfers of a run's samples ([`Transfers::observe`], then
/// [`Transfers::finish`]).
#[derive(Clone, Debug, Default)]
pub struct Transfers {
    /// The zone's section positions along the track [m], increasing.
    sections: Vec<f64>,
    /// Per wheel: recent samples in contact (track position [m], body, cp_rail [m]).
    history: [VecDeque<(f64, u8, f64)>; 8],
    pending: Vec<Pending>,
    done: Vec<Transfer>,
    /// Transfers beyond [`MAX_TRANSFERS`].
    pub dropped: usize,
}

impl Transfers {
    /// For a zone whose sections lie at `sections` [m] along the track.
    pub fn new(sections: Vec<f64>) -> Transfers {
        Transfers {
            sections,
            ..Default::default()
        }
    }

    /// The section interval [s_k, s_{k+1}] holding `s` [m], if inside the zone.
    fn interval(&self, s: f64) -> Option<(f64, f64)> {
        let k = self.sections.partition_point(|&p| p <= s);
        if k == 0 || k >= self.sections.len() {
            return None;
        }
        Some((self.sections[k - 1], self.sections[k]))
    }

    /// One output sample at time `t` [s], the wheelsets at track positions `wheelset_s`
    /// [m].
    pub fn observe<T: Real>(&mut self, t: f64, wheelset_s: [f64; 4], o: &Outputs<T>) {
        for (j, w) in o.wheels.iter().enumerate() {
            let s = wheelset_s[j / 2];
            let (body, cp) = (w.bodies[0], w.cp_rail.to_f64());
            // Pending transfers of this wheel whose interval it has passed.
            let mut i = 0;
            while i < self.pending.len() {
                let p = &self.pending[i];
                if p.wheel == j && s >= p.until && body != 0 {
                    let mut p = self.pending.swap_remove(i);
                    p.transfer.cp_after_m = cp;
                    p.transfer.jump_m = cp - p.transfer.cp_before_m;
                    self.record(p.transfer);
                } else {
                    i += 1;
                }
            }
            // Only what lies within HISTORY_M behind counts: a tread that carried no load
            // for longer (the flange alone in a curve) starts afresh.
            let h = &mut self.history[j];
            while h.front().is_some_and(|x| x.0 < s - HISTORY_M) {
                h.pop_front();
            }
            if body == 0 {
                continue;
            }
            let last = h.back().map(|b| b.1);
            if let Some(from) = last.filter(|&b| b != body) {
                let interval = self.interval(s);
                let h = &self.history[j];
                // The last sample on the old body at or before the interval's start (or
                // the last on it at all).
                let before = interval
                    .and_then(|(lo, _)| h.iter().rev().find(|x| x.1 == from && x.0 <= lo))
                    .or_else(|| h.iter().rev().find(|x| x.1 == from))
                    .map_or(cp, |x| x.2);
                let transfer = Transfer {
                    wheel: wheel_name(j),
                    at_m: s,
                    t_s: t,
                    from,
                    to: body,
                    cp_before_m: before,
                    cp_after_m: cp,
                    jump_m: cp - before,
                };
                match interval {
                    Some((_, hi)) if s < hi => self.pending.push(Pending {
                        wheel: j,
                        until: hi,
                        transfer,
                    }),
                    _ => self.record(transfer),
                }
            }
            self.history[j].push_back((s, body, cp));
        }
    }

    fn record(&mut self, t: Transfer) {
        if self.done.len() < MAX_TRANSFERS {
            self.done.push(t);
        } else {
            self.dropped += 1;
        }
    }

    /// The transfers in the order they happened; one still waiting for its "after"
    /// sample at the end of the run keeps its last value.
    pub fn finish(mut self) -> (Vec<Transfer>, usize) {
        for p in std::mem::take(&mut self.pending) {
            self.record(p.transfer);
        }
        self.done.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        (self.done, self.dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(bodies: [u8; 8], cp: [f64; 8]) -> Outputs<f64> {
        let mut o = Outputs::<f64>::default();
        for j in 0..8 {
            o.wheels[j].bodies = [bodies[j], 0];
            o.wheels[j].cp_rail = cp[j];
        }
        o
    }

    /// A wheel whose contact crosses from body 1 at +30 mm to body 2 at −10 mm inside the
    /// section interval [4.3, 4.4] m, linearly (as the kernel interpolates), sampled
    /// every 10 mm: one transfer, its jump −40 mm exactly, placed where the label flips.
    #[test]
    fn a_transfer_is_measured_across_its_section_interval() {
        let mut tr = Transfers::new(vec![4.2, 4.3, 4.4, 4.5]);
        for i in 0..=40 {
            let s = 4.1 + 0.01 * i as f64;
            let w = ((s - 4.3) / 0.1).clamp(0.0, 1.0);
            let cp = 0.030 + w * (-0.010 - 0.030);
            let body = if w < 0.5 { 1 } else { 2 };
            let mut b = [1; 8];
            let mut c = [0.0; 8];
            b[0] = body;
            c[0] = cp;
            tr.observe(s, [s, 0.0, 0.0, 0.0], &sample(b, c));
        }
        let (t, dropped) = tr.finish();
        assert_eq!((t.len(), dropped), (1, 0));
        assert_eq!(t[0].wheel, "w1l");
        assert_eq!((t[0].from, t[0].to), (1, 2));
        // The first sample at w ≥ 0.5: 4.35 m or, by rounding, the next one.
        assert!(
            (4.35 - 1e-9..=4.36 + 1e-9).contains(&t[0].at_m),
            "{}",
            t[0].at_m
        );
        assert!((t[0].cp_before_m - 0.030).abs() < 1e-12);
        assert!((t[0].cp_after_m + 0.010).abs() < 1e-12);
        assert!((t[0].jump_m + 0.040).abs() < 1e-12);
    }

    /// A flight (body 0) between the wing rail and the nose is one transfer; outside the
    /// zone the two samples of the change are used.
    #[test]
    fn a_flight_is_skipped_and_outside_the_zone_the_samples_are_used() {
        let mut tr = Transfers::new(vec![0.0, 1.0]);
        let at = |tr: &mut Transfers, s: f64, body: u8, cp: f64| {
            let mut b = [1; 8];
            let mut c = [0.0; 8];
            b[3] = body;
            c[3] = cp;
            tr.observe(s, [0.0, s, 0.0, 0.0], &sample(b, c));
        };
        at(&mut tr, 2.0, 1, 0.02);
        at(&mut tr, 2.1, 0, 0.015);
        at(&mut tr, 2.2, 2, -0.01);
        at(&mut tr, 2.3, 2, -0.012);
        // The tread without load for more than HISTORY_M, then on body 1: no transfer.
        at(&mut tr, 2.4, 0, 0.0);
        at(&mut tr, 7.4, 1, 0.02);
        let (t, _) = tr.finish();
        assert_eq!(t.len(), 1);
        assert_eq!((t[0].wheel.as_str(), t[0].from, t[0].to), ("w2r", 1, 2));
        assert!((t[0].jump_m + 0.03).abs() < 1e-12);
    }
}
