//! The simulation: a validated vehicle on a validated track, advanced one fixed step at a
//! time with bounded work (one window advance and four derivative evaluations per step),
//! reporting what a test engineer measures.
//!
//! * Time is an integer step counter (t = n·dt); the carbody position is a [`Distance`]
//!   advanced by an integer increment per step.
//! * The time step is checked against the stability estimate of the stiffest element at
//!   the lowest speed the caller declares ([`SimParams::min_speed`]).
//! * A step that would produce a non-finite state returns an error and leaves the last
//!   good state in place.
//! * State zero is the static equilibrium on level tangent track (see [`crate::vehicle`]).

use crate::distance::Distance;
use crate::envelope::{self, OutOfRange};
use crate::scalar::Real;
use crate::solver::{Rk4, StepError};
use crate::track::{Track, TrackError, TrackParams};
use crate::vehicle::model::{self, Eval, Forcing, Inputs, Model, ModelError, N, Stepping};
use crate::vehicle::params::VehicleParams;

/// A stretch of track with its own coefficient of friction (low adhesion: leaves, water).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdhesionZone {
    /// Start and end along the track [m].
    pub start: f64,
    pub end: f64,
    /// Coefficient of friction inside the zone [1].
    pub friction: f64,
}

/// `Simulation::forcing_at` when no forcing is kept: a position no run reaches (positions
/// are within ±2e9 m, [`Distance::representable`]; this is −2.1e9 m).
const NO_FORCING: Distance = Distance(i64::MIN);

/// Most adhesion zones per simulation.
pub const MAX_ZONES: usize = 8;

/// Parameters of a simulation (f64, SI).
#[derive(Clone, Copy, Debug)]
pub struct SimParams<'a> {
    pub vehicle: &'a VehicleParams,
    pub track: TrackParams<'a>,
    /// Fixed time step [s].
    pub dt: f64,
    /// Carbody centre position at t = 0 [m].
    pub start: f64,
    /// Lowest speed the run will use [m/s] (the creep terms stiffen as V falls), in
    /// 0 ..= [`envelope::MAX_SPEED`].
    pub min_speed: f64,
    /// Height above the rail of the carbody accelerometers above each bogie [m], in
    /// [`envelope::SENSOR_HEIGHT`].
    pub body_sensor_height: f64,
    /// Length over which the stochastic irregularities fade in, from the leading
    /// wheelset's start position [m]; 0 = none. With a fade-in every wheel starts on
    /// smooth track, so the equilibrium start has no impact transient.
    pub fade_in: f64,
    /// Low-adhesion zones (at most [`MAX_ZONES`]); each wheel uses the zone it is in.
    pub adhesion_zones: &'a [AdhesionZone],
}

/// Why a simulation could not be built or stepped.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SimError {
    Model(ModelError),
    Track(TrackError),
    /// The time step exceeds the stability limit; `max_dt` [s] is the largest admissible.
    TimeStepTooLarge {
        max_dt: f64,
    },
    /// dt, start, speed or sensor height not finite / out of range.
    BadInput,
    /// A finite parameter or input of the right sign outside its plausibility envelope
    /// ([`crate::envelope`]): `field` (`"speed"` for the step input, `"min_speed"`,
    /// `"body_sensor_height"`, `"adhesion_zones.friction"`), the value and the range.
    /// A step rejected this way changes nothing.
    OutOfRange {
        field: &'static str,
        range: OutOfRange,
    },
    /// The step produced a non-finite value in state `index` (state left unchanged).
    NonFinite {
        index: usize,
    },
    /// The outputs at a finite state are not finite (an overflow in a force or power,
    /// e.g. from an absurd input load): `channel` indexes [`CHANNELS`].
    NonFiniteOutput {
        channel: usize,
    },
    /// A [`SimState`] that fails the checks of its contents ([`SimState::check`],
    /// [`Simulation::restore_state`]; nothing is changed): `field` is `"state"` (entry
    /// `index` not finite or outside [`crate::vehicle::model::state_envelope`]),
    /// `"steps"` (above [`MAX_STEPS`]), `"s"` (position not representable),
    /// `"last_inputs"` (they fail the checks of a step's inputs) or `"outputs"` (channel
    /// `index` is not finite at that state).
    BadState {
        field: &'static str,
        index: usize,
    },
    /// [`Simulation::settle`] found no quasi-static equilibrium (nothing changed).
    Equilibrium(crate::equilibrium::EquilibriumError),
    /// [`Simulation::set_contact_zone`]: the vehicle's contact is not a two-point table
    /// (a zone's sections are the vehicle's wheel on other rails: its plain track must
    /// be that wheel's table too).
    ZoneNeedsTable,
}

impl core::fmt::Display for SimError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SimError::Model(e) => write!(f, "{e}"),
            SimError::Track(e) => write!(f, "{e}"),
            SimError::TimeStepTooLarge { max_dt } => {
                write!(
                    f,
                    "time step beyond the stability limit: largest admissible dt is {max_dt:.3e} s"
                )
            }
            SimError::BadInput => {
                f.write_str("dt, start, speed or sensor height not finite or out of range")
            }
            SimError::OutOfRange { field, range } => write!(f, "`{field}` {range}"),
            SimError::NonFinite { index } => {
                write!(f, "step produced a non-finite value in state {index}")
            }
            SimError::NonFiniteOutput { channel } => {
                let name = CHANNELS.get(*channel).map_or("?", |c| c.0);
                write!(f, "output channel {name} is not finite")
            }
            SimError::BadState { field, index } => match *field {
                "state" => write!(
                    f,
                    "state to restore: entry {index} is not finite or outside its envelope"
                ),
                "outputs" => {
                    let name = CHANNELS.get(*index).map_or("?", |c| c.0);
                    write!(f, "state to restore: output channel {name} is not finite")
                }
                _ => write!(f, "state to restore: `{field}` is invalid"),
            },
            SimError::Equilibrium(e) => write!(f, "{e}"),
            SimError::ZoneNeedsTable => f.write_str(
                "a contact zone (turnout) needs the vehicle's contact as a two-point table (a real wheel profile), not a cone",
            ),
        }
    }
}

impl core::error::Error for SimError {}

impl From<StepError<TrackError>> for SimError {
    fn from(e: StepError<TrackError>) -> Self {
        match e {
            StepError::System(t) => SimError::Track(t),
            StepError::NonFinite { index } => SimError::NonFinite { index },
        }
    }
}

