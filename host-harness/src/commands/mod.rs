//! The `railsim` subcommands, one file per family; `main.rs` parses the command line and
//! dispatches here.

/// Prints a line to stdout. A closed pipe (`railsim channels | head`) ends the program
/// quietly with success instead of panicking like `println!`.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to stdout: {e}");
            std::process::exit(1);
        }
    }};
}

pub mod bench;
pub mod campaign;
pub mod compare;
pub mod curving;
pub mod export;
pub mod golden;
pub mod info;
pub mod modes;
pub mod profiles;
pub mod run;
pub mod soak;
pub mod track;
pub mod vehicle;
