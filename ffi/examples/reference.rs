//! Prints the hashes of the C example's run computed directly on the kernel, in the
//! format `tests/c/example.c` prints them (`tests/c/run.sh` compares the lines).

fn main() -> std::process::ExitCode {
    let (Some(h64), Some(h32)) = (
        railsim_ffi::reference_hash::<f64>(),
        railsim_ffi::reference_hash::<f32>(),
    ) else {
        eprintln!("reference run failed");
        return std::process::ExitCode::FAILURE;
    };
    println!("hash f64 {h64:016x}");
    println!("hash f32 {h32:016x}");
    std::process::ExitCode::SUCCESS
}
