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

macro_rules! shim {
    ($name:ident, $d:tt) => {
        macro_rules! $name {
                            ($d($d x:tt)*) => {{
                                #[cfg(feature = "defmt")]
                                ::defmt::$name!($d($d x)*);
                                #[cfg(feature = "log")]
                                ::log::$name!($d($d x)*);
                                #[cfg(not(any(feature = "defmt", feature = "log")))]
                                {
                                    let _ = (__unused!($d($d x)*));
                                }
                            }};
                        }
    };
}

/// Borrows every argument after the format string so that disabled logging still
/// "uses" its values (no `unused_variables` warnings, no evaluation side effects lost).
macro_rules! __unused {
    ($fmt:literal $(, $arg:expr)* $(,)?) => {
        ($(&$arg,)*)
    };
}

shim!(trace, $);
shim!(debug, $);
shim!(info, $);
shim!(warn, $);
shim!(error, $);
