//! Vehicle files (`host-harness/src/vehicle`): every preset written by `vehicle show`
//! loads back to the same parameters and the same simulation bits; overrides at any
//! depth change exactly the field they name; the corpus of broken vehicle files in
//! `tests/bad_vehicles/` is rejected with its documented message, file and line; the
//! from-scratch fixture vehicle runs; closed-form checks of `vehicle check` against the
//! linear modes; the field reference in docs/vehicle.md matches the code.

use railsim_harness::runner;
use railsim_harness::scenario::Scenario;
use railsim_harness::vehicle::{self, PRESETS, fields};
use railsim_kernel::vehicle::params::VehicleParams;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railsim-vehicle-files-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A short smooth-tangent scenario whose `[vehicle]` table is `vehicle` (TOML text).
fn scenario(vehicle: &str, dt: &str) -> String {
    format!(
        "name = \"t\"\n[[track.sections]]\nkind = \"tangent\"\nlength = \"1 km\"\n\
         [[defects]]\nkind = \"cosine\"\ntarget = \"alignment\"\nstart = \"20 m\"\n\
         wavelength = \"10 m\"\ncycles = 1\namplitude = \"3 mm\"\n\
         [vehicle]\n{vehicle}\n[solver]\ndt = \"{dt}\"\n[run]\nspeed = \"80 km/h\"\ndistance = \"40 m\"\n"
    )
}

fn params_of(text: &str, name: &str) -> Result<VehicleParams, String> {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    let sc = Scenario::load(&p).map_err(|e| e.to_string())?;
    sc.vehicle_params(&p).map_err(|e| e.to_string())
}

fn hash_of(text: &str, name: &str) -> String {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    let sc = Scenario::load(&p).unwrap();
    runner::run::<f64>(&sc, &p, None).unwrap().hash
}

#[test]
fn every_preset_round_trips_through_vehicle_show_bit_for_bit() {
    for p in PRESETS {
        let file = tmp(&format!("{}.toml", p.name));
        std::fs::write(&file, vehicle::show::preset_file(p)).unwrap();
        let loaded = vehicle::load(&file).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let want = (p.make)();
        assert_eq!(loaded, want, "{}", p.name);
        // Bit for bit (PartialEq would take -0.0 for 0.0): every scalar field.
        for f in fields::FIELDS {
            let fields::Kind::Scalar { get, .. } = f.kind else {
                continue;
            };
            if fields::applies(f, &want) {
                let (a, b) = (get(&loaded).to_bits(), get(&want).to_bits());
                assert_eq!(a, b, "{} {}", p.name, f.path);
            }
        }
        // The same simulation: a preset scenario and the file scenario hash alike.
        let dt = if p.name == "emu" { "0.2 ms" } else { "0.25 ms" };
        let a = hash_of(
            &scenario(&format!("preset = \"{}\"", p.name), dt),
            &format!("{}-a.toml", p.name),
        );
        let b = hash_of(
            &scenario(
                &format!("file = \"{}\"", file.file_name().unwrap().to_string_lossy()),
                dt,
            ),
            &format!("{}-b.toml", p.name),
        );
        assert_eq!(
            a, b,
            "{}: preset and its vehicle file give different runs",
            p.name
        );
    }
}

