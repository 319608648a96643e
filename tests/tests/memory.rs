//! The simulation's memory is its `size_of` (no heap): issue target ≤ 16 KiB for the full
//! vehicle in f32 with a 128-sample irregularity window, so it fits next to an
//! application in a 64 KiB part's RAM.

use railsim_kernel::lateral::LateralSimulation;
use railsim_kernel::sim::Simulation;

#[test]
fn full_simulation_fits_16_kib_in_f32() {
    let sizes = [
        size_of::<Simulation<f32, 128>>(),
        size_of::<Simulation<f64, 128>>(),
        size_of::<LateralSimulation<f32, 128>>(),
        size_of::<LateralSimulation<f64, 128>>(),
    ];
    eprintln!(
        "size_of: full f32 {} B, full f64 {} B, reduced f32 {} B, reduced f64 {} B",
        sizes[0], sizes[1], sizes[2], sizes[3]
    );
    assert!(sizes[0] <= 16 * 1024, "{}", sizes[0]);
    // f64 doubles every float: at most twice the f32 size plus the integer fields.
    assert!(sizes[1] <= 2 * sizes[0] + 256);
    assert!(sizes[2] < sizes[0]);
}
