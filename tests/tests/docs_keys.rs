//! Every key the scenario and campaign parsers accept is documented in docs/scenario.md
//! (issue 19: the reference "checked against the code so it cannot drift"). The parsers
//! are asked, not a list kept by hand: each table gets an unknown key, and serde's error
//! ("unknown field `zzz`, expected one of `a`, `b`, …") names every key that table
//! accepts; each must appear as `key` in the table's section of the doc. Vehicle keys
//! have their own generated table, checked by
//! `vehicle_files::docs_vehicle_md_has_the_reference_the_code_generates`.

use railsim_harness::campaign::Campaign;
use railsim_harness::scenario::Scenario;
use std::path::Path;

fn doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/scenario.md"))
        .unwrap()
}

/// The text of the `### heading` section (up to the next `##` or `###` heading), the
/// `nth` one with that heading (0-based: "Top level" is there twice).
fn section(doc: &str, heading: &str, nth: usize) -> String {
    let marker = format!("### {heading}\n");
    let start = doc
        .match_indices(&marker)
        .nth(nth)
        .unwrap_or_else(|| panic!("docs/scenario.md has no section `### {heading}` #{nth}"))
        .0
        + marker.len();
    let rest = &doc[start..];
    let end = rest
        .find("\n## ")
        .into_iter()
        .chain(rest.find("\n### "))
        .min()
        .unwrap_or(rest.len());
    rest[..end].to_string()
}

/// The keys serde says the table accepts, from the error of an unknown key.
fn accepted(err: &str) -> Vec<String> {
    let list = err
        .split("expected one of ")
        .nth(1)
        .or_else(|| err.split("expected ").nth(1))
        .unwrap_or_else(|| panic!("not an unknown-field error: {err}"));
    // serde: "one of `a`, `b`, `c`", "`a` or `b`", or "`a`".
    list.replace("` or `", "`, `")
        .split(", ")
        .map(|k| k.trim().trim_matches('`').to_string())
        .filter(|k| !k.is_empty())
        .collect()
}

fn check(what: &str, err: String, sec: &str) -> usize {
    let keys = accepted(&err);
    assert!(!keys.is_empty(), "{what}: {err}");
    let missing: Vec<&String> = keys
        .iter()
        .filter(|k| {
            // `key`, or a sub-table written as `[key]`, `[[key]]`, `[parent.key]`.
            !(sec.contains(&format!("`{k}`"))
                || sec.contains(&format!("[{k}]"))
                || sec.contains(&format!(".{k}]")))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "{what}: keys the parser accepts but docs/scenario.md does not document there: {missing:?}"
    );
    keys.len()
}

#[test]
fn every_scenario_and_campaign_key_is_documented() {
    let doc = doc();
    let p = Path::new("probe.toml");
    let scenario_err = |text: &str| match Scenario::parse(text, p) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("an unknown key was accepted:\n{text}"),
    };
    // (what, scenario text with an unknown key in that table, doc section)
    let scenario_probes: [(&str, &str, &str); 10] = [
        ("top level", "name = \"p\"\nzzz_unknown = 1\n", "Top level"),
        ("[track]", "[track]\nzzz_unknown = 1\n", "`[track]`"),
        (
            "[[track.sections]]",
            "[[track.sections]]\nkind = \"tangent\"\nlength = \"1 m\"\nzzz_unknown = 1\n",
            "`[track]`",
        ),
        (
            "[track.turnout]",
            "[track.turnout]\nzzz_unknown = 1\n",
            "`[track]`",
        ),
        (
            "[irregularities]",
            "[irregularities]\nspectrum = \"fra-4\"\nzzz_unknown = 1\n",
            "`[irregularities]`",
        ),
        (
            "[[defects]]",
            "[[defects]]\nkind = \"cosine\"\nzzz_unknown = 1\n",
            "`[[defects]]`",
        ),
        ("[solver]", "[solver]\nzzz_unknown = 1\n", "`[solver]`"),
        ("[run]", "[run]\nzzz_unknown = 1\n", "`[run]`"),
        (
            "[[friction_zones]]",
            "[[friction_zones]]\nzzz_unknown = 1\n",
            "`[[friction_zones]]`",
        ),
        (
            "[[irregularities.user]] (rational)",
            "[irregularities]\nspectrum = \"user\"\n[[irregularities.user]]\nform = \"rational\"\nzzz_unknown = 1\n",
            "`[irregularities]`",
        ),
    ];
    let mut n = 0;
    for (what, text, heading) in scenario_probes {
        n += check(what, scenario_err(text), &section(&doc, heading, 0));
    }

    let dir = std::env::temp_dir().join(format!("railsim-docs-keys-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let campaign_err = |body: &str| {
        let f = dir.join("c.toml");
        std::fs::write(&f, format!("name = \"c\"\nbase = \"x.toml\"\n{body}")).unwrap();
        match Campaign::load(&f) {
            Err(e) => format!("{e:#}"),
            Ok(_) => panic!("an unknown key was accepted:\n{body}"),
        }
    };
    let campaign_probes: [(&str, &str, &str); 8] = [
        ("campaign top level", "zzz_unknown = 1\n", "Top level"),
        ("[[grid]]", "[[grid]]\nzzz_unknown = 1\n", "`[[grid]]`"),
        (
            "[monte_carlo]",
            "[monte_carlo]\nzzz_unknown = 1\n",
            "`[monte_carlo]`",
        ),
        (
            "[lhs]",
            "[lhs]\nzzz_unknown = 1\n",
            "`[lhs]` and `[[lhs.variables]]`",
        ),
        (
            "[[lhs.variables]]",
            "[[lhs.variables]]\nzzz_unknown = 1\n",
            "`[lhs]` and `[[lhs.variables]]`",
        ),
        (
            "[influence]",
            "[influence]\nzzz_unknown = 1\n",
            "`[influence]`",
        ),
        ("[plots]", "[plots]\nzzz_unknown = 1\n", "`[plots]`"),
        (
            "[closed_form]",
            "[closed_form]\nzzz_unknown = 1\n",
            "`[closed_form]`",
        ),
    ];
    for (what, body, heading) in campaign_probes {
        let nth = usize::from(heading == "Top level");
        n += check(what, campaign_err(body), &section(&doc, heading, nth));
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("{n} keys checked against docs/scenario.md");
}
