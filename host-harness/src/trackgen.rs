//! Generating a track record: the kernel's [`Track`] read at every sample position, in
//! either precision, into columns ready for CSV, analysis and plots.

use railsim_kernel::track::defects::DefectParams;
use railsim_kernel::track::geometry::SectionParams;
use railsim_kernel::track::stream::StreamParams;
use railsim_kernel::track::{Track, TrackParams};
use railsim_kernel::{Distance, Real};
use std::io::Write;

/// The CSV header of `railsim track` (SI: metres, radians; README "Track CSV").
pub const HEADER: [&str; 11] = [
    "s",
    "alignment",
    "gauge",
    "vertical",
    "crosslevel",
    "left_lateral",
    "right_lateral",
    "left_vertical",
    "right_vertical",
    "curvature",
    "cant",
];

/// Everything that defines a generated track, owned (f64, SI).
#[derive(Clone, Debug)]
pub struct TrackInput {
    pub sections: Vec<SectionParams>,
    pub rail_centres: f64,
    pub stream: StreamParams,
    pub defects: Vec<DefectParams>,
}

impl TrackInput {
    /// The track of a scenario in SI (not yet validated against the kernel: see
    /// [`TrackInput::validate`]).
    pub fn from_scenario(
        sc: &crate::scenario::Scenario,
        path: &std::path::Path,
    ) -> Result<TrackInput, crate::input::ScenarioError> {
        Ok(TrackInput {
            sections: sc.sections(path)?,
            rail_centres: sc.track.rail_centres.0,
            stream: sc.stream_params(path)?,
            defects: sc.defect_params(path)?,
        })
    }

    /// Builds the kernel track once to validate it, mapping a kernel error to the
    /// scenario field it comes from (`track.sections[i]`, `defects[i]`, `irregularities`).
    pub fn validate(
        &self,
        file: &std::path::Path,
        start: f64,
    ) -> Result<(), crate::input::ScenarioError> {
        use railsim_kernel::track::TrackError;
        let p = TrackParams {
            sections: &self.sections,
            rail_centres: self.rail_centres,
            stream: self.stream,
            defects: &self.defects,
        };
        let Err(e) = Track::<f64, WINDOW>::new_checked(&p, Distance::from_metres(start)) else {
            return Ok(());
        };
        let field = match e {
            TrackError::Geometry(g)
                if g.kind == railsim_kernel::track::geometry::GeometryErrorKind::BadRailCentres =>
            {
                "track.rail_centres".to_string()
            }
            TrackError::Geometry(g) => format!("track.sections[{}]", g.section),
            TrackError::Defect(d) => format!("defects[{}]", d.index),
            TrackError::Stream(_) => "irregularities".to_string(),
        };
        Err(crate::input::ScenarioError {
            file: file.into(),
            line: None,
            column: None,
            field,
            reason: e.to_string(),
        })
    }
}

/// A generated record: `cols[j][k]` is column `HEADER[j]` at sample k, as f64 (exact
/// widening of the f32 values in an f32 run).
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub cols: Vec<Vec<f64>>,
    /// The same samples' raw bits in the run's precision, for hashing.
    pub hash: u64,
}

impl Record {
    pub fn col(&self, name: &str) -> &[f64] {
        let j = HEADER.iter().position(|h| *h == name).unwrap_or(0);
        &self.cols[j]
    }
    pub fn len(&self) -> usize {
        self.cols.first().map(|c| c.len()).unwrap_or(0)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Window capacity used by the harness: generous look-behind/ahead for reads at nodes.
pub const WINDOW: usize = 64;

/// Reads the track at s = start + k·dx, k = 0…n−1, in precision `T`.
pub fn generate<T: Real>(input: &TrackInput, start: f64, n: usize) -> anyhow::Result<Record> {
    let p = TrackParams {
        sections: &input.sections,
        rail_centres: input.rail_centres,
        stream: input.stream,
        defects: &input.defects,
    };
    let dx = Distance::from_metres(input.stream.dx);
    let s0 = Distance::from_metres(start);
    let mut track: Track<T, WINDOW> =
        Track::new_checked(&p, s0).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut cols = vec![Vec::with_capacity(n); HEADER.len()];
    let mut h = railsim_kernel::scalar::Fnv1a::new();
    for k in 0..n {
        let s = Distance(s0.0 + dx.0 * k as i64);
        track
            .advance(s, s)
            .map_err(|e| anyhow::anyhow!("at s = {} m: {e}", s.to_metres::<f64>()))?;
        let tp = track
            .at(s)
            .map_err(|e| anyhow::anyhow!("at s = {} m: {e}", s.to_metres::<f64>()))?;
        let vals: [T; 10] = [
            tp.channels[0].value,
            tp.channels[1].value,
            tp.channels[2].value,
            tp.channels[3].value,
            tp.left_lateral.value,
            tp.right_lateral.value,
            tp.left_vertical.value,
            tp.right_vertical.value,
            tp.geometry.curvature,
            tp.geometry.cant,
        ];
        cols[0].push(s.to_metres::<f64>());
        for (j, v) in vals.iter().enumerate() {
            h.write_real(*v);
            cols[j + 1].push(v.to_f64());
        }
    }
    Ok(Record {
        cols,
        hash: h.finish(),
    })
}

/// Writes a record as CSV to `path`, atomically: a temporary file renamed at the end,
/// so an interrupted run never leaves a file that looks complete.
pub fn write_csv(path: &std::path::Path, rec: &Record, f32_precision: bool) -> anyhow::Result<()> {
    let (tmp, f) = crate::output::create_temp(path)?;
    let r = (|| -> anyhow::Result<()> {
        let mut w = std::io::BufWriter::new(f);
        writeln!(w, "{}", HEADER.join(","))?;
        let mut line = String::new();
        for k in 0..rec.len() {
            line.clear();
            for (j, c) in rec.cols.iter().enumerate() {
                if j > 0 {
                    line.push(',');
                }
                // Shortest round-trip representation in the run's precision.
                if f32_precision && j > 0 {
                    line.push_str(&format!("{}", c[k] as f32));
                } else {
                    line.push_str(&format!("{}", c[k]));
                }
            }
            writeln!(w, "{line}")?;
        }
        w.flush()?;
        Ok(())
    })();
    match r {
        Ok(()) => crate::output::commit_temp(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Samples of a `distance` [m] track record at spacing `dx` [m]: 2 ..= 1e9, else an error
/// naming `run.distance`.
pub fn sample_count(
    file: &std::path::Path,
    distance: f64,
    dx: f64,
) -> Result<usize, crate::input::ScenarioError> {
    let n = (distance / dx).floor();
    if !(n.is_finite() && (2.0..=1e9).contains(&n)) {
        return Err(crate::input::ScenarioError {
            file: file.into(),
            line: None,
            column: None,
            field: "run.distance".into(),
            reason: format!("must give 2 ..= 1e9 samples at dx = {dx} m"),
        });
    }
    Ok(n as usize)
}

/// A spectrum preset in words, for titles ("FRA class 4", not `Fra(4)`).
pub fn spectrum_title(p: Option<railsim_kernel::track::spectrum::Preset>) -> String {
    use railsim_kernel::track::spectrum::Preset;
    match p {
        Some(Preset::Fra(c)) => format!("FRA class {c}"),
        Some(Preset::ErriLow) => "ERRI low disturbance".into(),
        Some(Preset::ErriHigh) => "ERRI high disturbance".into(),
        None => "user spectra".into(),
    }
}
