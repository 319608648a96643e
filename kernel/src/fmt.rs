//! Private logging shim (embassy style): `trace!` … `error!` forward to `defmt` or `log`
//! when exactly one of those features is on, and otherwise compile to a borrow of their
//! arguments so nothing is formatted and no warning about unused values appears.
//!
//! It must live inside this crate: `cfg(feature = …)` in a macro body is evaluated in
//! the crate that expands it, so a shared shim crate would test the caller's features.
#![macro_use]
#![allow(unused_macros)]

#[cfg(all(feature = "defmt", feature = "log"))]
compile_error!(
    "railsim-kernel: features `defmt` and `log` are mutually exclusive; enable at most one"
);

/// Borrows every argument after the format string so that disabled logging still
/// "uses" its values (no `unused_variables` warnings, no evaluation side effects lost).
macro_rules! __unused {
    ($fmt:literal $(, $arg:expr)* $(,)?) => {
        ($(&$arg,)*)
    };
}

macro_rules! trace {
    ($($x:tt)*) => {{
        #[cfg(feature = "defmt")]
        ::defmt::trace!($($x)*);
        #[cfg(feature = "log")]
        ::log::trace!($($x)*);
        #[cfg(not(any(feature = "defmt", feature = "log")))]
        {
            let _ = (__unused!($($x)*));
        }
    }};
}

macro_rules! debug {
    ($($x:tt)*) => {{
        #[cfg(feature = "defmt")]
        ::defmt::debug!($($x)*);
        #[cfg(feature = "log")]
        ::log::debug!($($x)*);
        #[cfg(not(any(feature = "defmt", feature = "log")))]
        {
            let _ = (__unused!($($x)*));
        }
    }};
}

macro_rules! info {
    ($($x:tt)*) => {{
        #[cfg(feature = "defmt")]
        ::defmt::info!($($x)*);
        #[cfg(feature = "log")]
        ::log::info!($($x)*);
        #[cfg(not(any(feature = "defmt", feature = "log")))]
        {
            let _ = (__unused!($($x)*));
        }
    }};
}

macro_rules! warn {
    ($($x:tt)*) => {{
        #[cfg(feature = "defmt")]
        ::defmt::warn!($($x)*);
        #[cfg(feature = "log")]
        ::log::warn!($($x)*);
        #[cfg(not(any(feature = "defmt", feature = "log")))]
        {
            let _ = (__unused!($($x)*));
        }
    }};
}

macro_rules! error {
    ($($x:tt)*) => {{
        #[cfg(feature = "defmt")]
        ::defmt::error!($($x)*);
        #[cfg(feature = "log")]
        ::log::error!($($x)*);
        #[cfg(not(any(feature = "defmt", feature = "log")))]
        {
            let _ = (__unused!($($x)*));
        }
    }};
}
