//! The log's data as the figures read it: JSON topics (none when absent), the figure title,
//! events, numbers and points out of JSON values.
use serde_json::Value;

use crate::error::{CaptureError, Result};
use crate::reader::LogReader;

/// Standard gravity (m/s²) of the m·g line.
pub const G: f64 = 9.81;

/// The messages of a JSON topic, none when the log does not have it.
pub fn topic(log: &LogReader, name: &str) -> Result<Vec<(f64, Value)>> {
    match log.json(name) {
        Err(CaptureError::NotFound(_)) => Ok(Vec::new()),
        r => r,
    }
}

/// The `/model` message, `{}` when the log has none.
pub fn model(log: &LogReader) -> Result<Value> {
    Ok(topic(log, crate::topics::MODEL)?.into_iter().next().map(|(_, v)| v).unwrap_or(Value::Null))
}

/// "robot · scenario — what", with " (truncated log)" for a cut log; the scenario is the log
/// file's stem when the model does not name it.
pub fn title(log: &LogReader, what: &str) -> Result<String> {
    let m = model(log)?;
    let robot = m.get("robot").and_then(Value::as_str).filter(|s| !s.is_empty()).unwrap_or("robot");
    let scene = match m.get("scenario").filter(|v| !v.is_null()).or_else(|| m.get("scene")) {
        Some(Value::String(s)) if !s.is_empty() => s.clone(),
        Some(Value::Object(o)) => o.get("name").or_else(|| o.get("scenario")).and_then(Value::as_str).unwrap_or_default().to_string(),
        _ => String::new(),
    };
    let scene = if scene.is_empty() { log.path().file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default() } else { scene };
    let cut = if log.truncated() { " (truncated log)" } else { "" };
    Ok(format!("{robot} · {scene} — {what}{cut}"))
}

/// One `/events` message.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Time (s): the message's `t`, else its log time.
    pub t: f64,
    /// `contact_added`, `limit`, `phase`…
    pub kind: String,
    /// What it happened to.
    pub name: String,
    /// Free text (JSON for the stepping phases).
    pub detail: String,
}

/// The `/events` of the log.
pub fn events(log: &LogReader) -> Result<Vec<Event>> {
    let text = |v: &Value, k: &str| v.get(k).and_then(Value::as_str).unwrap_or_default().to_string();
    Ok(topic(log, crate::topics::EVENTS)?
        .into_iter()
        .map(|(t, v)| Event { t: v.get("t").and_then(Value::as_f64).unwrap_or(t), kind: text(&v, "kind"), name: text(&v, "name"), detail: text(&v, "detail") })
        .collect())
}

/// A number, NaN when `v` is not one.
pub fn num(v: Option<&Value>) -> f64 {
    v.and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// The first two numbers of an array (`[x, y, …]`).
pub fn xy(v: Option<&Value>) -> Option<(f64, f64)> {
    let a = v?.as_array()?;
    Some((a.first()?.as_f64()?, a.get(1)?.as_f64()?))
}

/// A list of points (`[[x, y, …], …]`).
pub fn points(v: Option<&Value>) -> Vec<(f64, f64)> {
    v.and_then(Value::as_array).map(|a| a.iter().filter_map(|p| xy(Some(p))).collect()).unwrap_or_default()
}

/// The value at `path` (object keys) of each message: `(t, value)`, NaN where absent.
pub fn filled(msgs: &[(f64, Value)], path: &[&str]) -> Vec<(f64, f64)> {
    msgs.iter().map(|(t, m)| (*t, num(path.iter().try_fold(m, |v, k| v.get(*k))))).collect()
}

/// [`filled`] without the absent ticks.
pub fn present(msgs: &[(f64, Value)], path: &[&str]) -> Vec<(f64, f64)> {
    filled(msgs, path).into_iter().filter(|(_, y)| y.is_finite()).collect()
}

/// The points of an array field (`com`, `cp`, …) of each message, with their times.
pub fn traces(msgs: &[(f64, Value)], key: &str) -> (Vec<f64>, Vec<(f64, f64)>) {
    msgs.iter().filter_map(|(t, m)| xy(m.get(key)).map(|p| (*t, p))).unzip()
}

/// The keys of an object field over all messages, in order of appearance.
pub fn names(msgs: &[(f64, Value)], key: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (_, m) in msgs {
        for k in m.get(key).and_then(Value::as_object).into_iter().flat_map(|o| o.keys()) {
            if !out.contains(k) {
                out.push(k.clone());
            }
        }
    }
    out
}

/// The median of the finite values (NaN when none).
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) }
}

/// A closed loop of a polygon's vertices.
pub fn closed(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut v = p.to_vec();
    if let Some(&first) = p.first() {
        v.push(first);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_paths() {
        assert_eq!(median(&[3.0, f64::NAN, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0]), 1.5);
        assert!(median(&[]).is_nan());
        let msgs = vec![(0.0, serde_json::json!({"a": {"b": 1.0}})), (1.0, serde_json::json!({"a": {}}))];
        assert_eq!(present(&msgs, &["a", "b"]), vec![(0.0, 1.0)]);
        assert!(filled(&msgs, &["a", "b"])[1].1.is_nan());
        assert_eq!(closed(&[(0.0, 0.0), (1.0, 0.0)]), vec![(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]);
    }
}
