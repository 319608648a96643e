//! # railsim-fmu: an FMI 2.0 co-simulation FMU
//!
//! The shared library inside the FMUs that `railsim fmu SCENARIO -o NAME.fmu` writes. It
//! is generic: the scenario is the parameter blob `resources/params.bin`
//! ([`railsim_kernel::blob`]), read at `fmi2Instantiate`, whose checksum is the FMU's
//! GUID. The simulation is the f64 kernel with the harness's window.
//!
//! * Variables ([`inputs`], [`outputs`], [`parameters`]): the inputs of
//!   `railsim_kernel::vehicle::model::Inputs` (speed, acceleration, torque per wheelset,
//!   friction per wheel — all 0 means the vehicle's friction and the adhesion zones —
//!   external loads on carbody and bogie frames), every output channel by its kernel name
//!   and unit, and the fixed parameters `dt`, `seed`, `vehicle_friction` (settable only
//!   before `fmi2ExitInitializationMode`, which rebuilds the simulation when one changed;
//!   afterwards setting one is `fmi2Error` and changes nothing).
//! * Inputs are checked one by one when set (finite, speed 0–200 m/s, friction ≥ 0) and
//!   as a set at `fmi2DoStep` (the eight friction inputs all 0 — the vehicle's — or all
//!   > 0; then the kernel's `check_inputs`), so a tool may set them in any order.
//! * The string parameter `zone` (fixed, default empty: none) names a contact zone CSV
//!   (a turnout panel as `railsim turnout` writes it, [`zone`]), absolute or relative to
//!   the FMU's `resources` directory. It is read and validated when set (an unreadable
//!   or invalid file is `fmi2Error` with the reason logged, and the value stays as it
//!   was) and attached at `fmi2ExitInitializationMode` (refused there, with the reason,
//!   for a vehicle on a cone or a `dt` beyond the stability limit with the zone's
//!   steepest contact angle). The vehicle's contact table is the blob's: build the FMU
//!   from a scenario whose vehicle runs on the zone's plain table.
//! * The string parameter `support` (fixed, default empty: none) names a track support
//!   profile CSV ([`support`]: factors on the vehicle's rail support stiffness and
//!   damping along the track), absolute or relative to the `resources` directory. Like
//!   `zone` it is read and validated when set (an unreadable or invalid file is
//!   `fmi2Error` with the reason, naming the line and field, and the value stays as it
//!   was) and attached at `fmi2ExitInitializationMode` (refused there, with the reason,
//!   for a `dt` beyond the stability limit with the profile's stiffest support).
//! * `fmi2ExitInitializationMode` places the vehicle in its quasi-static equilibrium at
//!   the start under the inputs set by then (`Simulation::settle`), as `railsim run` does
//!   before its first step: a co-simulation that starts in a curve starts steady; one
//!   whose equilibrium is not found fails there with the reason.
//! * `fmi2DoStep` advances an integer number of fixed steps and rejects a communication
//!   step that is not a multiple of dt (within 1e-6·dt + 1e-12·t), or a communication
//!   point that is not the FMU's current time.
//! * `fmi2GetFMUstate`/`fmi2SetFMUstate` copy the whole simulation (bit-identical
//!   continuation). Serialised states use the C ABI's snapshot envelope: magic, version,
//!   size, parameter fingerprint (the checksum of the blob of the instance's parameters,
//!   FMU parameters applied), FNV-1a checksum, then the kernel's `SimState` and the held
//!   inputs as 64-bit words. Deserialising checks all of it, the held inputs as
//!   `fmi2SetReal` would, and the state through `Simulation::restore_state` (the
//!   kernel's content validation), regenerating the irregularity window.
//!
//! This is a host artefact: it uses std and the heap. Unsafe code is confined to the
//! C boundary; each block says why it holds.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]
#![allow(non_snake_case, non_camel_case_types, non_upper_case_globals)]

use railsim_kernel::Distance;
use railsim_kernel::blob::{self, DecodedParams};
use railsim_kernel::equilibrium::{Settings, Workspace};
use railsim_kernel::sim::{CHANNELS, N_CHANNELS, SimState, Simulation, check_inputs};
use railsim_kernel::vehicle::model::{Faults, Inputs, N};
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};

pub mod support;
pub mod zone;

/// Irregularity window [samples] (as the harness, so results equal `railsim run`).
pub const WINDOW: usize = 128;
/// The library's FMI model identifier (file `binaries/<platform>/railsim_fmu.so`).
pub const MODEL_IDENTIFIER: &str = "railsim_fmu";
/// Parameter blob inside the FMU.
pub const BLOB_RESOURCE: &str = "params.bin";
/// Start values of the inputs (value references 0…28, f64 little-endian each): an FMU
/// starts from the start values of its model description, which the library cannot read.
pub const START_RESOURCE: &str = "inputs.bin";
/// The contact zone an FMU was packaged with (`railsim fmu` of a scenario with a
/// turnout: its panels as one zone CSV, at the scenario's positions), if any: the `zone`
/// parameter's start value, read at instantiation and at `fmi2Reset`.
pub const ZONE_RESOURCE: &str = "zone.csv";
/// The track support profile an FMU was packaged with (`railsim fmu` of a scenario with
/// `[[track.support]]`, at the scenario's positions), if any: the `support` parameter's
/// start value, read at instantiation and at `fmi2Reset`.
pub const SUPPORT_RESOURCE: &str = "support.csv";

/// A model variable: name, value reference, unit, description.
#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub unit: &'static str,
    pub description: String,
}

/// Value reference of the first output; output i is `OUTPUT_VR0 + i` (CHANNELS order).
pub const OUTPUT_VR0: u32 = 100;
/// Real parameters: dt, vehicle_friction.
pub const VR_DT: u32 = 1000;
pub const VR_FRICTION: u32 = 1001;
/// Integer parameter: seed.
pub const VR_SEED: u32 = 0;
/// String parameter: zone (a contact zone CSV; empty: none).
pub const VR_ZONE: u32 = 0;
/// String parameter: support (a track support profile CSV; empty: none).
pub const VR_SUPPORT: u32 = 1;
const N_INPUTS: u32 = 29;

/// The inputs, value references 0…28.
pub fn inputs() -> Vec<Var> {
    let mut v = Vec::new();
    let mut push = |name: String, unit, description: String| {
        let vr = v.len() as u32;
        v.push(Var {
            name,
            vr,
            unit,
            description,
        })
    };
    push("speed".into(), "m/s", "vehicle speed (>= 0)".into());
    push("accel".into(), "m/s^2", "dV/dt".into());
    for i in 1..=4 {
        push(
            format!("torque_ws{i}"),
            "N.m",
            format!("traction (+) / braking (-) torque on wheelset {i}"),
        );
    }
    for i in 1..=4 {
        for s in ["l", "r"] {
            push(
                format!("friction_w{i}{s}"),
                "1",
                format!(
                    "coefficient of friction at wheel {i}{s} (all 0 = the vehicle's and the adhesion zones)"
                ),
            );
        }
    }
    for body in ["carbody", "bogie1", "bogie2"] {
        for (q, unit, what) in [
            ("fy", "N", "lateral force"),
            ("fz", "N", "vertical force"),
            ("mx", "N.m", "roll moment"),
            ("my", "N.m", "pitch moment"),
            ("mz", "N.m", "yaw moment"),
        ] {
            push(
                format!("{body}_{q}"),
                unit,
                format!("external {what} on the {body} (track-following body frame)"),
            );
        }
    }
    debug_assert_eq!(v.len() as u32, N_INPUTS);
    v
}

/// Start values of the inputs: `speed`, everything else 0.
pub fn start_values(speed: f64) -> [f64; N_INPUTS as usize] {
    let mut s = [0.0; N_INPUTS as usize];
    s[0] = speed;
    s
}

