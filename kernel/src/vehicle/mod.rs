//! The four-axle vehicle: parameters ([`params`]), state layout and equations of motion
//! ([`model`]).
//!
//! Frame: each body is described relative to the track-following frame at its own
//! distance s along the centreline (x forward, y left, z up, rolled by the cant), with
//! small rotations φ (roll), θ (pitch), ψ (yaw). The frame moves at the speed V along
//! the curve, so every body feels the unbalanced lateral acceleration
//! a_u = V²κ·cos φ_t − g·sin φ_t and the vertical g·cos φ_t + V²κ·sin φ_t, and the yaw
//! acceleration V²·dκ/ds of its frame. Bodies at different s see each other through the
//! relative heading Δθ, lateral offset Δy (Simpson's rule on the heading, exact for the
//! clothoid) and twist Δφ of their frames.
//!
//! State zero is the static equilibrium on level tangent track: suspension and contact
//! forces carry constant preloads that balance gravity, so a run on smooth track starts
//! without a settling transient and ΔQ/Q starts at zero.

pub mod characteristic;
pub mod model;
pub mod params;

// The parts of `model` by concept; their public items are re-exported from `model`.
mod construction;
mod inputs;
mod kinematics;
mod layout;
mod outputs;
mod stability;
mod wheel_contact;
