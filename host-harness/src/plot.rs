//! PNG plots (plotters, bitmap backend) for profiles and spectra.
//!
//! Text is rendered with DejaVu Sans, embedded from
//! `fixtures/fonts/DejaVuSans.ttf` (Bitstream Vera / DejaVu licence, see
//! `fixtures/fonts/LICENSE-DejaVu.txt`) and registered once as plotters'
//! `"sans-serif"` family, so no system font lookup is needed.
//!
//! All functions return errors instead of panicking: mismatched `x`/`y`
//! lengths are rejected, non-finite points are skipped, and on logarithmic
//! axes non-positive values are skipped as well.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Result, anyhow, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One named curve: `y[i]` against `x[i]`.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates, as many as `x`.
    pub y: &'a [f64],
}

const FONT: &str = "sans-serif";
static DEJAVU_SANS: &[u8] = include_bytes!("../../fixtures/fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters exactly once; later calls return
/// the outcome of the first.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS)
                .map_err(|_| "embedded DejaVuSans.ttf could not be parsed".to_string())
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("{e:?}")
}

/// Most points drawn per curve: curves are reduced to a min/max envelope of
/// this many points (two per bucket), which is visually lossless at these
/// image widths.
const MAX_POINTS: usize = 6000;

/// Finite points of `s` (with `y` multiplied by `y_scale`), optionally only
/// those with positive coordinates, reduced to at most [`MAX_POINTS`].
fn points(s: &Series, y_scale: f64, positive_only: bool) -> Result<Vec<(f64, f64)>> {
    ensure!(
        s.x.len() == s.y.len(),
        "series '{}': x has {} points but y has {}",
        s.name,
        s.x.len(),
        s.y.len()
    );
    let pts: Vec<(f64, f64)> =
        s.x.iter()
            .zip(s.y)
            .map(|(&x, &y)| (x, y * y_scale))
            .filter(|&(x, y)| {
                x.is_finite() && y.is_finite() && (!positive_only || (x > 0.0 && y > 0.0))
            })
            .collect();
    Ok(decimate(pts, MAX_POINTS))
}

/// Min/max envelope decimation in index order: each bucket of consecutive
/// points contributes its lowest and highest point (in their original order).
fn decimate(pts: Vec<(f64, f64)>, max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if pts.len() <= max_points {
        return pts;
    }
    let chunk = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for c in pts.chunks(chunk) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in c.iter().enumerate() {
            if p.1 < c[lo].1 {
                lo = i;
            }
            if p.1 > c[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(c[a]);
        if b != a {
            out.push(c[b]);
        }
    }
    out
}

/// Linear axis range covering `vals` with 3 % padding (a unit range around a
/// single value, `0..1` when empty).
fn linear_range(vals: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    if hi - lo <= f64::EPSILON * lo.abs().max(hi.abs()).max(1e-300) {
        let half = if lo == 0.0 { 0.5 } else { 0.5 * lo.abs() };
        return (lo - half)..(hi + half);
    }
    let pad = 0.03 * (hi - lo);
    (lo - pad)..(hi + pad)
}

/// Logarithmic axis range covering the positive `vals`, padded by 10 % in
/// the log (at least a factor 10 wide; `1..10` when empty).
fn log_range(vals: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = vals
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return 1.0..10.0;
    }
    let (mut l, mut h) = (lo.log10(), hi.log10());
    if h - l < 1.0 {
        let mid = 0.5 * (l + h);
        l = mid - 0.5;
        h = mid + 0.5;
    }
    let pad = 0.05 * (h - l);
    10f64.powf(l - pad)..10f64.powf(h + pad)
}

fn colour(i: usize) -> RGBColor {
    // Colour-blind-friendly qualitative palette (Okabe–Ito), then Palette99.
    const OKABE_ITO: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(120, 120, 120),
    ];
    match OKABE_ITO.get(i) {
        Some(c) => *c,
        None => {
            let (r, g, b) = Palette99::pick(i).rgb();
            RGBColor(r, g, b)
        }
    }
}

/// Target curves: the first black, the others in dark palette colours;
/// all drawn thick and dashed.
fn target_colour(i: usize) -> RGBColor {
    if i == 0 {
        BLACK
    } else {
        let RGBColor(r, g, b) = colour(i - 1);
        RGBColor(r / 2, g / 2, b / 2)
    }
}

fn prepare(path: &Path) -> Result<()> {
    ensure_font()?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| anyhow!("creating {}: {e}", dir.display()))?;
    }
    Ok(())
}

/// Draws the profile panel: deviation in mm against distance in m.
fn profile_panel(area: &DrawingArea<BitMapBackend, Shift>, profiles: &[Series]) -> Result<()> {
    let data = profiles
        .iter()
        .map(|s| points(s, 1000.0, false))
        .collect::<Result<Vec<_>>>()?;
    let xr = linear_range(data.iter().flatten().map(|p| p.0));
    let yr = linear_range(data.iter().flatten().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption("profiles", (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xr, yr)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("s [m]")
        .y_desc("deviation [mm]")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(plot_err)?;
    for (i, (s, pts)) in profiles.iter().zip(data).enumerate() {
        let c = colour(i);
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(1)))
            .map_err(plot_err)?
            .label(s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
    }
    if !profiles.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_err)?;
    }
    Ok(())
}