/// The outputs: every kernel channel, value reference `OUTPUT_VR0 + index`.
pub fn outputs() -> Vec<Var> {
    CHANNELS
        .iter()
        .enumerate()
        .map(|(i, c)| Var {
            name: c.0.into(),
            vr: OUTPUT_VR0 + i as u32,
            unit: c.1,
            description: c.2.into(),
        })
        .collect()
}

/// Real parameters (fixed): (var, start value from the blob).
pub fn parameters(p: &DecodedParams) -> Vec<(Var, f64)> {
    vec![
        (
            Var {
                name: "dt".into(),
                vr: VR_DT,
                unit: "s",
                description: "fixed time step (the communication step must be a multiple)".into(),
            },
            p.dt,
        ),
        (
            Var {
                name: "vehicle_friction".into(),
                vr: VR_FRICTION,
                unit: "1",
                description: "coefficient of friction of the vehicle outside adhesion zones".into(),
            },
            p.vehicle.contact.friction,
        ),
    ]
}

/// The FMU's GUID for a blob.
pub fn guid(blob_bytes: &[u8]) -> String {
    format!("{{railsim-{:016x}}}", blob::checksum(blob_bytes))
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `modelDescription.xml` for `blob_bytes`; `speed` is the start value of the speed
/// input [m/s], the default experiment runs to `stop_time` [s] in steps of `step` [s].
pub fn model_description(
    model_name: &str,
    blob_bytes: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
) -> Result<String, blob::BlobError> {
    model_description_with(model_name, blob_bytes, speed, stop_time, step, false)
}

/// [`model_description`]; `with_zone`: the FMU carries [`ZONE_RESOURCE`], the `zone`
/// parameter's start value.
pub fn model_description_with(
    model_name: &str,
    blob_bytes: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
    with_zone: bool,
) -> Result<String, blob::BlobError> {
    let packed = Packed {
        zone: with_zone,
        support: false,
    };
    model_description_packed(model_name, blob_bytes, speed, stop_time, step, packed)
}

/// Which optional resources an FMU carries (their parameters' start values).
#[derive(Clone, Copy, Debug, Default)]
pub struct Packed {
    /// [`ZONE_RESOURCE`]: the `zone` parameter's start value.
    pub zone: bool,
    /// [`SUPPORT_RESOURCE`]: the `support` parameter's start value.
    pub support: bool,
}

/// [`model_description`] of an FMU carrying the resources `packed`.
pub fn model_description_packed(
    model_name: &str,
    blob_bytes: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
    packed: Packed,
) -> Result<String, blob::BlobError> {
    use std::fmt::Write;
    let p = blob::decode(blob_bytes)?;
    let (ins, outs, pars) = (inputs(), outputs(), parameters(&p));
    let mut units: Vec<&str> = ins
        .iter()
        .chain(&outs)
        .map(|v| v.unit)
        .chain(pars.iter().map(|p| p.0.unit))
        .collect();
    units.sort();
    units.dedup();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="railsim rail vehicle-track dynamics (f64 kernel), parameters from resources/{BLOB_RESOURCE}" generationTool="railsim {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        xml_escape(model_name),
        guid(blob_bytes),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>"#
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &units {
        let _ = writeln!(x, r#"    <Unit name="{}"/>"#, xml_escape(u));
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{stop_time:?}" stepSize="{step:?}"/>"#
    );
    let _ = writeln!(x, "  <ModelVariables>");
    let mut index = 0usize;
    let mut output_index = Vec::new();
    for v in &ins {
        index += 1;
        let start = start_values(speed)[v.vr as usize];
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="input" variability="continuous"><Real start="{start:?}" unit="{}"/></ScalarVariable>"#,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            xml_escape(v.unit)
        );
    }
    for v in &outs {
        index += 1;
        output_index.push(index);
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="output" variability="continuous" initial="calculated"><Real unit="{}"/></ScalarVariable>"#,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            xml_escape(v.unit)
        );
    }
    for (v, start) in &pars {
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="parameter" variability="fixed" initial="exact"><Real start="{start:?}" unit="{}"/></ScalarVariable>"#,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            xml_escape(v.unit)
        );
    }
    let _ = writeln!(
        x,
        r#"    <ScalarVariable name="seed" valueReference="{VR_SEED}" description="seed of the stochastic irregularities (low 31 bits; -1 = the scenario's)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>"#
    );
    let _ = writeln!(
        x,
        r#"    <ScalarVariable name="zone" valueReference="{VR_ZONE}" description="contact zone (turnout panel) CSV written by railsim turnout, absolute or relative to the FMU's resources directory; empty: none. The vehicle must run on the zone's plain table" causality="parameter" variability="fixed" initial="exact"><String start="{}"/></ScalarVariable>"#,
        if packed.zone { ZONE_RESOURCE } else { "" }
    );
    let _ = writeln!(
        x,
        r#"    <ScalarVariable name="support" valueReference="{VR_SUPPORT}" description="track support profile CSV (s,left_ky,left_cy,left_kz,left_cz,right_ky,right_cy,right_kz,right_cz: factors on the vehicle's rail support along the track), absolute or relative to the FMU's resources directory; empty: none" causality="parameter" variability="fixed" initial="exact"><String start="{}"/></ScalarVariable>"#,
        if packed.support { SUPPORT_RESOURCE } else { "" }
    );
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for i in &output_index {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for i in &output_index {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    Ok(x)
}

// ---------------------------------------------------------------------------------------
// The FMI functions

pub type fmi2Status = c_int;
pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
type fmi2Component = *mut c_void;
type fmi2FMUstate = *mut c_void;
type fmi2Boolean = c_int;
type fmi2ValueReference = c_uint;
const FMI2_COSIMULATION: c_int = 1;

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    component_environment: *mut c_void,
}

#[derive(Clone)]
struct State {
    sim: Simulation<'static, f64, WINDOW>,
    inputs: Inputs<f64>,
    friction: [f64; 8],
}

impl State {
    /// Input `vr` (0…28).
    fn input(&self, vr: u32) -> f64 {
        let i = &self.inputs;
        match vr {
            0 => i.speed,
            1 => i.accel,
            2..=5 => i.torque[vr as usize - 2],
            6..=13 => self.friction[vr as usize - 6],
            14..=28 => i.body_loads[(vr as usize - 14) / 5][(vr as usize - 14) % 5],
            _ => 0.0,
        }
    }
    /// Sets input `vr` (0…28) to a finite `x`, checked on its own; the set is checked
    /// at `fmi2DoStep` ([`State::inputs_ok`]).
    fn set_input(&mut self, vr: u32, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("value reference {vr}: {x} is not finite"));
        }
        let i = &mut self.inputs;
        match vr {
            0 if (0.0..=railsim_kernel::envelope::MAX_SPEED).contains(&x) => i.speed = x,
            0 => return Err("speed must be in 0..=200 m/s".into()),
            1 => i.accel = x,
            2..=5 => i.torque[vr as usize - 2] = x,
            6..=13 if x >= 0.0 => {
                self.friction[vr as usize - 6] = x;
                let f = self.friction;
                i.friction = if f.iter().all(|u| *u == 0.0) {
                    None
                } else {
                    Some(f)
                };
            }
            6..=13 => return Err("friction must be >= 0".into()),
            14..=28 => i.body_loads[(vr as usize - 14) / 5][(vr as usize - 14) % 5] = x,
            _ => return Err(format!("Real value reference {vr} is not an input")),
        }
        Ok(())
    }
    /// The inputs as a set, before a step: the eight friction inputs all 0 (the
    /// vehicle's and the zones) or all > 0, and the kernel's checks of a step's inputs.
    fn inputs_ok(&self) -> Result<(), String> {
        let f = self.friction;
        if f.iter().any(|u| *u != 0.0) && f.iter().any(|u| *u <= 0.0) {
            return Err(format!(
                "friction inputs {f:?}: all 0 (the vehicle's) or all > 0"
            ));
        }
        check_inputs(&self.inputs).map_err(|e| format!("inputs: {e}"))
    }
}

