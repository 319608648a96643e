//! The kernel's state vector, named: which body and motion each of the
//! `railsim_kernel::vehicle::model::N` states is (kernel/src/vehicle/model.rs and
//! `layout.rs`), for the run's error messages (a state that became non-finite), the
//! modes' labels and participation sums ([`crate::dynamics::modes`]).

use railsim_kernel::vehicle::model::{self, N};

/// The kind of a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Displacement [m] or angle [rad].
    Position,
    /// Velocity [m/s] or angular velocity [rad/s].
    Rate,
    /// The accumulated contact energy [J].
    Energy,
}

/// Bodies, for the participation sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Body {
    Carbody,
    Bogie(usize),
    Wheelset(usize),
    /// Rail under wheel j (wheelset j/2, left if j is even).
    Rail(usize),
    Bolster(usize),
    YawDamper(usize, usize),
    Energy,
}

/// One state of the kernel's layout: name, kind, body, motion index.
#[derive(Clone, Debug)]
pub struct StateInfo {
    pub name: String,
    pub kind: Kind,
    pub body: Body,
    /// Motion: "lateral", "bounce", "roll", "pitch", "yaw", "spin", "internal", "energy".
    pub motion: &'static str,
    /// Index of the displacement this rate belongs to (for rates) or of its rate (for
    /// positions with one); None for first-order states.
    pub partner: Option<usize>,
}

pub(crate) const MOTIONS5: [&str; 5] = ["lateral", "bounce", "roll", "pitch", "yaw"];
pub(crate) const MOTIONS_WS: [&str; 4] = ["lateral", "bounce", "roll", "yaw"];

/// The kernel's state layout (kernel/src/vehicle/model.rs), named.
pub fn layout() -> Vec<StateInfo> {
    let mut v: Vec<StateInfo> = (0..N)
        .map(|i| StateInfo {
            name: format!("x{i}"),
            kind: Kind::Position,
            body: Body::Energy,
            motion: "energy",
            partner: None,
        })
        .collect();
    let short = ["y", "z", "roll", "pitch", "yaw"];
    let mut put = |i: usize, name: String, kind, body, motion, partner| {
        v[i] = StateInfo {
            name,
            kind,
            body,
            motion,
            partner,
        };
    };
    for (b, base, prefix) in [
        (Body::Carbody, model::CARBODY, "carbody".to_string()),
        (Body::Bogie(0), model::bogie(0), "bogie1".to_string()),
        (Body::Bogie(1), model::bogie(1), "bogie2".to_string()),
    ] {
        for m in 0..5 {
            let (p, r) = (base + m, base + 5 + m);
            put(
                p,
                format!("{prefix}.{}", short[m]),
                Kind::Position,
                b,
                MOTIONS5[m],
                Some(r),
            );
            put(
                r,
                format!("{prefix}.{}_dot", short[m]),
                Kind::Rate,
                b,
                MOTIONS5[m],
                Some(p),
            );
        }
    }
    let ws_short = ["y", "z", "roll", "yaw"];
    for i in 0..4 {
        let base = model::wheelset(i);
        for m in 0..4 {
            let (p, r) = (base + m, base + 4 + m);
            put(
                p,
                format!("ws{}.{}", i + 1, ws_short[m]),
                Kind::Position,
                Body::Wheelset(i),
                MOTIONS_WS[m],
                Some(r),
            );
            put(
                r,
                format!("ws{}.{}_dot", i + 1, ws_short[m]),
                Kind::Rate,
                Body::Wheelset(i),
                MOTIONS_WS[m],
                Some(p),
            );
        }
        put(
            base + 8,
            format!("ws{}.spin", i + 1),
            Kind::Rate,
            Body::Wheelset(i),
            "spin",
            None,
        );
    }
    for j in 0..8 {
        let base = model::rail(j);
        let side = if j % 2 == 0 { "l" } else { "r" };
        let nm = format!("rail{}{side}", j / 2 + 1);
        for (m, (s, motion)) in [("y", "lateral"), ("z", "bounce")].into_iter().enumerate() {
            put(
                base + m,
                format!("{nm}.{s}"),
                Kind::Position,
                Body::Rail(j),
                motion,
                Some(base + 2 + m),
            );
            put(
                base + 2 + m,
                format!("{nm}.{s}_dot"),
                Kind::Rate,
                Body::Rail(j),
                motion,
                Some(base + m),
            );
        }
    }
    put(
        model::ENERGY,
        "energy".into(),
        Kind::Energy,
        Body::Energy,
        "energy",
        None,
    );
    for k in 0..2 {
        for side in 0..2 {
            put(
                model::yaw_damper(k, side),
                format!("yaw_damper{}{}", k + 1, ["l", "r"][side]),
                Kind::Position,
                Body::YawDamper(k, side),
                "internal",
                None,
            );
        }
        let base = model::bolster(k);
        for (m, (s, motion)) in [("y", "lateral"), ("yaw", "yaw")].into_iter().enumerate() {
            put(
                base + m,
                format!("bolster{}.{s}", k + 1),
                Kind::Position,
                Body::Bolster(k),
                motion,
                Some(base + 2 + m),
            );
            put(
                base + 2 + m,
                format!("bolster{}.{s}_dot", k + 1),
                Kind::Rate,
                Body::Bolster(k),
                motion,
                Some(base + m),
            );
        }
    }
    v
}