/// Per-step outputs (SI). Wheelsets 1…4 from the front, l/r in the direction of travel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs<T: Real> {
    /// Time [s], carbody position [m] (relative to the start), speed [m/s].
    pub t: T,
    pub s: T,
    pub v: T,
    /// Per wheel (index 2i left, 2i + 1 right of wheelset i).
    pub wheels: [model::WheelOut<T>; 8],
    /// Y/Q [1] and ΔQ/Q = (Q₀ − Q)/Q₀ [1] per wheel.
    pub yq: [T; 8],
    pub dqq: [T; 8],
    /// Per axle: ΣY [N] (+ left), lateral displacement relative to the track centreline
    /// [m], angle of attack (yaw relative to the track) [rad].
    pub sum_y: [T; 4],
    pub ws_y: [T; 4],
    pub ws_aoa: [T; 4],
    /// Carbody lateral / vertical acceleration above the front and rear bogie at the
    /// sensor height [m/s²] (relative to the track frame; the lateral includes the
    /// quasi-static unbalanced acceleration a_u).
    pub body_ay: [T; 2],
    pub body_az: [T; 2],
    /// Front bogie frame above its front-right axlebox: lateral, vertical [m/s²].
    pub bogie1_ay_fr: T,
    pub bogie1_az_fr: T,
    /// Total dissipated contact power [W] and accumulated energy [J].
    pub power_contact: T,
    pub energy_contact: T,
    /// Power fed in at the contacts by the prescribed motion [W] ([`Eval::power_input`]:
    /// forward speed, nominal spin, curve rotation, moving irregularities). Not one of
    /// the [`CHANNELS`]: in steady curving it equals `power_contact`, on a smooth
    /// tangent it closes the mechanical energy balance (tests/tests/energy_balance.rs).
    pub power_input: T,
    /// Any wheel lifted (penetration ≤ 0), any flange contact, any Y/Q above Nadal's limit.
    pub wheel_lift: bool,
    pub flange_contact: bool,
    pub nadal_exceeded: bool,
}

/// Number of output channels.
pub const N_CHANNELS: usize = 146;