/// The parameter fingerprint of serialised FMU states: the checksum of the blob of `p`
/// (the FMU's blob with the FMU parameters applied), with a contact zone's hash folded
/// in (FNV-1a) when the instance has one, and then a support profile's (after the byte
/// `S`), so that a state of the instance with a zone or a profile does not restore into
/// one without it, or with another.
fn fingerprint(
    p: &DecodedParams,
    z: Option<&zone::ZoneData>,
    s: Option<&support::SupportData>,
) -> Result<u64, String> {
    let mut b = vec![0u8; blob::MAX_LEN];
    let n = blob::encode(&p.params(), &mut b).map_err(|e| e.to_string())?;
    let sum = blob::checksum(b.get(..n).unwrap_or(&[]));
    let fold = |h: u64, bytes: &[u8]| {
        bytes.iter().fold(h, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let sum = match z {
        None => sum,
        Some(z) => fold(sum, &z.hash.to_le_bytes()),
    };
    Ok(match s {
        None => sum,
        Some(s) => fold(fold(sum, b"S"), &s.hash.to_le_bytes()),
    })
}

struct Instance {
    name: CString,
    resources: std::path::PathBuf,
    logger: Option<Logger>,
    env: *mut c_void,
    /// The blob's parameters with the FMU parameters applied.
    params: DecodedParams,
    original: DecodedParams,
    seed: i32,
    dirty: bool,
    /// After `fmi2ExitInitializationMode`: the fixed parameters are locked.
    initialized: bool,
    /// [`fingerprint`] of `params` (and the zone) as built.
    fingerprint: u64,
    /// The `zone` parameter as set, and its data (read when set, attached at build).
    zone_path: CString,
    zone: Option<&'static zone::ZoneData>,
    /// The `support` parameter as set, and its data (read when set, attached at build).
    support_path: CString,
    support: Option<&'static support::SupportData>,
    st: State,
    t0: f64,
    cache: Option<[f64; N_CHANNELS]>,
}

impl Instance {
    fn log(&self, status: fmi2Status, msg: &str) {
        let Some(l) = self.logger else { return };
        let Ok(m) = CString::new(msg) else { return };
        // SAFETY: the logger is the importer's variadic C function; "%s" consumes exactly
        // the one string argument given; all strings are NUL-terminated and live.
        unsafe {
            l(
                self.env,
                self.name.as_ptr(),
                status,
                c"railsim".as_ptr(),
                c"%s".as_ptr(),
                m.as_ptr(),
            )
        };
    }
    fn error(&self, msg: &str) -> fmi2Status {
        self.log(fmi2Error, msg);
        fmi2Error
    }
    fn build(&mut self) -> Result<(), String> {
        let mut sim = Simulation::<f64, WINDOW>::new_checked(&self.params.params())
            .map_err(|e| e.to_string())?;
        if let Some(z) = self.zone {
            let at = self.zone_path.to_string_lossy();
            sim.set_contact_zone(Some(z.zone().map_err(|e| format!("zone {at}: {e}"))?))
                .map_err(|e| format!("zone {at}: {e}"))?;
        }
        if let Some(d) = self.support {
            let at = self.support_path.to_string_lossy();
            sim.set_track_support(Some(d.profile().map_err(|e| format!("support {at}: {e}"))?))
                .map_err(|e| format!("support {at}: {e}"))?;
        }
        self.fingerprint = fingerprint(&self.params, self.zone, self.support)?;
        self.st.sim = sim;
        self.cache = None;
        self.dirty = false;
        Ok(())
    }
    /// Places the vehicle in its quasi-static equilibrium at the start position under
    /// the inputs set during initialisation, as `railsim run` does before its first step
    /// (`run.initial = "equilibrium"`): on tangent at step 0 nothing moves, in a curve the
    /// co-simulation starts at its steady curving state. An equilibrium that is not found
    /// is an error of `fmi2ExitInitializationMode`, never a silent centred start.
    fn settle(&mut self) -> Result<(), String> {
        self.st.inputs_ok()?;
        let mut work = Box::new(Workspace::<f64>::new());
        self.st
            .sim
            .settle(&self.st.inputs, &Settings::default(), &mut work)
            .map_err(|e| e.to_string())?;
        self.cache = None;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t0 + self.st.sim.steps() as f64 * self.params.dt
    }
    fn channels(&mut self) -> Result<[f64; N_CHANNELS], String> {
        if let Some(c) = self.cache {
            return Ok(c);
        }
        let o = self
            .st
            .sim
            .outputs_for_next_step()
            .map_err(|e| e.to_string())?;
        let mut c = [0.0; N_CHANNELS];
        o.write_channels(&mut c);
        self.cache = Some(c);
        Ok(c)
    }
    fn real(&mut self, vr: u32) -> Result<f64, String> {
        Ok(match vr {
            0..N_INPUTS => self.st.input(vr),
            VR_DT => self.params.dt,
            VR_FRICTION => self.params.vehicle.contact.friction,
            v if (OUTPUT_VR0..OUTPUT_VR0 + N_CHANNELS as u32).contains(&v) => {
                self.channels()?[(v - OUTPUT_VR0) as usize]
            }
            _ => return Err(format!("unknown Real value reference {vr}")),
        })
    }
    fn set_real(&mut self, vr: u32, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("value reference {vr}: {x} is not finite"));
        }
        match vr {
            0..N_INPUTS => return self.st.set_input(vr, x),
            // FMI 2.0: variability "fixed" may be set only before
            // fmi2ExitInitializationMode.
            VR_DT | VR_FRICTION if self.initialized => {
                let name = if vr == VR_DT {
                    "dt"
                } else {
                    "vehicle_friction"
                };
                return Err(format!(
                    "`{name}` is a fixed parameter: it can be set only before fmi2ExitInitializationMode"
                ));
            }
            VR_DT if x > 0.0 => {
                self.params.dt = x;
                self.dirty = true;
            }
            VR_FRICTION if x > 0.0 => {
                self.params.vehicle.contact.friction = x;
                self.dirty = true;
            }
            _ => return Err(format!("Real value reference {vr} cannot be set to {x}")),
        }
        Ok(())
    }
    /// Sets the `zone` parameter: reads and validates the CSV now (nothing changes on an
    /// error), attaches it at the next build (`fmi2ExitInitializationMode`).
    fn set_zone(&mut self, path: &str) -> Result<(), String> {
        if self.initialized {
            return Err(
                "`zone` is a fixed parameter: it can be set only before fmi2ExitInitializationMode"
                    .into(),
            );
        }
        let data = if path.is_empty() {
            None
        } else {
            // Relative to the FMU's resources (`join` keeps an absolute path as it is).
            Some(zone::load(&self.resources.join(path)).map_err(|e| format!("zone: {e}"))?)
        };
        self.zone_path = CString::new(path).map_err(|e| e.to_string())?;
        self.zone = data;
        self.dirty = true;
        Ok(())
    }
    /// Sets the `support` parameter: reads and validates the CSV now (nothing changes on
    /// an error), attaches it at the next build (`fmi2ExitInitializationMode`).
    fn set_support(&mut self, path: &str) -> Result<(), String> {
        if self.initialized {
            return Err(
                "`support` is a fixed parameter: it can be set only before fmi2ExitInitializationMode"
                    .into(),
            );
        }
        let data = if path.is_empty() {
            None
        } else {
            // Relative to the FMU's resources (`join` keeps an absolute path as it is).
            Some(support::load(&self.resources.join(path)).map_err(|e| format!("support: {e}"))?)
        };
        self.support_path = CString::new(path).map_err(|e| e.to_string())?;
        self.support = data;
        self.dirty = true;
        Ok(())
    }
    /// The string parameter `vr` as set.
    fn string(&self, vr: u32) -> Option<&CString> {
        match vr {
            VR_ZONE => Some(&self.zone_path),
            VR_SUPPORT => Some(&self.support_path),
            _ => None,
        }
    }
    /// The inputs' start values from `resources/inputs.bin` (absent: all 0), and the
    /// packaged zone and support profile as the start values of `zone` and `support`.
    fn apply_start(&mut self, dir: &std::path::Path) -> Result<(), String> {
        self.st.inputs = Inputs::default();
        self.st.friction = [0.0; 8];
        if let Ok(b) = std::fs::read(dir.join(START_RESOURCE)) {
            if b.len() != 8 * N_INPUTS as usize {
                return Err(format!("resources/{START_RESOURCE}: wrong size"));
            }
            for (vr, c) in b.chunks_exact(8).enumerate() {
                let mut w = [0u8; 8];
                w.copy_from_slice(c);
                self.set_real(vr as u32, f64::from_le_bytes(w))?;
            }
        }
        // The packaged zone is the `zone` parameter's start value.
        if dir.join(ZONE_RESOURCE).is_file() {
            self.set_zone(ZONE_RESOURCE)?;
        }
        // And the packaged support profile the `support` parameter's.
        if dir.join(SUPPORT_RESOURCE).is_file() {
            self.set_support(SUPPORT_RESOURCE)?;
        }
        self.st.inputs_ok()
    }
}

