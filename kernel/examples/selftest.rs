//! The kernel's self-test hashes, printed exactly as `railsim selftest` and the firmware
//! image print them, from the kernel alone: `cargo run -p railsim-kernel --example
//! selftest [--features fast-math]`. tests/cortex-m/run.sh compares the fast-math
//! firmware image with this example built with the same feature (the harness is not
//! rebuilt for it).
use railsim_kernel::selftest;

fn main() {
    for (name, h) in selftest::hashes() {
        match h {
            Some(h) => println!("selftest {name} {h:016x}"),
            None => {
                eprintln!("selftest {name}: computation failed");
                std::process::exit(1);
            }
        }
    }
}
