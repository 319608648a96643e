//! `railsim run --out FILE.parquet`: the file holds every output row of every channel in
//! the run's precision, bit for bit — the FNV-1a hash recomputed from the file equals the
//! run's hash — and appears only under its final name (no `.partial` left).

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use railsim_harness::runner;
use railsim_harness::scenario::Scenario;
use railsim_kernel::scalar::Fnv1a;
use std::path::Path;

fn check<T: railsim_kernel::Real>(widen: fn(&Field) -> Option<u64>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/s2-manchester-t43.toml");
    let sc = Scenario::load(&path).unwrap();
    let out = std::env::temp_dir().join(format!(
        "railsim-out-{}-{}.parquet",
        T::NAME,
        std::process::id()
    ));
    let s = runner::run::<T>(&sc, &path, Some(&out)).unwrap();
    assert_eq!(
        railsim_harness::output::temps_of(&out),
        Vec::<std::path::PathBuf>::new()
    );
    let r = SerializedFileReader::new(std::fs::File::open(&out).unwrap()).unwrap();
    let meta = r.metadata().file_metadata();
    assert_eq!(meta.num_rows() as u64, s.rows);
    assert_eq!(
        meta.schema_descr().num_columns(),
        railsim_kernel::sim::N_CHANNELS
    );
    assert_eq!(meta.schema_descr().column(13).name(), "w1l_yq");
    let mut h = Fnv1a::new();
    let mut rows = 0u64;
    for row in r.get_row_iter(None).unwrap() {
        let row = row.unwrap();
        for (_, f) in row.get_column_iter() {
            h.write_u64(widen(f).expect("a float column of the run's precision"));
        }
        rows += 1;
    }
    assert_eq!(rows, s.rows);
    // Bit-exact: the same 64-bit hash as the run itself computed.
    assert_eq!(format!("{:016x}", h.finish()), s.hash, "{}", T::NAME);
    let side = railsim_harness::output::sidecar_path(&out);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&side).unwrap()).unwrap();
    assert_eq!(v["format"], "parquet");
    assert_eq!(v["precision"], T::NAME);
    let _ = std::fs::remove_file(out);
    let _ = std::fs::remove_file(side);
}

/// The units sidecar (issue 18): `FILE.csv.json` beside the CSV, one entry per column in
/// the header's order with the channel's unit and description; a run that fails writes
/// neither file.
#[test]
fn csv_output_has_a_units_sidecar() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/s3-uicz-r600-cat2.toml");
    let sc = Scenario::load(&path).unwrap();
    let dir = std::env::temp_dir().join(format!("railsim-sidecar-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("run.csv");
    runner::run::<f32>(&sc, &path, Some(&out)).unwrap();
    let side = dir.join("run.csv.json");
    assert_eq!(railsim_harness::output::sidecar_path(&out), side);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&side).unwrap()).unwrap();
    assert_eq!(
        (&v["format"], &v["precision"], &v["file"]),
        (&"csv".into(), &"f32".into(), &"run.csv".into())
    );
    let header = std::fs::read_to_string(&out).unwrap();
    let names: Vec<&str> = header.lines().next().unwrap().split(',').collect();
    let cols = v["columns"].as_array().unwrap();
    assert_eq!(cols.len(), railsim_kernel::sim::N_CHANNELS);
    for ((c, n), (name, unit, about)) in cols.iter().zip(&names).zip(railsim_kernel::sim::CHANNELS)
    {
        assert_eq!((c["name"].as_str(), *n), (Some(name), name));
        assert_eq!(c["unit"].as_str(), Some(unit));
        assert_eq!(c["description"].as_str(), Some(about));
    }
    let w1l_q = cols.iter().find(|c| c["name"] == "w1l_q").unwrap();
    assert_eq!(w1l_q["unit"], "N");
    // A failed run (a step beyond the stability limit is refused before any step) leaves
    // no file and no sidecar.
    let bad = std::fs::read_to_string(&path)
        .unwrap()
        .replace("dt = \"0.25 ms\"", "dt = \"5 ms\"");
    assert!(bad.contains("dt = \"5 ms\""), "the fixture's step");
    let sc = Scenario::parse(&bad, &path).unwrap();
    let out2 = dir.join("failed.csv");
    assert!(runner::run::<f64>(&sc, &path, Some(&out2)).is_err());
    assert!(!out2.exists() && !dir.join("failed.csv.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn parquet_output_is_bit_exact_in_both_precisions() {
    use railsim_kernel::scalar::canonical_bits;
    check::<f64>(|f| match f {
        Field::Double(v) => Some(canonical_bits(*v)),
        _ => None,
    });
    check::<f32>(|f| match f {
        Field::Float(v) => Some(canonical_bits(*v)),
        _ => None,
    });
}