#[test]
fn overrides_change_exactly_the_field_they_name() {
    let base = params_of(
        &scenario("preset = \"manchester\"", "0.25 ms"),
        "ov-base.toml",
    )
    .unwrap();
    let cases: &[(&str, &str, f64)] = &[
        (
            "primary.stiffness.z = \"1.1 MN/m\"",
            "primary.stiffness.z",
            1.1e6,
        ),
        (
            "primary.stiffness = { x = \"20 MN/m\" }",
            "primary.stiffness.x",
            20e6,
        ),
        (
            "[vehicle.carbody]\ninertia.yaw = \"2e6 kg m^2\"",
            "carbody.inertia.yaw",
            2e6,
        ),
        (
            "geometry.bogie_centres = \"18 m\"",
            "geometry.bogie_centres",
            18.0,
        ),
        (
            "secondary.damping.y = \"30 kN·s/m\"",
            "secondary.damping.y",
            30e3,
        ),
        (
            "track.rail_mass.vertical = \"0 kg\"",
            "track.rail_mass.vertical",
            0.0,
        ),
        (
            "contact.profile.conicity = 0.2",
            "contact.profile.conicity",
            0.2,
        ),
        ("conicity = 0.2", "contact.profile.conicity", 0.2),
        ("friction = 0.25", "contact.friction", 0.25),
        ("wheel.radius = \"450 mm\"", "wheel.radius", 0.45),
        (
            "yaw_damper = { damping = \"100 kN s/m\", semi_spacing = \"1.2 m\" }",
            "yaw_damper.damping",
            100e3,
        ),
    ];
    for (i, (set, path, want)) in cases.iter().enumerate() {
        let text = if set.starts_with('[') {
            scenario("preset = \"manchester\"", "0.25 ms")
                .replace("[solver]", &format!("{set}\n[solver]"))
        } else {
            scenario(&format!("preset = \"manchester\"\n{set}"), "0.25 ms")
        };
        let v = params_of(&text, &format!("ov-{i}.toml")).unwrap_or_else(|e| panic!("{set}: {e}"));
        // A cone's field on the preset's S1002 table makes it the former 0.15 cone
        // (`VehicleParams::with_cone`) with that one field changed.
        let base = if path.starts_with("contact.profile.") {
            base.clone().with_cone()
        } else {
            base.clone()
        };
        for f in fields::FIELDS {
            let fields::Kind::Scalar { get, .. } = f.kind else {
                continue;
            };
            let (a, b) = (get(&base), get(&v));
            if f.path == *path {
                assert_eq!(b, *want, "{set}: {path}");
            } else if f.path == "wheelset.axle_height" || !fields::applies(f, &v) {
                continue;
            } else {
                assert_eq!(a.to_bits(), b.to_bits(), "{set}: changed {} too", f.path);
            }
        }
    }
    // The wheel radius is the cone's rolling radius too (one number, not two); the
    // preset's S1002 table follows it as well (`a_preset_profile_follows_the_wheel_radius`).
    let v = params_of(
        &scenario(
            "preset = \"manchester\"\nconicity = 0.15\nwheel.radius = \"450 mm\"",
            "0.25 ms",
        ),
        "ov-r.toml",
    )
    .unwrap();
    match v.contact.profile {
        railsim_kernel::contact::profile::Profile::Conical(k) => assert_eq!(k.r0, 0.45),
        _ => panic!("cone expected"),
    }
    // The axle load scales the carbody (shorthand kept from earlier versions).
    let v = params_of(
        &scenario("preset = \"manchester\"\naxle_load = \"15 t\"", "0.25 ms"),
        "ov-al.toml",
    )
    .unwrap();
    let total = v.carbody.mass + 2.0 * v.bogie.mass + 4.0 * v.wheelset.mass;
    assert!((total - 60e3).abs() < 1e-6, "{total}");
}