/// Output channels: (name, SI unit, meaning), in the order of [`Outputs::write_channels`].
pub const CHANNELS: [(&str, &str, &str); N_CHANNELS] = [
    ("t", "s", "time"),
    ("s", "m", "carbody centre distance travelled"),
    ("v", "m/s", "speed"),
    (
        "ws1_y",
        "m",
        "wheelset 1 lateral displacement relative to the track centreline (+ left)",
    ),
    (
        "ws2_y",
        "m",
        "wheelset 2 lateral displacement relative to the track centreline (+ left)",
    ),
    (
        "ws3_y",
        "m",
        "wheelset 3 lateral displacement relative to the track centreline (+ left)",
    ),
    (
        "ws4_y",
        "m",
        "wheelset 4 lateral displacement relative to the track centreline (+ left)",
    ),
    (
        "ws1_aoa",
        "rad",
        "wheelset 1 angle of attack (yaw relative to the track, + nose left)",
    ),
    (
        "ws2_aoa",
        "rad",
        "wheelset 2 angle of attack (yaw relative to the track, + nose left)",
    ),
    (
        "ws3_aoa",
        "rad",
        "wheelset 3 angle of attack (yaw relative to the track, + nose left)",
    ),
    (
        "ws4_aoa",
        "rad",
        "wheelset 4 angle of attack (yaw relative to the track, + nose left)",
    ),
    ("w1l_q", "N", "vertical wheel-rail force Q, wheelset 1 left"),
    (
        "w1l_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 1 left",
    ),
    ("w1l_yq", "1", "derailment quotient Y/Q, wheelset 1 left"),
    (
        "w1l_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 1 left",
    ),
    (
        "w1l_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 1 left",
    ),
    (
        "w1l_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 1 left",
    ),
    (
        "w1l_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 1 left",
    ),
    (
        "w1l_flange",
        "1",
        "flange contact flag (0/1), wheelset 1 left",
    ),
    (
        "w1l_power",
        "W",
        "power dissipated at the contacts, wheelset 1 left",
    ),
    (
        "w1r_q",
        "N",
        "vertical wheel-rail force Q, wheelset 1 right",
    ),
    (
        "w1r_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 1 right",
    ),
    ("w1r_yq", "1", "derailment quotient Y/Q, wheelset 1 right"),
    (
        "w1r_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 1 right",
    ),
    (
        "w1r_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 1 right",
    ),
    (
        "w1r_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 1 right",
    ),
    (
        "w1r_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 1 right",
    ),
    (
        "w1r_flange",
        "1",
        "flange contact flag (0/1), wheelset 1 right",
    ),
    (
        "w1r_power",
        "W",
        "power dissipated at the contacts, wheelset 1 right",
    ),
    ("w2l_q", "N", "vertical wheel-rail force Q, wheelset 2 left"),
    (
        "w2l_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 2 left",
    ),
    ("w2l_yq", "1", "derailment quotient Y/Q, wheelset 2 left"),
    (
        "w2l_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 2 left",
    ),
    (
        "w2l_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 2 left",
    ),
    (
        "w2l_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 2 left",
    ),
    (
        "w2l_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 2 left",
    ),
    (
        "w2l_flange",
        "1",
        "flange contact flag (0/1), wheelset 2 left",
    ),
    (
        "w2l_power",
        "W",
        "power dissipated at the contacts, wheelset 2 left",
    ),
    (
        "w2r_q",
        "N",
        "vertical wheel-rail force Q, wheelset 2 right",
    ),
    (
        "w2r_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 2 right",
    ),
    ("w2r_yq", "1", "derailment quotient Y/Q, wheelset 2 right"),
    (
        "w2r_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 2 right",
    ),
    (
        "w2r_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 2 right",
    ),
    (
        "w2r_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 2 right",
    ),
    (
        "w2r_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 2 right",
    ),
    (
        "w2r_flange",
        "1",
        "flange contact flag (0/1), wheelset 2 right",
    ),
    (
        "w2r_power",
        "W",
        "power dissipated at the contacts, wheelset 2 right",
    ),
    ("w3l_q", "N", "vertical wheel-rail force Q, wheelset 3 left"),
    (
        "w3l_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 3 left",
    ),
    ("w3l_yq", "1", "derailment quotient Y/Q, wheelset 3 left"),
    (
        "w3l_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 3 left",
    ),
    (
        "w3l_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 3 left",
    ),
    (
        "w3l_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 3 left",
    ),
    (
        "w3l_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 3 left",
    ),
    (
        "w3l_flange",
        "1",
        "flange contact flag (0/1), wheelset 3 left",
    ),
    (
        "w3l_power",
        "W",
        "power dissipated at the contacts, wheelset 3 left",
    ),
    (
        "w3r_q",
        "N",
        "vertical wheel-rail force Q, wheelset 3 right",
    ),
    (
        "w3r_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 3 right",
    ),
    ("w3r_yq", "1", "derailment quotient Y/Q, wheelset 3 right"),
    (
        "w3r_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 3 right",
    ),
    (
        "w3r_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 3 right",
    ),
    (
        "w3r_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 3 right",
    ),
    (
        "w3r_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 3 right",
    ),
    (
        "w3r_flange",
        "1",
        "flange contact flag (0/1), wheelset 3 right",
    ),
    (
        "w3r_power",
        "W",
        "power dissipated at the contacts, wheelset 3 right",
    ),
    ("w4l_q", "N", "vertical wheel-rail force Q, wheelset 4 left"),
    (
        "w4l_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 4 left",
    ),
    ("w4l_yq", "1", "derailment quotient Y/Q, wheelset 4 left"),
    (
        "w4l_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 4 left",
    ),
    (
        "w4l_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 4 left",
    ),
    (
        "w4l_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 4 left",
    ),
    (
        "w4l_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 4 left",
    ),
    (
        "w4l_flange",
        "1",
        "flange contact flag (0/1), wheelset 4 left",
    ),
    (
        "w4l_power",
        "W",
        "power dissipated at the contacts, wheelset 4 left",
    ),
    (
        "w4r_q",
        "N",
        "vertical wheel-rail force Q, wheelset 4 right",
    ),
    (
        "w4r_y",
        "N",
        "lateral force of the wheel on the rail Y, + outward, wheelset 4 right",
    ),
    ("w4r_yq", "1", "derailment quotient Y/Q, wheelset 4 right"),
    (
        "w4r_dqq",
        "1",
        "wheel unloading (Q0 - Q)/Q0, wheelset 4 right",
    ),
    (
        "w4r_fx",
        "N",
        "longitudinal creep force on the wheel (tread + flange), wheelset 4 right",
    ),
    (
        "w4r_fy",
        "N",
        "lateral tread creep force on the wheel, wheelset 4 right",
    ),
    (
        "w4r_dy",
        "m",
        "wheel-to-rail lateral displacement towards the flange, wheelset 4 right",
    ),
    (
        "w4r_flange",
        "1",
        "flange contact flag (0/1), wheelset 4 right",
    ),
    (
        "w4r_power",
        "W",
        "power dissipated at the contacts, wheelset 4 right",
    ),
    (
        "ws1_sum_y",
        "N",
        "track-shifting force: lateral force of the rails on wheelset 1 (+ left)",
    ),
    (
        "ws2_sum_y",
        "N",
        "track-shifting force: lateral force of the rails on wheelset 2 (+ left)",
    ),
    (
        "ws3_sum_y",
        "N",
        "track-shifting force: lateral force of the rails on wheelset 3 (+ left)",
    ),
    (
        "ws4_sum_y",
        "N",
        "track-shifting force: lateral force of the rails on wheelset 4 (+ left)",
    ),
    (
        "body_ay_front",
        "m/s^2",
        "carbody lateral acceleration above the front bogie at the sensor height (incl. quasi-static a_u)",
    ),
    (
        "body_az_front",
        "m/s^2",
        "carbody vertical acceleration above the front bogie",
    ),
    (
        "body_ay_rear",
        "m/s^2",
        "carbody lateral acceleration above the rear bogie at the sensor height (incl. quasi-static a_u)",
    ),
    (
        "body_az_rear",
        "m/s^2",
        "carbody vertical acceleration above the rear bogie",
    ),
    (
        "bogie1_ay_fr",
        "m/s^2",
        "front bogie frame lateral acceleration above its front-right axlebox",
    ),
    (
        "bogie1_az_fr",
        "m/s^2",
        "front bogie frame vertical acceleration above its front-right axlebox",
    ),
    (
        "power_contact",
        "W",
        "total power dissipated at the wheel-rail contacts",
    ),
    (
        "energy_contact",
        "J",
        "energy dissipated at the wheel-rail contacts since the start",
    ),
    ("wheel_lift", "1", "any wheel lifted (0/1)"),
    ("flange_contact", "1", "any flange contact (0/1)"),
    ("nadal_exceeded", "1", "any Y/Q above Nadal's limit (0/1)"),
    // Appended (issue 15), so that the channels before keep their indices.
    (
        "w1l_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 1 left",
    ),
    (
        "w1l_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 1 left",
    ),
    (
        "w1l_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 1 left",
    ),
    (
        "w1l_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 1 left",
    ),
    (
        "w1l_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 1 left",
    ),
    (
        "w1r_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 1 right",
    ),
    (
        "w1r_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 1 right",
    ),
    (
        "w1r_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 1 right",
    ),
    (
        "w1r_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 1 right",
    ),
    (
        "w1r_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 1 right",
    ),
    (
        "w2l_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 2 left",
    ),
    (
        "w2l_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 2 left",
    ),
    (
        "w2l_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 2 left",
    ),
    (
        "w2l_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 2 left",
    ),
    (
        "w2l_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 2 left",
    ),
    (
        "w2r_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 2 right",
    ),
    (
        "w2r_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 2 right",
    ),
    (
        "w2r_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 2 right",
    ),
    (
        "w2r_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 2 right",
    ),
    (
        "w2r_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 2 right",
    ),
    (
        "w3l_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 3 left",
    ),
    (
        "w3l_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 3 left",
    ),
    (
        "w3l_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 3 left",
    ),
    (
        "w3l_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 3 left",
    ),
    (
        "w3l_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 3 left",
    ),
    (
        "w3r_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 3 right",
    ),
    (
        "w3r_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 3 right",
    ),
    (
        "w3r_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 3 right",
    ),
    (
        "w3r_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 3 right",
    ),
    (
        "w3r_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 3 right",
    ),
    (
        "w4l_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 4 left",
    ),
    (
        "w4l_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 4 left",
    ),
    (
        "w4l_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 4 left",
    ),
    (
        "w4l_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 4 left",
    ),
    (
        "w4l_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 4 left",
    ),
    (
        "w4r_contacts",
        "1",
        "contact points carrying load (0, 1, 2), wheelset 4 right",
    ),
    (
        "w4r_body",
        "1",
        "rail body under the tread point: 0 no load, 1 running rail, 2 switch rail or nose, wheelset 4 right",
    ),
    (
        "w4r_body2",
        "1",
        "rail body under the flange point (0 no load), wheelset 4 right",
    ),
    (
        "w4r_cp_wheel",
        "m",
        "tread point position on the wheel from the tape circle, + towards the flange, wheelset 4 right",
    ),
    (
        "w4r_cp_rail",
        "m",
        "tread point position on the rail from the centred tape circle, + towards the field side, wheelset 4 right",
    ),
    (
        "w1l_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 1 left",
    ),
    (
        "w1r_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 1 right",
    ),
    (
        "w2l_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 2 left",
    ),
    (
        "w2r_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 2 right",
    ),
    (
        "w3l_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 3 left",
    ),
    (
        "w3r_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 3 right",
    ),
    (
        "w4l_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 4 left",
    ),
    (
        "w4r_check_y",
        "N",
        "lateral force of a check rail on the flange back, outwards, wheelset 4 right",
    ),
];

impl<T: Real> Outputs<T> {
    /// Writes every channel, in [`CHANNELS`] order, into `out`.
    pub fn write_channels(&self, out: &mut [T; N_CHANNELS]) {
        let flag = |b: bool| if b { T::ONE } else { T::ZERO };
        let mut k = 0;
        let mut put = |v: T| {
            if let Some(o) = out.get_mut(k) {
                *o = v;
            }
            k += 1;
        };
        put(self.t);
        put(self.s);
        put(self.v);
        for i in 0..4 {
            put(self.ws_y[i]);
        }
        for i in 0..4 {
            put(self.ws_aoa[i]);
        }
        for j in 0..8 {
            let w = &self.wheels[j];
            put(w.q);
            put(w.y);
            put(self.yq[j]);
            put(self.dqq[j]);
            put(w.fx);
            put(w.fy);
            put(w.dy);
            put(flag(w.flange));
            put(w.power);
        }
        for i in 0..4 {
            put(self.sum_y[i]);
        }
        put(self.body_ay[0]);
        put(self.body_az[0]);
        put(self.body_ay[1]);
        put(self.body_az[1]);
        put(self.bogie1_ay_fr);
        put(self.bogie1_az_fr);
        put(self.power_contact);
        put(self.energy_contact);
        put(flag(self.wheel_lift));
        put(flag(self.flange_contact));
        put(flag(self.nadal_exceeded));
        for w in &self.wheels {
            put(T::from_f64(f64::from(w.contacts)));
            put(T::from_f64(f64::from(w.bodies[0])));
            put(T::from_f64(f64::from(w.bodies[1])));
            put(w.cp_wheel);
            put(w.cp_rail);
        }
        for w in &self.wheels {
            put(w.check_y);
        }
    }
}

