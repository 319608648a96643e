//! Parquet output (placeholder until the writer lands): refuses with a clear error.

use railsim_kernel::Real;
use railsim_kernel::sim::N_CHANNELS;

pub struct ParquetSink;

impl ParquetSink {
    pub fn new(_f: std::fs::File, _single: bool) -> anyhow::Result<Self> {
        anyhow::bail!("Parquet output is not available in this build; use a .csv file")
    }
    pub fn row<T: Real>(&mut self, _vals: &[T; N_CHANNELS]) -> anyhow::Result<()> {
        Ok(())
    }
    pub fn finish(self) -> anyhow::Result<()> {
        Ok(())
    }
}