/// # Safety
/// `c` is NULL or a component returned by `fmi2Instantiate` and not yet freed.
unsafe fn inst<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: by contract a live `Box<Instance>` from `fmi2Instantiate`, or NULL.
    unsafe { (c as *mut Instance).as_mut() }
}

/// Reads `nvr` value references.
///
/// # Safety
/// `vr` is NULL or readable for `nvr` elements.
unsafe fn vrs<'a>(vr: *const fmi2ValueReference, nvr: usize) -> &'a [fmi2ValueReference] {
    if vr.is_null() || nvr == 0 {
        return &[];
    }
    // SAFETY: non-null and readable for `nvr` elements by contract.
    unsafe { std::slice::from_raw_parts(vr, nvr) }
}

fn resource_dir(location: &str) -> std::path::PathBuf {
    let p = location
        .strip_prefix("file://")
        .map(|r| r.strip_prefix("localhost").unwrap_or(r))
        .or_else(|| location.strip_prefix("file:"))
        .unwrap_or(location);
    // Percent-decode (spaces and the like in paths).
    let b = p.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        if b[i] == b'%'
            && let Some(Ok(v)) = hex.map(|h| u8::from_str_radix(h, 16))
        {
            out.push(v);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    std::path::PathBuf::from(String::from_utf8_lossy(&out).into_owned())
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    _logging_on: fmi2Boolean,
) -> fmi2Component {
    let cstr = |p: *const c_char| {
        if p.is_null() {
            None
        } else {
            // SAFETY: non-null NUL-terminated strings by the FMI contract.
            Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        }
    };
    // SAFETY: NULL or a valid callbacks struct by contract.
    let cb = unsafe { functions.as_ref() };
    let name = cstr(instance_name).unwrap_or_default();
    let logger = cb.and_then(|c| c.logger);
    let env = cb.map_or(std::ptr::null_mut(), |c| c.component_environment);
    let fail = |msg: String| -> fmi2Component {
        if let (Some(l), Ok(n), Ok(m)) = (logger, CString::new(name.clone()), CString::new(msg)) {
            // SAFETY: as in `Instance::log`.
            unsafe {
                l(
                    env,
                    n.as_ptr(),
                    fmi2Error,
                    c"railsim".as_ptr(),
                    c"%s".as_ptr(),
                    m.as_ptr(),
                )
            };
        }
        std::ptr::null_mut()
    };
    if fmu_type != FMI2_COSIMULATION {
        return fail("railsim is a co-simulation FMU only".into());
    }
    let Some(loc) = cstr(resource_location) else {
        return fail("no resource location".into());
    };
    let path = resource_dir(&loc).join(BLOB_RESOURCE);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) => return fail(format!("{}: {e}", path.display())),
    };
    if let Some(g) = cstr(guid)
        && g != self::guid(&bytes)
    {
        return fail(format!(
            "GUID {g} does not match the parameter blob ({})",
            self::guid(&bytes)
        ));
    }
    let params = match blob::decode(&bytes) {
        Ok(p) => p,
        Err(e) => return fail(format!("{}: {e}", path.display())),
    };
    let sim = match Simulation::<f64, WINDOW>::new_checked(&params.params()) {
        Ok(s) => s,
        Err(e) => return fail(format!("{}: {e}", path.display())),
    };
    let fp = match fingerprint(&params, None, None) {
        Ok(f) => f,
        Err(e) => return fail(format!("{}: {e}", path.display())),
    };
    let mut i = Box::new(Instance {
        name: CString::new(name.clone()).unwrap_or_default(),
        resources: resource_dir(&loc),
        logger,
        env,
        original: params.clone(),
        params,
        seed: -1,
        dirty: false,
        initialized: false,
        fingerprint: fp,
        zone_path: CString::default(),
        zone: None,
        support_path: CString::default(),
        support: None,
        st: State {
            sim,
            inputs: Inputs::default(),
            friction: [0.0; 8],
        },
        t0: 0.0,
        cache: None,
    });
    let dir = i.resources.clone();
    if let Err(e) = i.apply_start(&dir) {
        return fail(e);
    }
    Box::into_raw(i) as fmi2Component
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: a pointer from `Box::into_raw` in `fmi2Instantiate`, freed once.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    _on: fmi2Boolean,
    _n: usize,
    _categories: *const *const c_char,
) -> fmi2Status {
    // SAFETY: FMI contract.
    if unsafe { inst(c) }.is_some() {
        fmi2OK
    } else {
        fmi2Error
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: fmi2Boolean,
    _stop_time: f64,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    if !start_time.is_finite() {
        return i.error("start time not finite");
    }
    i.t0 = start_time;
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract.
    if unsafe { inst(c) }.is_some() {
        fmi2OK
    } else {
        fmi2Error
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    if i.dirty
        && let Err(e) = i.build()
    {
        return i.error(&format!("parameters rejected: {e}"));
    }
    if let Err(e) = i.settle() {
        return i.error(&format!("start equilibrium: {e}"));
    }
    i.initialized = true;
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract.
    if unsafe { inst(c) }.is_some() {
        fmi2OK
    } else {
        fmi2Error
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    i.params = i.original.clone();
    i.seed = -1;
    i.zone = None;
    i.zone_path = CString::default();
    i.support = None;
    i.support_path = CString::default();
    i.t0 = 0.0;
    i.initialized = false;
    let dir = i.resources.clone();
    match i.apply_start(&dir).and_then(|()| i.build()) {
        Ok(()) => fmi2OK,
        Err(e) => i.error(&e),
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract (arrays of `nvr`).
    let refs = unsafe { vrs(vr, nvr) };
    if value.is_null() && nvr > 0 {
        return i.error("NULL value array");
    }
    for (k, r) in refs.iter().enumerate() {
        match i.real(*r) {
            // SAFETY: `value` has `nvr` elements by contract; k < nvr.
            Ok(x) => unsafe { *value.add(k) = x },
            Err(e) => return i.error(&e),
        }
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract.
    let refs = unsafe { vrs(vr, nvr) };
    if value.is_null() && nvr > 0 {
        return i.error("NULL value array");
    }
    // All or nothing: a rejected value leaves every input as it was.
    let saved = (
        i.st.inputs,
        i.st.friction,
        i.params.dt,
        i.params.vehicle.contact.friction,
        i.dirty,
    );
    for (k, r) in refs.iter().enumerate() {
        // SAFETY: `value` has `nvr` elements by contract.
        let x = unsafe { *value.add(k) };
        if let Err(e) = i.set_real(*r, x) {
            (
                i.st.inputs,
                i.st.friction,
                i.params.dt,
                i.params.vehicle.contact.friction,
                i.dirty,
            ) = saved;
            return i.error(&e);
        }
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract.
    for (k, r) in unsafe { vrs(vr, nvr) }.iter().enumerate() {
        if *r != VR_SEED || value.is_null() {
            return i.error(&format!("unknown Integer value reference {r}"));
        }
        // SAFETY: `value` has `nvr` elements by contract.
        unsafe { *value.add(k) = i.seed };
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const c_int,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract.
    for (k, r) in unsafe { vrs(vr, nvr) }.iter().enumerate() {
        if *r != VR_SEED || value.is_null() {
            return i.error(&format!("unknown Integer value reference {r}"));
        }
        if i.initialized {
            return i.error(
                "`seed` is a fixed parameter: it can be set only before fmi2ExitInitializationMode",
            );
        }
        // SAFETY: `value` has `nvr` elements by contract.
        let s = unsafe { *value.add(k) };
        i.seed = s;
        i.params.stream.seed = if s < 0 {
            i.original.stream.seed
        } else {
            s as u64
        };
        i.dirty = true;
    }
    fmi2OK
}

macro_rules! no_vars {
    ($get:ident, $set:ident, $t:ty) => {
        /// # Safety
        /// FMI 2.0 contract.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            _c: fmi2Component,
            _vr: *const fmi2ValueReference,
            nvr: usize,
            _value: *mut $t,
        ) -> fmi2Status {
            if nvr == 0 { fmi2OK } else { fmi2Error }
        }
        /// # Safety
        /// FMI 2.0 contract.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            _c: fmi2Component,
            _vr: *const fmi2ValueReference,
            nvr: usize,
            _value: *const $t,
        ) -> fmi2Status {
            if nvr == 0 { fmi2OK } else { fmi2Error }
        }
    };
}
no_vars!(fmi2GetBoolean, fmi2SetBoolean, fmi2Boolean);

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract.
    for (k, r) in unsafe { vrs(vr, nvr) }.iter().enumerate() {
        let Some(s) = i.string(*r).filter(|_| !value.is_null()) else {
            return i.error(&format!("unknown String value reference {r}"));
        };
        // SAFETY: `value` has `nvr` elements by contract; the string lives in the
        // instance until that parameter is set again or the instance is freed (FMI: the
        // importer copies it before then).
        unsafe { *value.add(k) = s.as_ptr() };
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: FMI contract.
    for (k, r) in unsafe { vrs(vr, nvr) }.iter().enumerate() {
        if i.string(*r).is_none() || value.is_null() {
            return i.error(&format!("unknown String value reference {r}"));
        }
        let name = if *r == VR_ZONE { "zone" } else { "support" };
        // SAFETY: `value` has `nvr` elements by contract.
        let p = unsafe { *value.add(k) };
        if p.is_null() {
            return i.error(&format!("NULL string for `{name}`"));
        }
        // SAFETY: a NUL-terminated string by the FMI contract.
        let path = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        let set = if *r == VR_ZONE {
            i.set_zone(&path)
        } else {
            i.set_support(&path)
        };
        if let Err(e) = set {
            return i.error(&e);
        }
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    let dt = i.params.dt;
    let now = i.time();
    let tol = 1e-6 * dt + 1e-12 * now.abs();
    if !(current.is_finite() && (current - now).abs() <= tol) {
        return i.error(&format!(
            "communication point {current} is not the FMU's time {now}"
        ));
    }
    let n = (h / dt).round();
    if !(h.is_finite() && n >= 0.0 && (h - n * dt).abs() <= tol) {
        return i.error(&format!(
            "communication step {h} s is not a multiple of the fixed step dt = {dt} s"
        ));
    }
    // The inputs as a set (they may have been set one by one in any order).
    if n > 0.0
        && let Err(e) = i.st.inputs_ok()
    {
        return i.error(&format!("at t = {now}: {e}"));
    }
    for _ in 0..n as u64 {
        i.cache = None;
        if let Err(e) = i.st.sim.step(&i.st.inputs) {
            return i.error(&format!("step at t = {}: {e}", i.time()));
        }
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(_c: fmi2Component) -> fmi2Status {
    fmi2Error
}

macro_rules! status_fn {
    ($name:ident, $t:ty) => {
        /// # Safety
        /// FMI 2.0 contract.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(_c: fmi2Component, _kind: c_int, _v: *mut $t) -> fmi2Status {
            fmi2Discard
        }
    };
}
status_fn!(fmi2GetStatus, fmi2Status);
status_fn!(fmi2GetRealStatus, f64);
status_fn!(fmi2GetIntegerStatus, c_int);
status_fn!(fmi2GetBooleanStatus, fmi2Boolean);
status_fn!(fmi2GetStringStatus, *const c_char);

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    _c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> fmi2Status {
    fmi2Error
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    _c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> fmi2Status {
    fmi2Error
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    _c: fmi2Component,
    _u: *const fmi2ValueReference,
    _nu: usize,
    _k: *const fmi2ValueReference,
    _nk: usize,
    _dk: *const f64,
    _du: *mut f64,
) -> fmi2Status {
    fmi2Error
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    if s.is_null() {
        return i.error("NULL FMU state pointer");
    }
    // SAFETY: non-null; FMI contract: NULL or a state from this FMU.
    let old = unsafe { *s } as *mut State;
    if old.is_null() {
        // SAFETY: writable by contract.
        unsafe { *s = Box::into_raw(Box::new(i.st.clone())) as fmi2FMUstate };
    } else {
        // SAFETY: a live `Box<State>` from an earlier call (FMI allows overwriting it).
        unsafe { *old = i.st.clone() };
    }
    fmi2OK
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: NULL or a live `Box<State>` from `fmi2GetFMUstate`/`fmi2DeSerializeFMUstate`.
    match unsafe { (s as *const State).as_ref() } {
        Some(st) => {
            i.st = st.clone();
            i.cache = None;
            fmi2OK
        }
        None => i.error("NULL FMU state"),
    }
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(_c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    if s.is_null() {
        return fmi2OK;
    }
    // SAFETY: non-null; contract: NULL or a state from this FMU.
    let p = unsafe { *s } as *mut State;
    if !p.is_null() {
        // SAFETY: a pointer from `Box::into_raw`, freed once (the slot is cleared).
        drop(unsafe { Box::from_raw(p) });
        // SAFETY: writable by contract.
        unsafe { *s = std::ptr::null_mut() };
    }
    fmi2OK
}

const SER_MAGIC: u64 = u64::from_le_bytes(*b"RSIMFMUS");
/// 2: the C ABI's envelope (version, size, fingerprint, checksum); 1 had magic and N.
const SER_VERSION: u64 = 2;
const SER_HEADER: usize = 5;
const SER_CHECKSUM: usize = 4;
const INPUT_WORDS: usize = 2 + 4 + 1 + 8 + 15 + 1;
/// Header, state, step counter and position, last inputs, the 29 held input values.
const SER_WORDS: usize = SER_HEADER + N + 2 + INPUT_WORDS + N_INPUTS as usize;

/// FNV-1a 64 over the little-endian bytes of every word but the checksum's (as the C
/// ABI's snapshots).
fn ser_checksum(words: &[u64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (k, w) in words.iter().enumerate() {
        if k != SER_CHECKSUM {
            for b in w.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    h
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    _c: fmi2Component,
    _s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    if size.is_null() {
        return fmi2Error;
    }
    // SAFETY: non-null, writable by contract.
    unsafe { *size = 8 * SER_WORDS };
    fmi2OK
}

fn put_inputs(w: &mut Vec<u64>, i: &Inputs<f64>) {
    w.extend([i.speed.to_bits(), i.accel.to_bits()]);
    w.extend(i.torque.map(f64::to_bits));
    w.push(i.friction.is_some() as u64);
    w.extend(i.friction.unwrap_or([0.0; 8]).map(f64::to_bits));
    w.extend(i.body_loads.iter().flatten().map(|x| x.to_bits()));
    w.push(u64::from(i.faults.to_word()));
}

/// The inputs written by [`put_inputs`]; `None` if the friction flag is not 0/1 or the
/// fault word is not a 32-bit word (the values are checked by the kernel).
fn get_inputs(r: &mut impl Iterator<Item = u64>) -> Option<Inputs<f64>> {
    let mut f = || f64::from_bits(r.next().unwrap_or(0));
    let speed = f();
    let accel = f();
    let torque = [f(), f(), f(), f()];
    let has = f().to_bits();
    let fr: [f64; 8] = std::array::from_fn(|_| f());
    let body_loads = std::array::from_fn(|_| std::array::from_fn(|_| f()));
    let faults = Faults::from_word(u32::try_from(f().to_bits()).ok()?);
    (has <= 1).then_some(Inputs {
        speed,
        accel,
        torque,
        friction: (has == 1).then_some(fr),
        body_loads,
        faults,
    })
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    s: fmi2FMUstate,
    out: *mut u8,
    size: usize,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    // SAFETY: a live state from this FMU, or NULL.
    let Some(st) = (unsafe { (s as *const State).as_ref() }) else {
        return i.error("NULL FMU state");
    };
    if out.is_null() || size != 8 * SER_WORDS {
        return i.error("serialisation buffer NULL or of the wrong size");
    }
    let ss = st.sim.save_state();
    let mut w = vec![
        SER_MAGIC,
        SER_VERSION,
        (8 * SER_WORDS) as u64,
        i.fingerprint,
        0,
    ];
    w.extend(ss.state.map(f64::to_bits));
    w.extend([ss.steps, ss.s.0 as u64]);
    put_inputs(&mut w, &ss.last_inputs);
    w.extend((0..N_INPUTS).map(|vr| st.input(vr).to_bits()));
    let sum = ser_checksum(&w);
    if let Some(c) = w.get_mut(SER_CHECKSUM) {
        *c = sum;
    }
    // SAFETY: `out` is writable for `size` = 8·SER_WORDS bytes (checked).
    let dst = unsafe { std::slice::from_raw_parts_mut(out, size) };
    for (d, v) in dst.chunks_exact_mut(8).zip(w) {
        d.copy_from_slice(&v.to_le_bytes());
    }
    fmi2OK
}

/// Decodes and validates a serialised state against instance `i` (nothing of `i`
/// changes): envelope, checksum, fingerprint, the held inputs as `fmi2SetReal` checks
/// them, the state through the kernel's `restore_state`.
fn deserialize(i: &Instance, src: &[u8]) -> Result<State, String> {
    let words: Vec<u64> = src
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            u64::from_le_bytes(b)
        })
        .collect();
    let head = |k: usize| words.get(k).copied().unwrap_or(0);
    if head(0) != SER_MAGIC {
        return Err("not a railsim FMU state (magic)".into());
    }
    if head(1) != SER_VERSION || head(2) != (8 * SER_WORDS) as u64 {
        return Err(format!(
            "railsim FMU state of version {} / size {}: this FMU reads version {SER_VERSION}, {} bytes",
            head(1),
            head(2),
            8 * SER_WORDS
        ));
    }
    if head(SER_CHECKSUM) != ser_checksum(&words) {
        return Err("corrupted (checksum)".into());
    }
    if head(3) != i.fingerprint {
        return Err(format!(
            "serialised by an FMU instance with other parameters (fingerprint {:016x}, this one {:016x})",
            head(3),
            i.fingerprint
        ));
    }
    let mut r = words.into_iter().skip(SER_HEADER);
    let state = std::array::from_fn(|_| f64::from_bits(r.next().unwrap_or(0)));
    let steps = r.next().unwrap_or(0);
    let pos = Distance(r.next().unwrap_or(0) as i64);
    let last_inputs = get_inputs(&mut r).ok_or("invalid encoding of the last inputs")?;
    let mut st = i.st.clone();
    for vr in 0..N_INPUTS {
        let x = f64::from_bits(r.next().unwrap_or(0));
        st.set_input(vr, x)
            .map_err(|e| format!("held inputs: {e}"))?;
    }
    let ss = SimState {
        state,
        steps,
        s: pos,
        last_inputs,
    };
    st.sim.restore_state(&ss).map_err(|e| e.to_string())?;
    Ok(st)
}

/// # Safety
/// FMI 2.0 contract.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const u8,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMI contract.
    let Some(i) = (unsafe { inst(c) }) else {
        return fmi2Error;
    };
    if bytes.is_null() || s.is_null() || size != 8 * SER_WORDS {
        return i.error("serialised FMU state NULL or of the wrong size");
    }
    // SAFETY: readable for `size` bytes by contract.
    let src = unsafe { std::slice::from_raw_parts(bytes, size) };
    match deserialize(i, src) {
        Ok(st) => {
            // SAFETY: writable by contract; the previous content (if any) is the caller's
            // to free.
            unsafe { *s = Box::into_raw(Box::new(st)) as fmi2FMUstate };
            fmi2OK
        }
        Err(e) => i.error(&format!("serialised FMU state rejected: {e}")),
    }
}

/// The FMU archive: `modelDescription.xml`, `binaries/linux64/railsim_fmu.so` (the
/// `library` bytes: this crate's cdylib) and `resources/params.bin` (the blob). Entries
/// are stored uncompressed.
pub fn package(
    model_name: &str,
    blob_bytes: &[u8],
    library: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
) -> Result<Vec<u8>, String> {
    package_with_zone(
        model_name, blob_bytes, library, speed, stop_time, step, None,
    )
}

/// [`package`], with a contact zone CSV as [`ZONE_RESOURCE`] (the `zone` parameter's
/// start value; validated here as the instance will read it).
pub fn package_with_zone(
    model_name: &str,
    blob_bytes: &[u8],
    library: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
    zone_csv: Option<&[u8]>,
) -> Result<Vec<u8>, String> {
    let extras = Extras {
        zone_csv,
        support_csv: None,
    };
    package_with(
        model_name, blob_bytes, library, speed, stop_time, step, extras,
    )
}

/// The optional resources of [`package_with`]: CSV texts.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extras<'a> {
    /// A contact zone CSV ([`zone`]), packed as [`ZONE_RESOURCE`].
    pub zone_csv: Option<&'a [u8]>,
    /// A track support profile CSV ([`support`]), packed as [`SUPPORT_RESOURCE`].
    pub support_csv: Option<&'a [u8]>,
}

/// [`package`], with the resources `extras` (each its parameter's start value; validated
/// here as the instance will read them).
pub fn package_with(
    model_name: &str,
    blob_bytes: &[u8],
    library: &[u8],
    speed: f64,
    stop_time: f64,
    step: f64,
    extras: Extras<'_>,
) -> Result<Vec<u8>, String> {
    use std::io::Write;
    let zone_csv = extras.zone_csv;
    if let Some(z) = zone_csv {
        let text = std::str::from_utf8(z).map_err(|e| format!("zone: {e}"))?;
        zone::ZoneData::parse_csv(text).map_err(|e| format!("zone: {e}"))?;
    }
    let support_csv = extras.support_csv;
    if let Some(t) = support_csv {
        let text = std::str::from_utf8(t).map_err(|e| format!("support: {e}"))?;
        support::SupportData::parse_csv(text).map_err(|e| format!("support: {e}"))?;
    }
    let packed = Packed {
        zone: zone_csv.is_some(),
        support: support_csv.is_some(),
    };
    let xml = model_description_packed(model_name, blob_bytes, speed, stop_time, step, packed)
        .map_err(|e| e.to_string())?;
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .unix_permissions(0o644);
    let start: Vec<u8> = start_values(speed)
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let entries: [(String, &[u8]); 4] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), library),
        (format!("resources/{BLOB_RESOURCE}"), blob_bytes),
        (format!("resources/{START_RESOURCE}"), &start),
    ];
    let zone_entry = zone_csv.map(|b| (format!("resources/{ZONE_RESOURCE}"), b));
    let support_entry = support_csv.map(|b| (format!("resources/{SUPPORT_RESOURCE}"), b));
    for (name, bytes) in entries.into_iter().chain(zone_entry).chain(support_entry) {
        z.start_file(name, opt).map_err(|e| e.to_string())?;
        z.write_all(bytes).map_err(|e| e.to_string())?;
    }
    let cur = z.finish().map_err(|e| e.to_string())?;
    Ok(cur.into_inner())
}

#[cfg(test)]
#[allow(clippy::undocumented_unsafe_blocks)] // tests: every call is the FMI contract
mod tests {
    use super::*;

    fn blob_bytes() -> Vec<u8> {
        blob_of(&railsim_kernel::vehicle::params::VehicleParams::manchester())
    }

    fn blob_of(v: &railsim_kernel::vehicle::params::VehicleParams) -> Vec<u8> {
        let p = railsim_kernel::sim::SimParams {
            vehicle: v,
            track: railsim_kernel::track::TrackParams {
                sections: &[],
                rail_centres: 1.5,
                stream: railsim_kernel::track::stream::StreamParams {
                    spectra: [None; 4],
                    dx: 0.25,
                    seed: 1,
                },
                defects: &[],
            },
            dt: 2e-4,
            start: 0.0,
            min_speed: 30.0,
            body_sensor_height: 1.8,
            fade_in: 20.0,
            adhesion_zones: &[],
        };
        let mut b = vec![0u8; blob::MAX_LEN];
        let n = blob::encode(&p, &mut b).unwrap();
        b.truncate(n);
        b
    }

    #[test]
    fn description_lists_every_channel_once() {
        let b = blob_bytes();
        let x = model_description("m", &b, 20.0, 1.0, 4e-4).unwrap();
        assert_eq!(x.matches(r#"causality="output""#).count(), N_CHANNELS);
        assert_eq!(x.matches(r#"causality="input""#).count(), N_INPUTS as usize);
        for c in CHANNELS {
            assert!(x.contains(&format!(r#"name="{}""#, c.0)), "{}", c.0);
        }
        assert!(x.contains(&guid(&b)));
        assert!(x.contains(r#"<Real start="20.0" unit="m/s"/>"#));
        let z = package("m", &b, b"ELF", 20.0, 1.0, 4e-4).unwrap();
        assert_eq!(&z[..2], b"PK");
    }

    /// A zone CSV (the format of `railsim turnout`) whose sections every metre over 12 m
    /// from `origin` are all the Manchester preset's own table (its S1002 wheel), with
    /// `lift(s)` [m] on the left wheel's rises.
    fn zone_csv(origin: f64, lift: impl Fn(f64) -> f64) -> String {
        use railsim_kernel::contact::profile::Profile;
        let v = railsim_kernel::vehicle::params::VehicleParams::manchester();
        let Profile::Table(t) = &v.contact.profile else {
            panic!("a table")
        };
        let mut x = format!("# test zone\n# origin = {origin:?}\n");
        x.push_str("s,side,dy,r,gamma,pos,rise,r2,gamma2,pos2,rise2\n");
        for k in 0..=12 {
            let s = f64::from(k);
            for side in ["left", "right"] {
                let h = if side == "left" { lift(s) } else { 0.0 };
                for i in 0..t.len() {
                    let r = t.row(i).unwrap();
                    let q = r.second.unwrap();
                    x.push_str(&format!(
                        "{s:?},{side},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                        r.dy,
                        r.radius,
                        r.angle,
                        r.position,
                        r.rise.unwrap() + h,
                        q.radius,
                        q.angle,
                        q.position,
                        q.rise + h
                    ));
                }
            }
        }
        x
    }

    /// An FMU's resources directory with `blob` and the zones `files` (name, text).
    fn resources(name: &str, blob: &[u8], files: &[(&str, &str)]) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("railsim-fmu-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(BLOB_RESOURCE), blob).unwrap();
        for (f, text) in files {
            std::fs::write(d.join(f), text).unwrap();
        }
        d
    }

    fn instantiate(dir: &std::path::Path) -> fmi2Component {
        let loc = CString::new(format!("file://{}", dir.display())).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                c"t".as_ptr(),
                FMI2_COSIMULATION,
                std::ptr::null(),
                loc.as_ptr(),
                std::ptr::null(),
                0,
                0,
            )
        };
        assert!(!c.is_null());
        c
    }

    fn set_zone(c: fmi2Component, path: &str) -> fmi2Status {
        let p = CString::new(path).unwrap();
        unsafe { fmi2SetString(c, &VR_ZONE, 1, &p.as_ptr()) }
    }

    fn get_zone(c: fmi2Component) -> String {
        let mut p: *const c_char = std::ptr::null();
        assert_eq!(unsafe { fmi2GetString(c, &VR_ZONE, 1, &mut p) }, fmi2OK);
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }

    /// Initialises at 30 m/s, takes `n` steps of dt; returns wheel 1 left's Q [N] after
    /// each (or the status that refused).
    fn run(c: fmi2Component, n: usize) -> Result<Vec<f64>, fmi2Status> {
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            assert_eq!(fmi2SetReal(c, &0, 1, &30.0), fmi2OK);
            let st = fmi2ExitInitializationMode(c);
            if st != fmi2OK {
                return Err(st);
            }
            let q = OUTPUT_VR0 + CHANNELS.iter().position(|c| c.0 == "w1l_q").unwrap() as u32;
            let mut out = Vec::new();
            for k in 0..n {
                assert_eq!(fmi2DoStep(c, k as f64 * 2e-4, 2e-4, 1), fmi2OK);
                let mut x = 0.0;
                assert_eq!(fmi2GetReal(c, &q, 1, &mut x), fmi2OK);
                out.push(x);
            }
            Ok(out)
        }
    }

    /// The `zone` parameter: read when set (a bad file refused, the value kept), a zone of
    /// the vehicle's own table runs bit for bit as plain track, a raised rail in the zone
    /// changes Q, a cone vehicle is refused at initialisation, the parameter is fixed
    /// after it, and a serialised state does not cross between instances with and
    /// without the zone.
    #[test]
    fn zone_parameter() {
        let same = zone_csv(5.0, |_| 0.0);
        let lifted = zone_csv(5.0, |s| 0.5e-3 * (s.min(12.0 - s)).clamp(0.0, 1.0));
        let dir = resources(
            "zone",
            &blob_bytes(),
            &[
                ("same.csv", &same),
                ("lifted.csv", &lifted),
                ("bad.csv", &same.replacen(",left,", ",middle,", 1)),
            ],
        );
        let plain = run(instantiate(&dir), 300).unwrap();

        let c = instantiate(&dir);
        assert_eq!(get_zone(c), "");
        assert_eq!(set_zone(c, "missing.csv"), fmi2Error);
        assert_eq!(set_zone(c, "bad.csv"), fmi2Error);
        assert_eq!(get_zone(c), "");
        // Relative to the resources, or absolute.
        assert_eq!(set_zone(c, "same.csv"), fmi2OK);
        assert_eq!(get_zone(c), "same.csv");
        assert_eq!(set_zone(c, "bad.csv"), fmi2Error);
        assert_eq!(get_zone(c), "same.csv");
        let abs = dir.join("same.csv");
        assert_eq!(set_zone(c, abs.to_str().unwrap()), fmi2OK);
        let zoned = run(c, 300).unwrap();
        assert_eq!(
            zoned.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            plain.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(
            set_zone(c, "lifted.csv"),
            fmi2Error,
            "fixed after initialisation"
        );

        let l = instantiate(&dir);
        assert_eq!(set_zone(l, "lifted.csv"), fmi2OK);
        let raised = run(l, 300).unwrap();
        let (a, b) = (raised[299], plain[299]);
        // Measured: 54.59 against 54.53 kN. The start equilibrium takes up the raised rail,
        // leaving its static shift of load onto wheel 1 left.
        assert_ne!(raised, plain);
        assert!(a > b + 20.0, "Q {a} N on the raised rail, {b} N plain");

        // States carry the zone in their fingerprint.
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(l, &mut st), fmi2OK);
            let mut buf = vec![0u8; 8 * SER_WORDS];
            assert_eq!(
                fmi2SerializeFMUstate(l, st, buf.as_mut_ptr(), buf.len()),
                fmi2OK
            );
            let mut back: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(
                fmi2DeSerializeFMUstate(c, buf.as_ptr(), buf.len(), &mut back),
                fmi2Error
            );
            assert_eq!(
                fmi2DeSerializeFMUstate(l, buf.as_ptr(), buf.len(), &mut back),
                fmi2OK
            );
            fmi2FreeFMUstate(l, &mut back);
            fmi2FreeFMUstate(l, &mut st);
        }

        // A cone vehicle: the zone is refused at fmi2ExitInitializationMode.
        let cone =
            blob_of(&railsim_kernel::vehicle::params::VehicleParams::manchester().with_cone());
        let cdir = resources("zone-cone", &cone, &[("same.csv", &same)]);
        let k = instantiate(&cdir);
        assert_eq!(set_zone(k, "same.csv"), fmi2OK);
        assert_eq!(run(k, 1), Err(fmi2Error));
        // Without it the same instance initialises: nothing else was wrong.
        assert_eq!(set_zone(k, ""), fmi2OK);
        assert_eq!(run(k, 1).map(|q| q.len()), Ok(1));
        for i in [c, l, k] {
            unsafe { fmi2FreeInstance(i) };
        }
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&cdir);
    }

    fn set_support(c: fmi2Component, path: &str) -> fmi2Status {
        let p = CString::new(path).unwrap();
        unsafe { fmi2SetString(c, &VR_SUPPORT, 1, &p.as_ptr()) }
    }

    fn get_support(c: fmi2Component) -> String {
        let mut p: *const c_char = std::ptr::null();
        assert_eq!(unsafe { fmi2GetString(c, &VR_SUPPORT, 1, &mut p) }, fmi2OK);
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }

    /// A support CSV with track positions (no `# origin`): vertical stiffness and
    /// damping factor `f` on both rails from `from + 1` to `to - 1` m, ramped from 1.
    fn support_csv(from: f64, to: f64, f: f64) -> String {
        let mut x = String::from("# test profile\n");
        x.push_str(&support::COLUMNS.join(","));
        x.push('\n');
        for (s, g) in [(from, 1.0), (from + 1.0, f), (to - 1.0, f), (to, 1.0)] {
            x.push_str(&format!("{s:?},1,1,{g:?},{g:?},1,1,{g:?},{g:?}\n"));
        }
        x
    }

    /// The `support` parameter: read when set (a bad file refused, the value kept), a
    /// profile of factors 1 runs bit for bit as the vehicle's support, a stiffer stretch
    /// ahead changes Q as the vehicle runs onto it, a profile too stiff for dt is refused
    /// at initialisation, the parameter is fixed after it, and a serialised state does
    /// not cross between instances with and without the profile.
    #[test]
    fn support_parameter() {
        // Wheelset 1 (10.78 m ahead of the carbody) reaches 12 m after 205 steps of 6 mm.
        let ones = support_csv(12.0, 40.0, 1.0);
        let stiff = support_csv(12.0, 40.0, 3.0);
        let dir = resources(
            "support",
            &blob_bytes(),
            &[
                ("ones.csv", &ones),
                ("stiff.csv", &stiff),
                ("too-stiff.csv", &support_csv(12.0, 40.0, 100.0)),
                ("bad.csv", &stiff.replacen(",3.0,", ",300.0,", 1)),
            ],
        );
        let plain = run(instantiate(&dir), 800).unwrap();

        let c = instantiate(&dir);
        assert_eq!(get_support(c), "");
        assert_eq!(set_support(c, "missing.csv"), fmi2Error);
        assert_eq!(set_support(c, "bad.csv"), fmi2Error);
        assert_eq!(get_support(c), "");
        assert_eq!(set_support(c, "ones.csv"), fmi2OK);
        assert_eq!(get_support(c), "ones.csv");
        assert_eq!(set_support(c, "bad.csv"), fmi2Error);
        assert_eq!(get_support(c), "ones.csv");
        let same = run(c, 800).unwrap();
        assert_eq!(
            same.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            plain.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(
            set_support(c, "stiff.csv"),
            fmi2Error,
            "fixed after initialisation"
        );

        let s = instantiate(&dir);
        let abs = dir.join("stiff.csv");
        assert_eq!(set_support(s, abs.to_str().unwrap()), fmi2OK);
        let raised = run(s, 800).unwrap();
        assert_eq!(raised[..200], plain[..200], "before the profile");
        let peak = raised
            .iter()
            .zip(&plain)
            .map(|(a, b)| a - b)
            .fold(0.0, f64::max);
        eprintln!("support x3 ahead: Q of wheel 1 left up to {peak:.1} N above plain");
        // Measured: 6 531 N (the entry onto the 0.37 mm higher rail over its 1 m ramp at
        // 30 m/s).
        assert!((5_000.0..8_000.0).contains(&peak), "{peak}");

        // States carry the profile in their fingerprint.
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(s, &mut st), fmi2OK);
            let mut buf = vec![0u8; 8 * SER_WORDS];
            assert_eq!(
                fmi2SerializeFMUstate(s, st, buf.as_mut_ptr(), buf.len()),
                fmi2OK
            );
            let mut back: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(
                fmi2DeSerializeFMUstate(c, buf.as_ptr(), buf.len(), &mut back),
                fmi2Error
            );
            assert_eq!(
                fmi2DeSerializeFMUstate(s, buf.as_ptr(), buf.len(), &mut back),
                fmi2OK
            );
            fmi2FreeFMUstate(s, &mut back);
            fmi2FreeFMUstate(s, &mut st);
        }

        // Too stiff for dt = 0.2 ms: refused at fmi2ExitInitializationMode; without it the
        // same instance initialises.
        let k = instantiate(&dir);
        assert_eq!(set_support(k, "too-stiff.csv"), fmi2OK);
        assert_eq!(run(k, 1), Err(fmi2Error));
        assert_eq!(set_support(k, ""), fmi2OK);
        assert_eq!(run(k, 1).map(|q| q.len()), Ok(1));
        for i in [c, s, k] {
            unsafe { fmi2FreeInstance(i) };
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A packaged support profile is the `support` parameter's start value.
    #[test]
    fn packaged_support() {
        let b = blob_bytes();
        let csv = support_csv(12.0, 40.0, 2.0);
        let extras = Extras {
            zone_csv: None,
            support_csv: Some(csv.as_bytes()),
        };
        let z = package_with("m", &b, b"ELF", 20.0, 1.0, 4e-4, extras).unwrap();
        assert_eq!(&z[..2], b"PK");
        let x = model_description_packed(
            "m",
            &b,
            20.0,
            1.0,
            4e-4,
            Packed {
                zone: false,
                support: true,
            },
        )
        .unwrap();
        assert!(x.contains(r#"name="support" valueReference="1""#));
        assert!(x.contains(r#"<String start="support.csv"/>"#));
        let bad = csv.replacen(",2.0,", ",0.0,", 1);
        let extras = Extras {
            zone_csv: None,
            support_csv: Some(bad.as_bytes()),
        };
        let e = package_with("m", &b, b"ELF", 20.0, 1.0, 4e-4, extras).unwrap_err();
        assert!(e.contains("support: line 4: left_kz"), "{e}");
        let dir = resources("support-packed", &b, &[(SUPPORT_RESOURCE, &csv)]);
        let c = instantiate(&dir);
        assert_eq!(get_support(c), SUPPORT_RESOURCE);
        unsafe {
            assert_eq!(fmi2Reset(c), fmi2OK);
        }
        assert_eq!(get_support(c), SUPPORT_RESOURCE);
        unsafe { fmi2FreeInstance(c) };
        let _ = std::fs::remove_dir_all(&dir);
    }
}