/// The track of a simulation starting at `p.start`, its window covering the vehicle
/// (± `reach` [m] around the carbody centre, returned), the irregularities fading in
/// ahead of the leading wheelset. Shared by both models.
pub(crate) fn start_track<'z, T: Real, const W: usize>(
    p: &SimParams<'_>,
) -> Result<(Track<'z, T, W>, f64), SimError> {
    if !(p.fade_in.is_finite() && p.fade_in >= 0.0) {
        return Err(SimError::BadInput);
    }
    let front = p.vehicle.bogie_semi_spacing + p.vehicle.semi_wheelbase;
    let reach = front + 1.0;
    let mut track = Track::new_checked(&p.track, Distance::from_metres(p.start - reach))
        .map_err(SimError::Track)?;
    track.set_fade_in(
        Distance::from_metres(p.start + front),
        T::from_f64(p.fade_in),
    );
    track
        .advance(
            Distance::from_metres(p.start - reach),
            Distance::from_metres(p.start + reach),
        )
        .map_err(SimError::Track)?;
    Ok((track, reach))
}

/// Nadal's Y/Q limit (tan β − μ)/(1 + μ·tan β) for the flange angle β and friction μ.
pub(crate) fn nadal_limit(v: &VehicleParams) -> f64 {
    let mu = v.contact.friction;
    let tb = libm::tan(v.contact.profile.flange_angle());
    (tb - mu) / (1.0 + mu * tb)
}

/// Y/Q, ΔQ/Q = (Q₀ − Q)/Q₀, the flange flag and Nadal's criterion from the per-wheel
/// results in `o.wheels` (the lift flag is each model's own).
pub(crate) fn wheel_summary<T: Real>(o: &mut Outputs<T>, q0: T, nadal: T) {
    for j in 0..8 {
        let w = o.wheels[j];
        o.yq[j] = if w.q > T::ZERO { w.y / w.q } else { T::ZERO };
        o.dqq[j] = (q0 - w.q) / q0;
        o.flange_contact |= w.flange;
        o.nadal_exceeded |= w.q > T::ZERO && o.yq[j] > nadal;
    }
}

/// `dt` [s] against the stability `limit` [s], then against [`envelope::DT`] (a dt below
/// [`envelope::MIN_DT`] would round to 0 or a subnormal in f32, and t = n·dt would not
/// advance). A NaN limit (the parameters overflow k/m: implausible magnitudes) admits no
/// step: reported as a largest admissible dt of 0.
pub(crate) fn check_dt(dt: f64, limit: f64) -> Result<(), SimError> {
    if dt <= limit {
        envelope::DT
            .check(dt)
            .map_err(|range| SimError::OutOfRange { field: "dt", range })
    } else {
        Err(SimError::TimeStepTooLarge {
            max_dt: if limit.is_nan() { 0.0 } else { limit },
        })
    }
}

/// `o` if every channel is finite, else the first channel that is not.
pub(crate) fn finite_outputs<T: Real>(o: Outputs<T>) -> Result<Outputs<T>, SimError> {
    let mut ch = [T::ZERO; N_CHANNELS];
    o.write_channels(&mut ch);
    match ch.iter().position(|c| !c.is_finite()) {
        None => Ok(o),
        Some(channel) => Err(SimError::NonFiniteOutput { channel }),
    }
}

/// The plausibility envelopes of [`SimParams`] (after the finiteness and sign checks,
/// which report [`SimError::BadInput`]): `min_speed` in [`envelope::SPEED`], the sensor
/// height in [`envelope::SENSOR_HEIGHT`], each adhesion zone's μ in
/// [`envelope::FRICTION`]. Shared by both models.
pub(crate) fn params_plausible(p: &SimParams<'_>) -> Result<(), SimError> {
    let out = |field, r| SimError::OutOfRange { field, range: r };
    envelope::SPEED
        .check(p.min_speed)
        .map_err(|r| out("min_speed", r))?;
    envelope::SENSOR_HEIGHT
        .check(p.body_sensor_height)
        .map_err(|r| out("body_sensor_height", r))?;
    for z in p.adhesion_zones {
        envelope::FRICTION
            .check(z.friction)
            .map_err(|r| out("adhesion_zones.friction", r))?;
    }
    Ok(())
}

/// The speed envelope of a step (after [`inputs_valid`]): V ≤ [`envelope::MAX_SPEED`]
/// [m/s]. With it and the window check of the track advance (V·dt plus the vehicle must
/// fit the W-sample window), one step generates at most ⌈V·dt/Δx⌉ + 1 ≤ W irregularity
/// samples: the work per step is bounded whatever the input (see [`crate::envelope`]).
#[inline]
pub(crate) fn speed_plausible<T: Real>(v: T) -> Result<(), SimError> {
    // Compared in T (200 is exact in f32: the same answer as in f64), so that an f32
    // build on a single-precision FPU does not pay a soft-float conversion per step.
    if v <= T::from_f64(envelope::MAX_SPEED) {
        Ok(())
    } else {
        Err(SimError::OutOfRange {
            field: "speed",
            range: OutOfRange {
                value: v.to_f64(),
                envelope: envelope::SPEED,
            },
        })
    }
}

/// The two inputs are equal bit for bit (a `PartialEq` of floats takes −0 for +0, and an
/// evaluation need not).
fn same_bits<T: Real>(a: &Inputs<T>, b: &Inputs<T>) -> bool {
    let eq = |x: &T, y: &T| x.to_bits_u64() == y.to_bits_u64();
    let all = |x: &[T], y: &[T]| x.iter().zip(y).all(|(x, y)| eq(x, y));
    eq(&a.speed, &b.speed)
        && eq(&a.accel, &b.accel)
        && all(&a.torque, &b.torque)
        && match (&a.friction, &b.friction) {
            (Some(x), Some(y)) => all(x, y),
            (None, None) => true,
            _ => false,
        }
        && a.body_loads
            .iter()
            .zip(&b.body_loads)
            .all(|(x, y)| all(x, y))
        && a.faults == b.faults
}

/// The checks [`Simulation::step`] applies to its inputs before anything else, for a
/// caller that holds inputs over later steps (the C ABI, the FMU) and wants them
/// rejected when set: [`SimError::BadInput`] (non-finite, negative speed, friction ≤ 0,
/// faults naming missing elements) or [`SimError::OutOfRange`] (speed above
/// [`envelope::MAX_SPEED`]).
pub fn check_inputs<T: Real>(inputs: &Inputs<T>) -> Result<(), SimError> {
    if !inputs_valid(inputs) {
        return Err(SimError::BadInput);
    }
    speed_plausible(inputs.speed)
}

