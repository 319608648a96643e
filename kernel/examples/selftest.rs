//! The kernel's self-test hashes, printed exactly as `railsim selftest` and the firmware
//! image print them, from the kernel alone: `cargo run -p railsim-kernel --example
//! selftest [--features fast-math]`. tests/cortex-m/run.sh compares the fast-math
//! firmware image with this example built with the same feature (the harness is not
//! rebuilt for it).
use railsim_kernel::selftest;

fn main() {
    let lines: [(&str, Option<u64>); 8] = [
        ("stream f32", selftest::stream_hash::<f32>()),
        ("vehicle f32", selftest::vehicle_hash::<f32>()),
        ("stream f64", selftest::stream_hash::<f64>()),
        ("vehicle f64", selftest::vehicle_hash::<f64>()),
        ("lateral f32", selftest::lateral_hash::<f32>()),
        ("lateral f64", selftest::lateral_hash::<f64>()),
        ("math f32", Some(selftest::math_hash::<f32>())),
        ("math f64", Some(selftest::math_hash::<f64>())),
    ];
    for (name, h) in lines {
        match h {
            Some(h) => println!("selftest {name} {h:016x}"),
            None => {
                eprintln!("selftest {name}: computation failed");
                std::process::exit(1);
            }
        }
    }
}
