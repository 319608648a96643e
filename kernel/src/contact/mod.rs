//! Wheel–rail contact (being written).