/// The largest step counter a [`SimState`] may carry: 2⁵³, where t = n·dt stops being
/// exact in f64 (at 1 µs per step, 285 years of simulated time). A step counter near
/// 2⁶⁴ would overflow a few steps later.
pub const MAX_STEPS: u64 = 1 << 53;

/// The input checks of a step: finite speed ≥ 0, finite acceleration, torques and body
/// loads, friction coefficients finite and > 0, faults naming existing elements.
pub(crate) fn inputs_valid<T: Real>(inputs: &Inputs<T>) -> bool {
    let friction_ok = inputs
        .friction
        .is_none_or(|m| m.iter().all(|u| u.is_finite() && *u > T::ZERO));
    inputs.speed.is_finite()
        && inputs.speed >= T::ZERO
        && inputs.accel.is_finite()
        && inputs.torque.iter().all(|t| t.is_finite())
        && inputs.body_loads.iter().flatten().all(|f| f.is_finite())
        && inputs.faults.valid()
        && friction_ok
}

/// The evolving state of a simulation as plain `Copy` data (HIL replay: store it, send it,
/// restore it into any simulation built from the same parameters). The irregularity window
/// is not part of it: the stochastic track is a deterministic function of the position,
/// so [`Simulation::restore_state`] regenerates the window bit for bit (at a cost of one
/// generated sample per Δx from the stream origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimState<T: Real> {
    pub state: [T; N],
    pub steps: u64,
    pub s: Distance,
    pub last_inputs: Inputs<T>,
}

impl<T: Real> SimState<T> {
    /// The checks of the contents that need no simulation ([`SimError::BadState`]):
    /// every state entry finite and inside its envelope
    /// ([`crate::vehicle::model::state_envelope`]), the step counter ≤ [`MAX_STEPS`], the
    /// position representable (|s| < 2e9 m), the last inputs passing [`check_inputs`].
    /// A checksum protects a stored state against accidents; this protects the
    /// simulation against a wrong-but-consistent one.
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |field, index| SimError::BadState { field, index };
        if let Some(i) = self
            .state
            .iter()
            .enumerate()
            .position(|(i, x)| !model::state_envelope(i).contains(x.to_f64()))
        {
            return Err(bad("state", i));
        }
        if self.steps > MAX_STEPS {
            return Err(bad("steps", 0));
        }
        if !Distance::representable(self.s.to_metres::<f64>()) {
            return Err(bad("s", 0));
        }
        check_inputs(&self.last_inputs).map_err(|_| bad("last_inputs", 0))
    }
}

/// A copy of everything that evolves including the irregularity window (restores without
/// regenerating it).
#[derive(Clone, Debug)]
pub struct Snapshot<T: Real, const W: usize> {
    pub state: [T; N],
    pub steps: u64,
    pub s: Distance,
    /// The inputs of the last step (what [`Simulation::outputs`] reports with).
    pub last_inputs: Inputs<T>,
    /// The track without its contact zone (the simulation keeps its own).
    track: Track<'static, T, W>,
}

/// The simulation with an irregularity window of `W` samples.
#[derive(Clone, Debug)]
pub struct Simulation<'z, T: Real, const W: usize> {
    model: Model<T>,
    track: Track<'z, T, W>,
    state: [T; N],
    rk: Rk4<T, N>,
    /// The last step's end forcing (the track seen by the vehicle) and the position it is
    /// for: the next step starts there and reuses it (see [`Rk4::step_reusing`]).
    forcing: Forcing<'z, T>,
    /// ([`NO_FORCING`]: none; not an `Option`, 8 bytes less of the f32 simulation's
    /// 16 KiB.)
    forcing_at: Distance,
    /// [`Simulation::outputs_for_next_step`] left its evaluation at the current state in
    /// the integrator's first stage, with its stiff rates ([`Rk4::kept`]); cleared by every
    /// change of the state, the position, the track's contact zone or support, and by a
    /// step. (A flag and the integrator's scratch: the f32 simulation has a 16 KiB budget.)
    primed: bool,
    dt: T,
    steps: u64,
    s0: Distance,
    s: Distance,
    reach: T,
    /// The stream parameters, to regenerate the window in [`Simulation::restore_state`].
    stream_params: crate::track::stream::StreamParams,
    sensor_zeta: T,
    nadal: T,
    last_inputs: Inputs<T>,
    /// Adhesion zones: start and end, and μ (apart: a (start, end, μ) tuple pads each
    /// f32 zone by 4 bytes, and the f32 simulation has a 16 KiB budget); `n_zones` used.
    zones: [(Distance, Distance); MAX_ZONES],
    zone_mu: [T; MAX_ZONES],
    n_zones: u8,
    /// The lowest speed [m/s] and the vehicle's own flange sin² γ (for the stability
    /// limit of a contact zone).
    min_speed: T,
    flange_sin2: T,
}

impl<'z, T: Real, const W: usize> Simulation<'z, T, W> {
    /// Validates everything and places the vehicle at rest in equilibrium at `start`.
    pub fn new_checked(p: &SimParams<'_>) -> Result<Self, SimError> {
        if !(p.dt.is_finite()
            && p.dt > 0.0
            && p.start.is_finite()
            && p.min_speed.is_finite()
            && p.min_speed >= 0.0)
            || !(p.body_sensor_height.is_finite() && p.body_sensor_height >= 0.0)
        {
            return Err(SimError::BadInput);
        }
        let model = Model::<T>::new_checked(p.vehicle).map_err(SimError::Model)?;
        let flange_sin2 = model.flange_sin2;
        if p.adhesion_zones.len() > MAX_ZONES {
            return Err(SimError::BadInput);
        }
        let mut zones = [(Distance::ZERO, Distance::ZERO, T::ZERO); MAX_ZONES];
        for (z, a) in zones.iter_mut().zip(p.adhesion_zones) {
            let ok = Distance::representable(a.start)
                && Distance::representable(a.end)
                && a.end > a.start
                && a.friction.is_finite()
                && a.friction > 0.0;
            if !ok {
                return Err(SimError::BadInput);
            }
            *z = (
                Distance::from_metres(a.start),
                Distance::from_metres(a.end),
                T::from_f64(a.friction),
            );
        }
        params_plausible(p)?;
        let limit = model.stability_limit(T::from_f64(p.min_speed)).to_f64();
        check_dt(p.dt, limit)?;
        let s0 = Distance::from_metres(p.start);
        let (track, reach) = start_track(p)?;
        Ok(Self {
            model,
            track,
            state: [T::ZERO; N],
            rk: Rk4::new(),
            forcing: Forcing::default(),
            forcing_at: NO_FORCING,
            primed: false,
            dt: T::from_f64(p.dt),
            steps: 0,
            s0,
            s: s0,
            reach: T::from_f64(reach),
            stream_params: p.track.stream,
            sensor_zeta: T::from_f64(p.body_sensor_height - p.vehicle.carbody.cg_height),
            nadal: T::from_f64(nadal_limit(p.vehicle)),
            last_inputs: Inputs::default(),
            zones: zones.map(|z| (z.0, z.1)),
            zone_mu: zones.map(|z| z.2),
            n_zones: p.adhesion_zones.len() as u8,
            min_speed: T::from_f64(p.min_speed),
            flange_sin2,
        })
    }

