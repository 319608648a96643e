//! Input files and what is wrong with them, below everything that reads them: the size
//! limit and reader of every input file ([`read_input`]), the error that names a file,
//! its position and field ([`ScenarioError`]), bad command-line input
//! ([`InputError`]), the exit status they map to ([`exit_code`]), and the byte hash that
//! identifies a file's content ([`fnv1a_bytes`]).

use std::path::{Path, PathBuf};

/// A scenario error: file, position, field path, reason.
#[derive(Debug)]
pub struct ScenarioError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub field: String,
    pub reason: String,
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for ScenarioError {}

/// The largest input file the harness reads (scenario, campaign, vehicle file, profile
/// table) [bytes]: 16 MiB, some thousand times the largest real one. Checked while
/// reading, before parsing: a 50 MB file of unknown keys cost 1.3 GB of memory to parse.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Reads a UTF-8 input file of at most [`MAX_INPUT_BYTES`] (reading stops one byte past
/// the limit: a larger file is an error, whatever its size).
pub fn read_input(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path)?;
    let mut text = String::new();
    f.take(MAX_INPUT_BYTES + 1).read_to_string(&mut text)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "larger than 16 MiB, the limit for input files",
        ));
    }
    Ok(text)
}

/// Bad command-line input (exit code 2), e.g. `update` under `CI`, no scenarios found.
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for InputError {}

/// The `railsim` exit status of an error: 2 for bad input (an [`InputError`] or a
/// [`ScenarioError`]: a file, field or argument the user can fix), 1 for
/// anything else. `main` uses it, and so can tests of the library's commands.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<ScenarioError>().is_some() || e.downcast_ref::<InputError>().is_some() {
        2
    } else {
        1
    }
}

/// FNV-1a 64 over bytes (the scenario file's hash).
pub fn fnv1a_bytes(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}
