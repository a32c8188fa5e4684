//! The Foxglove layout shipped with the log format (`crates/capture/foxglove/osid-layout.json`)
//! fits the logs we write: every panel of its tree is configured, the 3D panel shows topics the
//! log has, the Log panel reads `/log`, and every plot path resolves to a non-empty series in the
//! log of the flagship demo (`scenarios/reach.toml`, hrp2c, first 2.5 s).
mod common;
use common::*;
use osid_scenario::SessionOptions;
use serde_json::Value;

fn leaves<'a>(node: &'a Value, out: &mut Vec<&'a str>) {
    match node {
        Value::String(id) => out.push(id),
        Value::Object(o) => {
            for k in ["first", "second"] {
                leaves(&o[k], out);
            }
        }
        other => panic!("unexpected layout node {other}"),
    }
}

#[test]
fn shipped_layout_matches_the_log() {
    let text = std::fs::read_to_string(root().join("crates/capture/foxglove/osid-layout.json")).unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let config = layout["configById"].as_object().unwrap();
    let mut panels = Vec::new();
    leaves(&layout["layout"], &mut panels);
    assert_eq!(panels.len(), config.len(), "every configured panel is placed, and only those");
    for p in &panels {
        assert!(config.contains_key(*p), "{p} has no config");
    }

    let out = std::env::temp_dir().join(format!("osid-layout-{}.mcap", std::process::id()));
    let opts = SessionOptions { out: Some(out.clone()), force: true, duration: Some(2.5), ..Default::default() };
    run_file_with("scenarios/reach.toml", opts);
    let log = osid_capture::LogReader::open(&out).unwrap();
    let topics: Vec<String> = log.topics().into_iter().map(|t| t.topic).collect();

    let three_d = panels.iter().find(|p| p.starts_with("3D!")).expect("a 3D panel");
    for (topic, _) in config[*three_d]["topics"].as_object().unwrap() {
        assert!(topics.contains(topic), "3D topic {topic} is not in the log");
    }
    let log_panel = panels.iter().find(|p| p.starts_with("RosOut!")).expect("a Log panel");
    assert_eq!(config[*log_panel]["topicToRender"], "/log");
    assert!(log.messages("/log").count() > 0);

    let plots: Vec<_> = panels.iter().filter(|p| p.starts_with("Plot!")).collect();
    assert!(plots.len() >= 3);
    for p in plots {
        for path in config[*p]["paths"].as_array().unwrap() {
            let value = path["value"].as_str().unwrap();
            let topic = topics.iter().filter(|t| value.starts_with(&format!("{t}."))).max_by_key(|t| t.len());
            let topic = topic.unwrap_or_else(|| panic!("{p}: {value} names no topic of the log"));
            let (_, y) = log.series(topic, &value[topic.len() + 1..]).unwrap_or_else(|e| panic!("{p}: {value}: {e}"));
            assert!(y.iter().filter(|v| v.is_finite()).count() > 100, "{p}: {value} is empty");
        }
    }
    std::fs::remove_file(&out).unwrap();
}