    /// The validated vehicle model.
    pub fn model(&self) -> &Model<T> {
        &self.model
    }
    /// The state vector (layout in [`crate::vehicle::model`]).
    pub fn state(&self) -> &[T; N] {
        &self.state
    }
    /// Overwrites the state (e.g. an initial lateral offset for a hunting test).
    pub fn set_state(&mut self, x: [T; N]) {
        self.state = x;
        self.primed = false;
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Time t = n·dt [s].
    pub fn time(&self) -> T {
        crate::solver::time_at(self.steps, self.dt)
    }
    /// Each wheelset's position relative to the carbody centre [m] (front first,
    /// positive ahead).
    pub fn wheelset_offsets(&self) -> [T; 4] {
        self.model.wheelset_offsets()
    }

    /// Carbody position [m] relative to the layout origin.
    pub fn position(&self) -> Distance {
        self.s
    }
    pub fn dt(&self) -> T {
        self.dt
    }

    /// Lets the wheels roll through `zone` (a turnout's switch or crossing panel:
    /// [`crate::contact::zone`]), or plain track everywhere again (`None`). The zone is
    /// borrowed for the simulation's life; a snapshot does not hold it. Refused, with
    /// nothing changed: a vehicle whose contact is not a two-point table
    /// ([`SimError::ZoneNeedsTable`]), and a time step beyond the stability limit with
    /// the zone's steepest contact angle ([`SimError::TimeStepTooLarge`]).
    pub fn set_contact_zone(
        &mut self,
        zone: Option<crate::contact::zone::ContactZone<'z, T>>,
    ) -> Result<(), SimError> {
        if let Some(z) = &zone {
            if !self.model.two_point {
                return Err(SimError::ZoneNeedsTable);
            }
            self.model.flange_sin2 = self.flange_sin2.max(z.max_sin2());
            // With the support profile already attached, if any (its stiffest and most
            // and least damped support; the order of the two calls must not matter).
            let limit = match self.track.support().map(|p| p.extremes()) {
                Some((max, min)) => self
                    .model
                    .stability_limit_with_support(self.min_speed, &max, &min)
                    .to_f64(),
                None => self.model.stability_limit(self.min_speed).to_f64(),
            };
            if let Err(e) = check_dt(self.dt.to_f64(), limit) {
                self.model.flange_sin2 = self.flange_sin2.max(self.zone_sin2());
                return Err(e);
            }
        } else {
            self.model.flange_sin2 = self.flange_sin2;
        }
        self.track.set_contact_zone(zone);
        self.forcing_at = NO_FORCING;
        self.primed = false;
        Ok(())
    }

    /// Scales the rail support along the track by `profile` (a turnout's bearers, a
    /// bridge transition: [`crate::track::support`]), or the vehicle's support
    /// everywhere again (`None`). Borrowed for the simulation's life like a contact zone;
    /// a snapshot does not hold it. Refused, with nothing changed: a time step beyond the
    /// stability limit with the profile's stiffest and its most or least damped support
    /// ([`SimError::TimeStepTooLarge`]).
    pub fn set_track_support(
        &mut self,
        profile: Option<crate::track::support::SupportProfile<'z, T>>,
    ) -> Result<(), SimError> {
        if let Some(p) = &profile {
            let (max, min) = p.extremes();
            let limit = self
                .model
                .stability_limit_with_support(self.min_speed, &max, &min);
            check_dt(self.dt.to_f64(), limit.to_f64())?;
        }
        self.track.set_support(profile);
        self.forcing_at = NO_FORCING;
        self.primed = false;
        Ok(())
    }

    /// The track's rail support profile, if any.
    pub fn track_support(&self) -> Option<&crate::track::support::SupportProfile<'z, T>> {
        self.track.support()
    }

    /// The sin² γ of the zone already set (0 without one).
    fn zone_sin2(&self) -> T {
        self.track.contact_zone().map_or(T::ZERO, |z| z.max_sin2())
    }