/// Draws the log–log PSD panel.
fn psd_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    est: &[Series],
    target: &[Series],
) -> Result<()> {
    let est_pts = est
        .iter()
        .map(|s| points(s, 1.0, true))
        .collect::<Result<Vec<_>>>()?;
    let tgt_pts = target
        .iter()
        .map(|s| points(s, 1.0, true))
        .collect::<Result<Vec<_>>>()?;
    let all = || est_pts.iter().chain(&tgt_pts).flatten();
    let xr = log_range(all().map(|p| p.0));
    let yr = log_range(all().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption("power spectral density", (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("wavenumber Ω [rad/m]")
        .y_desc("S [m²/(rad/m)]")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(plot_err)?;
    for (i, (s, pts)) in est.iter().zip(est_pts).enumerate() {
        let c = colour(i);
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(1)))
            .map_err(plot_err)?
            .label(s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
    }
    for (i, (s, pts)) in target.iter().zip(tgt_pts).enumerate() {
        let c = target_colour(i);
        chart
            .draw_series(DashedLineSeries::new(pts, 12, 6, c.stroke_width(3)))
            .map_err(plot_err)?
            .label(s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
    }
    if !est.is_empty() || !target.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(plot_err)?;
    }
    Ok(())
}

/// Writes a 1400×1000 PNG to `path`: on top the `profiles` against distance
/// s [m] (values in m, shown in mm), below the log–log PSD S [m²/(rad/m)]
/// against wavenumber Ω [rad/m], `psd_est` as thin lines and each of
/// `psd_target` as a thick dashed line (the first one black). Missing parent
/// directories are created.
pub fn profile_and_psd(
    path: &Path,
    title: &str,
    profiles: &[Series],
    psd_est: &[Series],
    psd_target: &[Series],
) -> Result<()> {
    prepare(path)?;
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let body = root.titled(title, (FONT, 28)).map_err(plot_err)?;
    let (top, bottom) = body.split_vertically(body.relative_to_height(0.42));
    profile_panel(&top, profiles)?;
    psd_panel(&bottom, psd_est, psd_target)?;
    root.present()
        .map_err(|e| anyhow!("writing {}: {e:?}", path.display()))
}

/// Writes a simple 1400×600 PNG with one line per series (linear axes).
/// Missing parent directories are created.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    prepare(path)?;
    let data = series
        .iter()
        .map(|s| points(s, 1.0, false))
        .collect::<Result<Vec<_>>>()?;
    let root = BitMapBackend::new(path, (1400, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let xr = linear_range(data.iter().flatten().map(|p| p.0));
    let yr = linear_range(data.iter().flatten().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 26))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xr, yr)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(plot_err)?;
    for (i, (s, pts)) in series.iter().zip(data).enumerate() {
        let c = colour(i);
        // Wide strokes on many short, steep segments leave gaps in plotters'
        // bitmap rasteriser, so dense curves are drawn 1 px wide.
        let width = if pts.len() > 700 { 1 } else { 2 };
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(width)))
            .map_err(plot_err)?
            .label(s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
    }
    if !series.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(plot_err)?;
    }
    root.present()
        .map_err(|e| anyhow!("writing {}: {e:?}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file_len(p: &Path) -> u64 {
        std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
    }

    #[test]
    fn writes_both_plots() {
        // Kept after the test for inspection; overwritten on every run.
        let dir = std::env::temp_dir().join("railsim-harness-plot-test");
        let n = 4000;
        let dx = 0.25;
        let s: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
        let left: Vec<f64> = s
            .iter()
            .map(|&x| 2e-3 * (0.3 * x).sin() + 5e-4 * (2.1 * x).cos())
            .collect();
        let right: Vec<f64> = s.iter().map(|&x| 1.5e-3 * (0.25 * x + 1.0).sin()).collect();
        let omega: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect(); // includes Ω = 0
        let est: Vec<f64> = omega
            .iter()
            .map(|&w| 1e-6 / (0.1 + w * w) * (1.0 + 0.3 * (7.0 * w).sin()))
            .collect();
        let target: Vec<f64> = omega.iter().map(|&w| 1e-6 / (0.1 + w * w)).collect();

        let p1 = dir.join("profile_and_psd.png");
        profile_and_psd(
            &p1,
            "test: profiles and PSD",
            &[
                Series {
                    name: "left rail",
                    x: &s,
                    y: &left,
                },
                Series {
                    name: "right rail",
                    x: &s,
                    y: &right,
                },
            ],
            &[Series {
                name: "Welch estimate",
                x: &omega,
                y: &est,
            }],
            &[Series {
                name: "target",
                x: &omega,
                y: &target,
            }],
        )
        .unwrap();
        let p2 = dir.join("lines.png");
        lines(
            &p2,
            "test: lines",
            "s [m]",
            "y [m]",
            &[Series {
                name: "left",
                x: &s,
                y: &left,
            }],
        )
        .unwrap();

        let (l1, l2) = (file_len(&p1), file_len(&p2));
        eprintln!("{}: {l1} B, {}: {l2} B", p1.display(), p2.display());
        // A 1400×1000 (1400×600) PNG with text and curves compresses to tens
        // of kB; a blank or failed image would be far below 10 kB.
        assert!(l1 > 10_000, "{} is only {l1} bytes", p1.display());
        assert!(l2 > 10_000, "{} is only {l2} bytes", p2.display());

        // Mismatched lengths are an error, not a panic.
        let bad = lines(
            &dir.join("bad.png"),
            "bad",
            "x",
            "y",
            &[Series {
                name: "bad",
                x: &s,
                y: &left[..10],
            }],
        );
        assert!(bad.is_err());
    }
}
