//! What one evaluation of the vehicle model (`Model::evaluate`) can report: the per-wheel
//! contact results, the wheelsets' lateral forces and the contact power balance.

use crate::scalar::Real;

/// Per-wheel results of one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelOut<T: Real> {
    /// Vertical wheel–rail force Q [N] (tread + flange), positive in compression.
    pub q: T,
    /// Lateral force of the wheel on the rail Y [N], positive outward (towards the field side).
    pub y: T,
    /// Longitudinal and lateral tread creep forces on the wheel [N].
    pub fx: T,
    pub fy: T,
    /// Wheel-to-rail lateral displacement towards the flange [m].
    pub dy: T,
    /// Normal penetration at the tread [m] (a two-point table: the deeper of its two
    /// points).
    pub penetration: T,
    /// Dissipated power at this wheel's contacts [W].
    pub power: T,
    /// Spin moment of the rail on the wheel about the tread contact normal [N·m].
    pub mz: T,
    pub flange: bool,
    /// Contact points carrying load [1]: 0 (lifted), 1, 2 (a two-point wheel's tread
    /// and flange parts both pressed in; the tread and the flange spring of a cone or a
    /// one-point table), 3 with a check rail's on the flange back.
    pub contacts: u8,
    /// Lateral force of a check rail on the wheel's flange back [N] (≥ 0, outwards; a
    /// contact zone's check rail, `crate::contact::zone`).
    pub check_y: T,
    /// The rail body under the tread point and under the flange point (a two-point
    /// wheel's flange part, or the flange spring), 0 where that point carries no load: 1
    /// the running rail, 2 … the rails beside it towards the gauge side in a contact zone
    /// (the switch rail, the crossing nose; numbering of [`crate::contact::zone`]).
    pub bodies: [u8; 2],
    /// The tread point's position on the wheel from the tape circle, + towards the flange
    /// [m] (its place also while it carries no load). Its jumps are the contact point's
    /// jumps: where the tread passes from one rail to the other.
    pub cp_wheel: T,
    /// The tread point's position on the rail [m]: from where the centred wheel's tape
    /// circle stands over the rail, + towards the field side (Δy − `cp_wheel`).
    pub cp_rail: T,
}

/// Everything one evaluation can report (filled only when asked for).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Eval<T: Real> {
    /// Wheels 0…7: (wheelset i, left) = 2i, (i, right) = 2i + 1.
    pub wheels: [WheelOut<T>; 8],
    /// Lateral force of the rails on each wheelset [N] (ΣY, + left).
    pub axle_sum_y: [T; 4],
    /// Total dissipated contact power [W].
    pub power: T,
    /// Power fed into the vehicle–track system at the contacts by the prescribed motion
    /// [W]: the forward speed and the nominal wheel spin V/r₀ (a drive that holds them),
    /// the curve's rotation and the irregularities moving under the wheels. The contact
    /// forces' power on the state's own velocities is this less the dissipated `power`
    /// (and the contact damping's c·δ̇²): in steady curving it equals `power`, and on a
    /// smooth tangent E_mech(t) − E_mech(0) = ∫(power_input − power − dampers) dt.
    pub power_input: T,
}
