//! Per-step inputs of the vehicle model: speed, acceleration, traction torque, friction,
//! external body loads and injected suspension faults.

use crate::scalar::Real;

/// Per-step inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs<T: Real> {
    /// Speed V [m/s] (held over the step).
    pub speed: T,
    /// dV/dt [m/s²] (enters the spin equation as −I_y·V̇/r₀).
    pub accel: T,
    /// Traction (+) / braking (−) torque per wheelset [N·m].
    pub torque: [T; 4],
    /// Coefficient of friction per wheel (2i left, 2i + 1 right) [1]; `None` = the
    /// vehicle's parameter (and the simulation's adhesion zones).
    pub friction: Option<[T; 8]>,
    /// External loads on the carbody (0) and the front (1) and rear (2) bogie frames,
    /// e.g. active-suspension actuators: (lateral force [N], vertical force [N], roll,
    /// pitch, yaw moment [N·m]) at the centre of mass, in the body's track-following frame
    /// (+y left, +z up). An actuator between two bodies is a pair of opposite loads.
    pub body_loads: [[T; 5]; 3],
    /// Element failures (fault injection; default: none).
    pub faults: Faults,
}

/// Failed suspension elements, injected through [`Inputs`] (a rig's fault scenarios:
/// switch them on at any step, off again at any later one). Bit b of a mask is one
/// element: an axlebox b = 2i + s of wheelset i, a bogie side b = 2k + s of bogie k
/// (s = 0 left, 1 right, in the direction of travel). 0 = healthy. A failed element
/// exerts no force at all; the rest of the vehicle carries what it carried.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Faults {
    /// Broken primary springs, bits 0–7: no stiffness in any direction and no share of
    /// the static preload (the coil is gone: the corner drops onto the others).
    pub primary_spring: u8,
    /// Failed primary dampers (no damping in any direction), bits 0–7.
    pub primary_damper: u8,
    /// Failed secondary dampers (no damping in any direction, linear or not), bits 0–3.
    pub secondary_damper: u8,
    /// Failed yaw dampers (no force; a series stiffness's internal state is frozen),
    /// bits 0–3.
    pub yaw_damper: u8,
}

impl Faults {
    /// No failure.
    pub const NONE: Faults = Faults {
        primary_spring: 0,
        primary_damper: 0,
        secondary_damper: 0,
        yaw_damper: 0,
    };

    /// Only existing elements are named (bogie-side masks use bits 0–3).
    pub const fn valid(&self) -> bool {
        self.secondary_damper < 16 && self.yaw_damper < 16
    }

    /// Packed in one word (C ABI, FMU, snapshots): byte 0 `primary_spring`, 1
    /// `primary_damper`, 2 `secondary_damper`, 3 `yaw_damper`.
    pub const fn to_word(self) -> u32 {
        u32::from_le_bytes([
            self.primary_spring,
            self.primary_damper,
            self.secondary_damper,
            self.yaw_damper,
        ])
    }

    /// Inverse of [`Faults::to_word`] (check [`Faults::valid`] after).
    pub const fn from_word(w: u32) -> Faults {
        let [a, b, c, d] = w.to_le_bytes();
        Faults {
            primary_spring: a,
            primary_damper: b,
            secondary_damper: c,
            yaw_damper: d,
        }
    }

    /// The two bits (left, right) of the pair starting at bit `2n` of `mask`.
    #[inline]
    pub(crate) const fn pair(mask: u8, n: usize) -> u8 {
        (mask >> ((2 * n) & 6)) & 3
    }

    /// Whether element `bit` of `mask` has failed.
    #[inline]
    pub(crate) const fn has(mask: u8, bit: usize) -> bool {
        (mask >> (bit & 7)) & 1 == 1
    }
}