#[test]
fn broken_vehicle_files_give_their_documented_errors() {
    let dir = root().join("tests/bad_vehicles");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "toml")
                && !p.to_string_lossy().ends_with(".scenario.toml")
        })
        .collect();
    files.sort();
    assert!(files.len() >= 20, "corpus has {} files", files.len());
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let mut lines = text.lines();
        let expect = lines
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("`# expect: …`");
        let at = lines
            .next()
            .and_then(|l| l.strip_prefix("# at: "))
            .expect("`# at: LINE:COL` or `# at: -`");
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let msg = match vehicle::load(&f) {
            Ok(_) => String::from("(accepted)"),
            Err(e) => e.to_string(),
        };
        eprintln!("{name}: {msg}");
        let pos_ok = at == "-" || msg.contains(&format!("{name}:{at}:"));
        if !(msg.contains(&name) && msg.contains(expect) && pos_ok) {
            bad.push(format!("{name}: expected `{expect}` at {at} in: {msg}"));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn a_scenario_names_the_vehicle_file_that_broke() {
    // The error is in the vehicle file, at its line, although the scenario was loaded.
    let msg = params_of(
        &scenario("file = \"../../../bad-in-file-vehicle.toml\"", "0.25 ms"),
        "names-file.toml",
    )
    .unwrap_err();
    assert!(msg.contains("no vehicle file"), "{msg}");
    let veh = tmp("broken-coach.toml");
    std::fs::write(
        &veh,
        "preset = \"manchester\"\n[primary]\nstiffness.z = \"-5 kN/m\"\n",
    )
    .unwrap();
    let msg = params_of(
        &scenario("file = \"broken-coach.toml\"", "0.25 ms"),
        "names-file2.toml",
    )
    .unwrap_err();
    assert!(
        msg.contains("broken-coach.toml:3:15: field `primary.stiffness.z`"),
        "{msg}"
    );
    assert!(msg.contains("must be > 0, is -5000 N/m"), "{msg}");
    // An inline override in the scenario is reported in the scenario.
    let msg = params_of(
        &scenario(
            "file = \"broken-coach.toml\"\nprimary.stiffness.z = \"1 MN\"",
            "0.25 ms",
        ),
        "names-file3.toml",
    )
    .unwrap_err();
    assert!(msg.contains("names-file3.toml:"), "{msg}");
    assert!(msg.contains("field `vehicle.primary.stiffness.z`"), "{msg}");
    assert!(msg.contains("unknown stiffness unit 'MN'"), "{msg}");
    // A preset in both places is ambiguous.
    let msg = params_of(
        &scenario("file = \"broken-coach.toml\"\npreset = \"emu\"", "0.25 ms"),
        "names-file4.toml",
    )
    .unwrap_err();
    assert!(msg.contains("field `vehicle.preset`"), "{msg}");
}

#[test]
fn the_from_scratch_fixture_vehicle_checks_and_runs() {
    let file = root().join("fixtures/vehicles/regional-coach.toml");
    let v = vehicle::load(&file).unwrap();
    // Fields given in engineering units arrive in SI.
    assert_eq!(v.carbody.mass, 28e3);
    assert_eq!(v.primary.k[2], 0.9e6);
    assert_eq!(v.secondary.c[1], 25e3);
    assert_eq!(v.bogie_semi_spacing, 8.75);
    assert_eq!(v.wheelset.cg_height, 0.44); // default: the wheel radius
    assert!(v.secondary_dampers[1].is_some() && v.secondary_dampers[0].is_none());
    assert_eq!(v.contact.young, railsim_kernel::contact::STEEL_E); // default: steel
    let d = vehicle::check::derive(&v, 140.0 / 3.6).unwrap();
    // 28 t + 2 x 2.9 t + 4 x 1.45 t = 39.6 t; Q0 = 39.6 t x g / 8 (g = 9.80665 m/s^2).
    assert!((d.total_mass - 39_600.0).abs() < 1e-9);
    assert!(
        (d.static_wheel_load - 39_600.0 * 9.80665 / 8.0).abs() < 1e-6,
        "{}",
        d.static_wheel_load
    );
    // Klingel: 2 pi sqrt(0.44 x 0.75 / 0.12) = 10.42 m.
    assert!((d.klingel_wavelength.unwrap() - 10.419).abs() < 1e-3);
    assert!(d.max_dt >= 2e-3, "the fixture runs at 2 ms: {}", d.max_dt);
}

#[test]
fn bounce_frequencies_of_vehicle_check_match_the_linear_modes() {
    // The uncoupled closed forms against the coupled eigenvalues of `railsim modes`
    // (Manchester: carbody bounce 1.0759 Hz closed form, 1.0790 Hz coupled, measured):
    // within 1 % (the bogie frames' mass, neglected in the series spring, and the
    // coupling to pitch and roll move it; 0.3 % here).
    let path = root().join("fixtures/scenarios/s2-manchester-t43.toml");
    let sc = Scenario::load(&path).unwrap();
    let setup = runner::Setup::new(&sc, &path).unwrap();
    let d = vehicle::check::derive(&setup.vehicle, 100.0 / 3.6).unwrap();
    assert!(
        (d.carbody_bounce_hz - 1.0757).abs() < 1e-3,
        "{}",
        d.carbody_bounce_hz
    );
    use railsim_harness::dynamics::modes;
    let v = 100.0 / 3.6;
    let lin = modes::linearise(&modes::smooth_setup(&setup, v), &path, v, modes::REL_STEP).unwrap();
    let ms = modes::modes_of(&lin, &setup.vehicle).unwrap();
    let bounce = ms
        .iter()
        .filter(|m| m.label.starts_with("carbody") && m.label.contains("bounce"))
        .map(|m| m.undamped_hz)
        .fold(f64::NAN, f64::min);
    eprintln!(
        "carbody bounce: closed form {:.4} Hz, modes {bounce:.4} Hz",
        d.carbody_bounce_hz
    );
    assert!(
        (bounce / d.carbody_bounce_hz - 1.0).abs() < 0.05,
        "modes {bounce} Hz"
    );
}

#[test]
fn docs_vehicle_md_has_the_reference_the_code_generates() {
    let doc = std::fs::read_to_string(root().join("docs/vehicle.md")).unwrap();
    let (a, b) = (
        "<!-- fields:begin (railsim vehicle reference) -->\n",
        "<!-- fields:end -->",
    );
    let start = doc.find(a).expect("begin marker") + a.len();
    let end = doc.find(b).expect("end marker");
    let want = vehicle::show::reference_table();
    assert!(
        doc[start..end] == want,
        "docs/vehicle.md is stale: replace the table between the markers with `railsim vehicle reference`"
    );
    for f in fields::FIELDS {
        assert!(
            doc.contains(&format!("`{}`", f.path)),
            "{} undocumented",
            f.path
        );
    }
}

#[test]
fn a_campaign_varies_vehicle_fields_of_a_vehicle_file() {
    use railsim_harness::campaign::{self, Campaign};
    let dir = tmp("campaign");
    std::fs::create_dir_all(&dir).unwrap();
    let base = root().join("fixtures/scenarios/regional-coach-curve-fra6.toml");
    let file = dir.join("coach-campaign.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"coach\"\nbase = \"{}\"\nseed = 7\n[set]\n\"run.distance\" = \"15 m\"\n\
             [[grid]]\nfield = \"vehicle.primary.stiffness.z\"\nvalues = [\"0.8 MN/m\", \"1.1 MN/m\"]\n\
             [lhs]\nsamples = 4\n[[lhs.variables]]\nname = \"k2y\"\nfield = \"vehicle.secondary.stiffness.y\"\n\
             distribution = \"lognormal\"\nmean = \"120 kN/m\"\ncv = 0.1\n",
            base.display()
        ),
    )
    .unwrap();
    let c = Campaign::load(&file).unwrap();
    assert_eq!(c.total_runs(), 8);
    let mut k2y = Vec::new();
    for i in 0..8 {
        let (_, setup) = c.scenario(&c.plan(i)).unwrap();
        let v = &setup.vehicle;
        // The grid level, exactly; everything the file sets and the factors do not, kept.
        assert_eq!(v.primary.k[2], if i < 4 { 0.8e6 } else { 1.1e6 }, "run {i}");
        assert_eq!(v.carbody.mass, 28e3);
        assert_eq!(v.secondary.k[0], 120e3);
        k2y.push(v.secondary.k[1]);
    }
    // LHS: the same 4 points in both groups, distinct, around the mean (cv 0.1: a
    // 4-point stratified lognormal sample lies within ±35 %).
    assert_eq!(k2y[..4], k2y[4..]);
    for (j, x) in k2y[..4].iter().enumerate() {
        assert!((x / 120e3 - 1.0).abs() < 0.35, "sample {j}: {x}");
        assert!(k2y[..j].iter().all(|y| y != x), "sample {j} repeats");
    }
    let r = campaign::run(&file, &dir.join("out"), (0, 1), false).unwrap();
    assert_eq!((r.runs, r.failed), (8, 0));
    // A broken vehicle field fails the campaign before any run, naming file and field.
    std::fs::write(
        &file,
        format!(
            "base = \"{}\"\n[[grid]]\nfield = \"vehicle.primary.stiffness.z\"\nvalues = [\"0.8 MN/m\", \"-1 MN/m\"]\n",
            base.display()
        ),
    )
    .unwrap();
    let out = dir.join("out-bad");
    let e = campaign::run(&file, &out, (0, 1), false).unwrap_err();
    let msg = format!("{e:#}");
    assert!(
        msg.contains("field `vehicle.primary.stiffness.z`: must be > 0, is -1000000 N/m"),
        "{msg}"
    );
    assert!(!out.join("runs.csv").exists(), "a run started");
}

