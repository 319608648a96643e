//! What `railsim run` prints (issue 18): where the output went, each maximum with its
//! wheel, position and time against its limit, the comfort-band accelerations; the hash
//! and counts only with `--verbose` (and always in `--json`, with the limits).

use std::path::Path;
use std::process::Command;

fn railsim(args: &[&str]) -> (String, bool) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let o = Command::new(env!("CARGO_BIN_EXE_railsim"))
        .current_dir(&root)
        .args(args)
        .output()
        .unwrap();
    (String::from_utf8(o.stdout).unwrap(), o.status.success())
}

#[test]
fn the_summary_says_where_what_and_against_which_limit() {
    let dir = std::env::temp_dir().join(format!("railsim-cli-summary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("t43.csv");
    let scenario = "fixtures/scenarios/s2-manchester-t43.toml";
    let (text, ok) = railsim(&["run", scenario, "--out", csv.to_str().unwrap()]);
    assert!(ok, "{text}");
    eprintln!("{text}");
    assert!(
        text.contains(&format!(
            "10800 rows written to {}, units in {}.json",
            csv.display(),
            csv.display()
        )),
        "{text}"
    );
    assert!(!text.contains("hash"), "the hash is for --verbose: {text}");
    assert!(dir.join("t43.csv.json").exists());
    for (label, want) in [
        (
            "max |Y/Q|",
            "0.532  (w3r at s 66.5 m, t 2.393 s)   limit Y/Q 0.8 (EN 14363, R >= 250 m): ok",
        ),
        ("max dQ/Q", "0.310  (w3l at s 61.8 m"),
        ("max |sum Y|", "33.2 kN  (ws3 at s 66.0 m"),
        ("max Q", "114.5 kN  (w3r at s 66.0 m"),
    ] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .unwrap();
        assert!(line.contains(want), "{line}");
    }
    assert!(
        text.contains("Prud'homme 10 kN + P0/3 = 46.4 kN (P0 109.1 kN): ok"),
        "{text}"
    );
    assert!(text.contains("carbody front, 0.4-10 Hz: ay rms"), "{text}");
    let (verbose, _) = railsim(&["run", scenario, "-v"]);
    assert!(
        verbose.contains("21600 steps, 10800 output rows, hash 0fbfa2d04d0f3fc0"),
        "{verbose}"
    );
    assert!(verbose.contains("no output file"), "{verbose}");
    let (json, _) = railsim(&["run", scenario, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["summary"]["hash"], "0fbfa2d04d0f3fc0");
    let limits = v["limits"].as_array().unwrap();
    assert_eq!(limits.len(), 4);
    assert_eq!(limits[0]["peak"]["at"], "w3r");
    assert_eq!(limits[0]["exceeded"], false);
    assert!(v["comfort"]["ay_band_rms"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `railsim run --plot` draws one panel per unit in engineering scale (issue 18: Y/Q and
/// ΣY shared a "value [SI]" axis): quotients [-], forces [kN], displacements [mm] give
/// three stacked panels, 80 + 3 × 330 px high.
#[test]
fn run_plots_one_panel_per_unit() {
    let dir = std::env::temp_dir().join(format!("railsim-cli-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("t43.png");
    let (text, ok) = railsim(&[
        "run",
        "fixtures/scenarios/s2-manchester-t43.toml",
        "--plot",
        png.to_str().unwrap(),
        "--channels",
        "w1r_yq,w1l_yq,ws1_sum_y,ws1_y,w1r_q",
    ]);
    assert!(ok, "{text}");
    assert_eq!(
        railsim_harness::plot::png_size(&png).unwrap(),
        (1400, 80 + 3 * 330)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `railsim track --plot` (issue 18): the whole record, the PSD against wavenumber and
/// against wavelength (three panels, 1400 × 1500 px), the title in words, and the text
/// says which wavelength band its RMS covers.
#[test]
fn track_plot_and_rms_say_what_they_show() {
    use railsim_harness::trackgen::spectrum_title;
    use railsim_kernel::track::spectrum::Preset;
    assert_eq!(spectrum_title(Some(Preset::Fra(4))), "FRA class 4");
    assert_eq!(
        spectrum_title(Some(Preset::ErriLow)),
        "ERRI low disturbance"
    );
    let dir = std::env::temp_dir().join(format!("railsim-cli-track-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("track.png");
    let (text, ok) = railsim(&[
        "track",
        "fixtures/scenarios/track-fra4-tangent.toml",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(
        text.contains("rms: of the record, wavelengths 0.50 m (2 dx) to 10000 m (its length)"),
        "{text}"
    );
    assert_eq!(railsim_harness::plot::png_size(&png).unwrap(), (1400, 1500));
    let _ = std::fs::remove_dir_all(&dir);
}