    /// The contact zone the simulation runs through, if any.
    pub fn contact_zone(&self) -> Option<&crate::contact::zone::ContactZone<'z, T>> {
        self.track.contact_zone()
    }

    /// One fixed step with `inputs` held over it. Rejected, with nothing changed:
    /// invalid inputs ([`SimError::BadInput`]), a speed above
    /// [`crate::envelope::MAX_SPEED`] = 200 m/s ([`SimError::OutOfRange`]), a travel V·dt
    /// that does not fit the irregularity window with the vehicle (`WindowTooShort`).
    pub fn step(&mut self, inputs: &Inputs<T>) -> Result<(), SimError> {
        check_inputs(inputs)?;
        let v = inputs.speed;
        let ds = Distance::from_metres(v * self.dt);
        let rear = self.s.saturating_sub(Distance::from_metres(self.reach));
        let front = self
            .s
            .saturating_add(ds)
            .saturating_add(Distance::from_metres(self.reach));
        self.track.advance(rear, front).map_err(SimError::Track)?;
        let mut inputs = *inputs;
        if inputs.friction.is_none() && self.n_zones > 0 {
            inputs.friction = Some(self.zone_friction());
        }
        let sys = Stepping {
            model: &self.model,
            track: &self.track,
            s0: self.s,
            inputs,
        };
        let t = self.time();
        let reuse = self.forcing_at == self.s && self.s != NO_FORCING;
        // The outputs' evaluation at this state is the first stage if the inputs are the
        // ones it was made with, bit for bit (the outputs read the last step's inputs).
        let first = match self.rk.kept::<{ model::RATES }>() {
            Some(rates) if self.primed && same_bits(&inputs, &self.last_inputs) => {
                let mut d = crate::stiff::Diagonal::new();
                model::push_stiff(&mut d, &model::StiffRates::from_array(rates));
                Some(d)
            }
            _ => None,
        };
        // Invalid until the step succeeds (on failure the buffer is unspecified).
        self.forcing_at = NO_FORCING;
        self.primed = false;
        self.rk.step_reusing(
            &sys,
            t,
            self.dt,
            &mut self.state,
            &mut self.forcing,
            reuse,
            first,
        )?;
        self.steps += 1;
        self.s = self.s.saturating_add(ds);
        self.forcing_at = self.s;
        self.last_inputs = inputs;
        Ok(())
    }

    /// Places the vehicle in its quasi-static equilibrium on the track at the current
    /// position under `inputs` (speed, friction, torques, loads): every body at rest in
    /// its track-following frame, every acceleration zero, each wheelset at its steady
    /// spin ([`crate::equilibrium`]). In a constant curve this is the steady state, so a
    /// run started from it has no start-up transient; on tangent it leaves state zero
    /// bit for bit. In a contact zone of an asymmetric wheel–rail pair, where the solve
    /// from the current state fails, it is solved once more from the zone's rolling line
    /// (at most twice the work). Bounded work, no allocation; `work` holds the Jacobian.
    /// On error nothing changes.
    pub fn settle(
        &mut self,
        inputs: &Inputs<T>,
        settings: &crate::equilibrium::Settings,
        work: &mut crate::equilibrium::Workspace<T>,
    ) -> Result<crate::equilibrium::Report, SimError> {
        check_inputs(inputs)?;
        let mut inputs = *inputs;
        if inputs.friction.is_none() && self.n_zones > 0 {
            inputs.friction = Some(self.zone_friction());
        }
        let f = self
            .model
            .forcing(&self.track, self.s)
            .map_err(SimError::Track)?;
        let mut x = self.state;
        let report =
            match crate::equilibrium::solve(&self.model, &f, &inputs, &mut x, settings, work) {
                Ok(r) => r,
                // An asymmetric pair's equilibrium may be out of the Newton solve's reach from
                // the state given: solved again from its rolling line. The same equations
                // from a nearer guess; where the first solve converges this is never tried.
                Err(e) => {
                    let Some(start) = self.rolling_line_start() else {
                        return Err(SimError::Equilibrium(e));
                    };
                    x = start;
                    crate::equilibrium::solve(&self.model, &f, &inputs, &mut x, settings, work)
                        .map_err(SimError::Equilibrium)?
                }
            };
        self.state = x;
        self.primed = false;
        self.last_inputs = inputs;
        self.forcing_at = NO_FORCING;
        Ok(report)
    }

    /// The state with every body moved across to the rolling line of the contact zone's
    /// section under the leading wheelset (a zone whose wheels roll on equal radii off
    /// the centre: [`crate::contact::zone::ContactZone::rolling_line`]); `None` without
    /// one.
    fn rolling_line_start(&self) -> Option<[T; N]> {
        use crate::vehicle::model::{CARBODY, bogie, wheelset};
        let lead = self
            .s
            .saturating_add(Distance::from_metres(self.model.wheelset_offsets()[0]));
        let y0 = self.track.contact_zone()?.rolling_line(lead)?;
        let mut x = self.state;
        for i in [
            CARBODY,
            bogie(0),
            bogie(1),
            wheelset(0),
            wheelset(1),
            wheelset(2),
            wheelset(3),
        ] {
            x[i] += y0;
        }
        Some(x)
    }

    /// Friction per wheel from the adhesion zones at the current position (a wheel
    /// outside every zone keeps the vehicle's parameter).
    fn zone_friction(&self) -> [T; 8] {
        let mut mu = [self.model.friction(); 8];
        let offsets = self.model.wheelset_offsets();
        for (i, x) in offsets.iter().enumerate() {
            let s = self.s.saturating_add(Distance::from_metres(*x));
            let n = (self.n_zones as usize).min(MAX_ZONES);
            for (&(a, b), &m) in self.zones[..n].iter().zip(&self.zone_mu[..n]) {
                if s >= a && s < b {
                    mu[2 * i] = m;
                    mu[2 * i + 1] = m;
                }
            }
        }
        mu
    }

    /// One step at the speed of `profile` at the current position (dV/dt = V·dV/ds enters
    /// the spin equations); torque and friction from `inputs`.
    pub fn step_profile(
        &mut self,
        profile: &crate::speed::SpeedProfile<T>,
        inputs: &Inputs<T>,
    ) -> Result<(), SimError> {
        let (v, dvds) = profile.at(self.s);
        let inp = Inputs {
            speed: v,
            accel: v * dvds,
            ..*inputs
        };
        self.step(&inp)
    }

    /// Outputs at the current state (one extra derivative evaluation).
    pub fn outputs(&self) -> Result<Outputs<T>, SimError> {
        let mut dx = [T::ZERO; N];
        self.outputs_with(&mut dx).map(|(o, _)| o)
    }

    /// [`Simulation::outputs`], keeping its derivative evaluation for the next step: if
    /// that step has the same inputs as the last one (bit for bit) and nothing changed
    /// the state, the zone or the support in between, it is the step's first stage, and
    /// the step costs three evaluations instead of four, with the same result. A rig or
    /// a run reading the outputs after every step pays four evaluations a step instead
    /// of five.
    pub fn outputs_for_next_step(&mut self) -> Result<Outputs<T>, SimError> {
        self.primed = false;
        let mut dx = [T::ZERO; N];
        let (o, rates) = self.outputs_with(&mut dx)?;
        if let Some((first, kept)) = self.rk.first_stage_mut::<{ model::RATES }>() {
            *first = dx;
            *kept = rates.to_array();
            self.primed = true;
        }
        Ok(o)
    }

    /// The outputs, the derivative `dx` (zeros on entry) and the stiff rates at the
    /// current state.
    fn outputs_with(
        &self,
        dx: &mut [T; N],
    ) -> Result<(Outputs<T>, model::StiffRates<T>), SimError> {
        let mut e = Eval::default();
        let rates = self
            .model
            .evaluate_rates(
                &self.track,
                self.s,
                &self.last_inputs,
                &self.state,
                dx,
                Some(&mut e),
            )
            .map_err(SimError::Track)?;
        let x = &self.state;
        let q0 = self.model.static_wheel_load();
        let mut o = Outputs {
            t: self.time(),
            s: self.s.metres_since(self.s0),
            v: self.last_inputs.speed,
            wheels: e.wheels,
            power_contact: e.power,
            energy_contact: x[model::ENERGY],
            power_input: e.power_input,
            sum_y: e.axle_sum_y,
            ..Outputs::default()
        };
        wheel_summary(&mut o, q0, self.nadal);
        o.wheel_lift = e.wheels.iter().any(|w| w.penetration <= T::ZERO);
        for i in 0..4 {
            let b = model::wheelset(i);
            o.ws_y[i] = x[b];
            o.ws_aoa[i] = x[b + 3];
        }
        // Carbody point (±x_b, 0, ζ): a_y = ÿ + ξψ̈ − ζφ̈ (+ a_u), a_z = z̈ − ξθ̈.
        let c = model::CARBODY;
        // (The model's bogie positions ±x_b, its wheelset's ±a and axlebox spacing d_p.)
        for (k, xi) in self.model.x_b.into_iter().enumerate() {
            o.body_ay[k] = dx[c + 5] + xi * dx[c + 9] - self.sensor_zeta * dx[c + 7];
            o.body_az[k] = dx[c + 6] - xi * dx[c + 8];
        }
        let gp = self.track.layout.at(self.s);
        let a_u = self.last_inputs.speed * self.last_inputs.speed * gp.curvature * gp.cant.cos()
            - T::from_f64(model::G) * gp.cant.sin();
        o.body_ay[0] += a_u;
        o.body_ay[1] += a_u;
        // Front bogie frame above the front-right axlebox (ξ = a, η = −d_p, ζ = 0).
        let b = model::bogie(0);
        let (a, dp) = (self.model.x_wb[0], self.model.dp);
        o.bogie1_ay_fr = dx[b + 5] + a * dx[b + 9];
        o.bogie1_az_fr = dx[b + 6] - a * dx[b + 8] - dp * dx[b + 7];
        Ok((finite_outputs(o)?, rates))
    }

    /// The state derivative at the current state with `inputs` (for linearisation and
    /// tests): one evaluation, nothing advanced.
    pub fn derivative(&self, inputs: &Inputs<T>) -> Result<[T; N], SimError> {
        let mut dx = [T::ZERO; N];
        self.model
            .evaluate(&self.track, self.s, inputs, &self.state, &mut dx, None)
            .map_err(SimError::Track)?;
        Ok(dx)
    }

    /// Everything needed to continue bit-identically.
    pub fn snapshot(&self) -> Snapshot<T, W> {
        Snapshot {
            state: self.state,
            steps: self.steps,
            s: self.s,
            last_inputs: self.last_inputs,
            track: self.track.without_zone(),
        }
    }

    /// The evolving state as `Copy` data (see [`SimState`]).
    pub fn save_state(&self) -> SimState<T> {
        SimState {
            state: self.state,
            steps: self.steps,
            s: self.s,
            last_inputs: self.last_inputs,
        }
    }

    /// Restores a [`SimState`] saved from a simulation with the same parameters: the state
    /// and counters are copied and the irregularity window regenerated at its position.
    ///
    /// Validated first, and on any error nothing changes: the contents
    /// ([`SimState::check`]: envelopes, finiteness, counter ranges, the last inputs),
    /// the position (the window must be regenerable there: [`SimError::Track`]), and
    /// the outputs at the restored state, which must all be finite
    /// ([`SimError::BadState`] with `field` `"outputs"`) — so that a state that passes
    /// can be stepped and read.
    pub fn restore_state(&mut self, st: &SimState<T>) -> Result<(), SimError> {
        st.check()?;
        let rear = st.s.saturating_sub(Distance::from_metres(self.reach));
        let front = st.s.saturating_add(Distance::from_metres(self.reach));
        let mut stream =
            crate::track::stream::IrregularityStream::new_checked(&self.stream_params, rear)
                .map_err(|e| SimError::Track(e.into()))?;
        stream
            .advance(rear, front)
            .map_err(|e| SimError::Track(e.into()))?;
        // Commit (only the stream of the track changes), then read the outputs there;
        // undo if they are not finite.
        let before = (self.save_state(), self.forcing_at);
        let old_stream = core::mem::replace(&mut self.track.stream, stream);
        self.put_state(st);
        self.forcing_at = NO_FORCING;
        if let Err(e) = self.outputs() {
            self.track.stream = old_stream;
            self.put_state(&before.0);
            self.forcing_at = before.1;
            return Err(match e {
                SimError::NonFiniteOutput { channel } => SimError::BadState {
                    field: "outputs",
                    index: channel,
                },
                e => e,
            });
        }
        Ok(())
    }

    fn put_state(&mut self, st: &SimState<T>) {
        self.primed = false;
        self.state = st.state;
        self.steps = st.steps;
        self.s = st.s;
        self.last_inputs = st.last_inputs;
    }

    /// Restores a snapshot taken from this simulation.
    pub fn restore(&mut self, snap: &Snapshot<T, W>) {
        self.primed = false;
        self.state = snap.state;
        self.steps = snap.steps;
        self.s = snap.s;
        self.last_inputs = snap.last_inputs;
        let (zone, support) = (
            self.track.contact_zone().copied(),
            self.track.support().copied(),
        );
        self.track = snap.track.clone();
        self.track.set_contact_zone(zone);
        self.track.set_support(support);
        self.forcing_at = NO_FORCING;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::params::VehicleParams;

    fn sim() -> (Simulation<'static, f64, 128>, Inputs<f64>) {
        let mut v = VehicleParams::manchester();
        v.track.mass = [0.0, 0.0];
        crate::selftest::full_on_fra::<f64>(&v, 6, 3, 2e-3, &[]).unwrap()
    }

    /// The evaluation [`Simulation::outputs_for_next_step`] keeps is the next step's
    /// first stage exactly when the inputs are the same bits: spoiling the kept stage
    /// changes that step's result, and does not where the inputs changed (there the
    /// step evaluates its own). The bit-identity with plain steps is in
    /// tests/tests/first_stage.rs.
    #[test]
    fn the_kept_evaluation_is_the_first_stage_when_the_inputs_are_the_same() {
        let (mut a, inp) = sim();
        for _ in 0..20 {
            a.step(&inp).unwrap();
        }
        let mut torque = inp;
        torque.torque[1] = -0.0;
        for (next, used) in [(inp, true), (torque, false)] {
            let (mut kept, mut spoilt) = (a.clone(), a.clone());
            kept.outputs_for_next_step().unwrap();
            spoilt.outputs_for_next_step().unwrap();
            spoilt.rk.first_stage_mut::<4>().unwrap().0[model::wheelset(0)] += 1.0;
            kept.step(&next).unwrap();
            spoilt.step(&next).unwrap();
            let same = kept.state().map(f64::to_bits) == spoilt.state().map(f64::to_bits);
            assert_eq!(same, !used, "inputs {:?}", next.torque);
        }
        // Kept, then invalidated by a change of state: the step evaluates its own.
        let mut spoilt = a.clone();
        spoilt.outputs_for_next_step().unwrap();
        spoilt.rk.first_stage_mut::<4>().unwrap().0[model::wheelset(0)] += 1.0;
        spoilt.set_state(*a.state());
        a.step(&inp).unwrap();
        spoilt.step(&inp).unwrap();
        assert_eq!(
            a.state().map(f64::to_bits),
            spoilt.state().map(f64::to_bits)
        );
    }

    /// The rate a table's massless lateral rail is named stiff with is its balance's
    /// ∂ẏ_r/∂y_r, or somewhat above it: against a central difference of the model's own
    /// ẏ_r (ε = 1 µm), on its tread alone −59.7 against −59.6 1/s, and on a wheel pressed
    /// onto its flange (6.5 mm: both points in contact) −1 093 against −890 1/s. There
    /// each point's pad compliance is counted as if it carried the pad alone (the two
    /// share it: the true stiffness is lower). A named rate at or above the true one is
    /// what ETDRK4 needs (stable for true/named within 0…2, `crate::stiff`): the test
    /// asserts 0.5 < true/named ≤ 1.
    #[test]
    fn a_table_rail_is_named_with_its_balance_rate() {
        let (mut a, inp) = sim();
        for _ in 0..20 {
            a.step(&inp).unwrap();
        }
        let mut x = *a.state();
        x[model::wheelset(0)] += 0.0065;
        let eval = |x: &[f64; N]| {
            let mut dx = [0.0; N];
            let r = a
                .model
                .evaluate_rates(&a.track, a.s, &inp, x, &mut dx, None)
                .unwrap();
            (dx, r)
        };
        let (_, rates) = eval(&x);
        let eps = 1e-6;
        for j in [0usize, 1] {
            let (mut up, mut down) = (x, x);
            up[model::rail(j)] += eps;
            down[model::rail(j)] -= eps;
            let fd = (eval(&up).0[model::rail(j)] - eval(&down).0[model::rail(j)]) / (2.0 * eps);
            let named = rates.rail[j];
            extern crate std;
            std::eprintln!("wheel {j}: named {named:.1} 1/s, difference {fd:.1} 1/s");
            assert!(
                fd / named > 0.5 && fd / named <= 1.0,
                "wheel {j}: {named} {fd}"
            );
        }
    }
}
