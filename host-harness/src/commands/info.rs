//! `railsim channels` and `railsim selftest`: the output channels, the kernel self-test.

pub fn channels_cmd(json: bool) -> anyhow::Result<()> {
    use railsim_kernel::sim::CHANNELS;
    if json {
        let v: Vec<_> = CHANNELS
            .iter()
            .map(|(n, u, d)| serde_json::json!({"name": n, "unit": u, "meaning": d}))
            .collect();
        say!("{}", serde_json::Value::Array(v));
    } else {
        for (n, u, d) in CHANNELS.iter() {
            say!("{n:<16} {u:<7} {d}");
        }
    }
    Ok(())
}

pub fn selftest_cmd() -> anyhow::Result<()> {
    for (name, h) in railsim_kernel::selftest::hashes() {
        let h = h.ok_or_else(|| anyhow::anyhow!("selftest {name}: computation failed"))?;
        say!("selftest {name} {h:016x}");
    }
    Ok(())
}
