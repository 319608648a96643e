//! Fixed-step integrators (being written).