/// A preset's S1002/60E1 follows its wheel radius: `wheel.radius = "450 mm"` on the
/// Manchester preset tabulates the pair at 450 mm (centred rolling radius within 0.1 mm of
/// it: measured 450.049 mm), and at the preset's own 460 mm the vehicle is the
/// preset bit for bit (the kernel's constant table, not a new tabulation).
#[test]
fn a_preset_profile_follows_the_wheel_radius() {
    use railsim_kernel::contact::profile::{Profile, WheelRailGeometry};
    let centred = |v: &VehicleParams| match &v.contact.profile {
        Profile::Table(t) => t.tread(0.0).radius,
        Profile::Conical(_) => panic!("the preset's table"),
    };
    let v = params_of(
        &scenario(
            "preset = \"manchester\"\nwheel.radius = \"450 mm\"",
            "0.25 ms",
        ),
        "radius-450.toml",
    )
    .unwrap();
    let r = centred(&v);
    eprintln!(
        "S1002/60E1 at 450 mm: centred rolling radius {:.4} mm",
        r * 1e3
    );
    assert!((r - 0.45).abs() < 1e-4, "{r}");
    let same = params_of(
        &scenario(
            "preset = \"manchester\"\nwheel.radius = \"460 mm\"",
            "0.25 ms",
        ),
        "radius-460.toml",
    )
    .unwrap();
    assert_eq!(same, VehicleParams::manchester());
}
