//! State layout of the four-axle vehicle: where each body's coordinates, rates and the
//! contact energy sit in the state vector of length [`N`], and the plausibility envelope
//! of every entry.

/// State length.
pub const N: usize = 111;
/// Carbody: y, z, φ, θ, ψ at 0..5, their rates at 5..10.
pub const CARBODY: usize = 0;
/// Bogie k (0 front, 1 rear): same layout as the carbody.
pub const fn bogie(k: usize) -> usize {
    10 + 10 * k
}
/// Wheelset i (0…3 from the front): y, z, φ, ψ at 0..4, rates at 4..8, spin perturbation ω at 8.
pub const fn wheelset(i: usize) -> usize {
    30 + 9 * i
}
/// Rail under wheel j = 2i (left) or 2i + 1 (right): y, z, ẏ, ż.
pub const fn rail(j: usize) -> usize {
    66 + 4 * j
}
/// Accumulated contact energy [J].
pub const ENERGY: usize = 98;
/// Internal displacement of yaw damper (bogie k, side 0 left / 1 right) when it has a
/// series stiffness [m].
pub const fn yaw_damper(k: usize, side: usize) -> usize {
    99 + 2 * k + side
}
/// Bolster of bogie k: lateral y, yaw ψ (in the carbody frame at the bogie centre), and
/// their rates (zero when the vehicle has no bolsters).
pub const fn bolster(k: usize) -> usize {
    103 + 4 * k
}

const _: () = assert!(bolster(1) + 4 == N && yaw_damper(1, 1) + 1 == bolster(0));

/// The plausibility envelope of state entry `i` (layout above; see [`crate::envelope`]):
/// what a restored state is checked against (`SimState::check`).
pub const fn state_envelope(i: usize) -> crate::envelope::Envelope {
    use crate::envelope::{
        STATE_ANGLE as A, STATE_ANGULAR_RATE as W, STATE_DISPLACEMENT as D, STATE_ENERGY,
        STATE_VELOCITY as V,
    };
    // A body (carbody, bogie): y, z, φ, θ, ψ, then their rates.
    const BODY: [crate::envelope::Envelope; 10] = [D, D, A, A, A, V, V, W, W, W];
    // A wheelset: y, z, φ, ψ, their rates, the spin perturbation.
    const WHEELSET: [crate::envelope::Envelope; 9] = [D, D, A, A, V, V, W, W, W];
    // A bolster: y, ψ, their rates.
    const BOLSTER: [crate::envelope::Envelope; 4] = [D, A, V, W];
    match i {
        0..30 => BODY[i % 10],
        30..66 => WHEELSET[(i - 30) % 9],
        // Rails: y, z, ẏ, ż.
        66..98 => {
            if (i - 66) % 4 < 2 {
                D
            } else {
                V
            }
        }
        ENERGY => STATE_ENERGY,
        // Yaw-damper internal displacements.
        99..103 => D,
        _ => BOLSTER[(i - 103) % 4],
    }
}
