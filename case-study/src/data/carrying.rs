//! The carrying dataset (`validation/carrying_data.py`, in `validation/collision/carrying/`):
//! the KUKA picking and placing loads of 100 to 1000 kg with centres of mass up to 300 mm off
//! the flange, MuJoCo physics, the load's inertia ramping in over 0.3 s at each grasp and out
//! at each release, the controller's feed-forward with the load as entered (a few per cent and
//! up to 20 mm off the truth). Contact-free cycles, each with its own load, and contacts
//! while carrying.

use super::{rows_from, Layout, Row, Sensor};
use dh_dynamics::Payload;

/// Where the data is.
pub const CARRYING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/collision/carrying"
);

/// A load as simulated and as the controller knows it.
pub struct Load {
    pub truth: Payload,
    pub nominal: Payload,
}

/// A grasp (`true`) or a release at a time of its segment, s.
pub struct Event {
    pub t: f64,
    pub grasp: bool,
}

/// One simulated run from rest at the pick pose: its rows, load and events.
pub struct Segment {
    pub rows: Vec<Row>,
    pub load: Load,
    pub events: Vec<Event>,
}

/// A contact while carrying.
pub struct CarryingTrial {
    pub segment: Segment,
    pub peak_n: f64,
    pub impact: bool,
    pub onset: f64,
}

pub struct CarryingData {
    pub cycles: Vec<Segment>,
    pub trials: Vec<CarryingTrial>,
}

fn payload_of(value: &serde_json::Value, what: &str) -> Result<Payload, String> {
    let numbers = |key: &str, n: usize| -> Result<Vec<f64>, String> {
        let v: Vec<f64> = match &value[key] {
            serde_json::Value::Array(a) => a.iter().filter_map(serde_json::Value::as_f64).collect(),
            other => other.as_f64().into_iter().collect(),
        };
        match v.len() == n {
            true => Ok(v),
            false => Err(format!("{what}: `{key}` is not {n} numbers")),
        }
    };
    let (m, c, i) = (
        numbers("mass", 1)?,
        numbers("com", 3)?,
        numbers("inertia", 6)?,
    );
    Payload::new(
        m[0],
        [c[0], c[1], c[2]],
        [i[0], i[1], i[2], i[3], i[4], i[5]],
    )
    .map_err(|e| format!("{what}: {e}"))
}

fn segment(entry: &serde_json::Value, rows: &[Row], what: &str) -> Result<Segment, String> {
    let load = Load {
        truth: payload_of(&entry["load"]["true"], &format!("{what} true load"))?,
        nominal: payload_of(&entry["load"]["nominal"], &format!("{what} nominal load"))?,
    };
    let events = entry["events"]
        .as_array()
        .ok_or(format!("{what}: no events"))?
        .iter()
        .map(|e| {
            Ok(Event {
                t: e["t"].as_f64().ok_or(format!("{what}: event without t"))?,
                grasp: match e["kind"].as_str() {
                    Some("grasp") => true,
                    Some("release") => false,
                    _ => return Err(format!("{what}: event kind is neither grasp nor release")),
                },
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Segment {
        rows: rows.to_vec(),
        load,
        events,
    })
}

/// Reads the carrying dataset in `dir` ([`CARRYING`]) as `sensor` delivers it.
pub fn load_carrying(dir: &str, sensor: Sensor) -> Result<CarryingData, String> {
    let read = |name: &str| {
        std::fs::read(format!("{dir}/{name}")).map_err(|e| format!("cannot read {dir}/{name}: {e}"))
    };
    let index: serde_json::Value = serde_json::from_slice(&read("index.json")?)
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
    let columns = Layout::of(&index, dir)?;
    let mut parts = Vec::new();
    for (list, default_file) in [("cycles", "cycles.f32z"), ("trials", "trials.f32z")] {
        let file = index[format!("{list}_file")]
            .as_str()
            .unwrap_or(default_file);
        let all = rows_from(&read(file)?, file, &columns, sensor)?;
        let mut at = 0;
        let mut segments = Vec::new();
        for (k, entry) in index[list]
            .as_array()
            .ok_or(format!("index.json: no {list}"))?
            .iter()
            .enumerate()
        {
            let count = entry["rows"]
                .as_u64()
                .ok_or(format!("{list}[{k}] without rows"))? as usize;
            let rows = all
                .get(at..at + count)
                .ok_or(format!("{file} is shorter than its index"))?;
            at += count;
            segments.push((
                segment(entry, rows, &format!("{list}[{k}]"))?,
                entry.clone(),
            ));
        }
        parts.push(segments);
    }
    let trials = parts
        .pop()
        .unwrap_or_default()
        .into_iter()
        .map(|(segment, entry)| CarryingTrial {
            segment,
            peak_n: entry["peak_n"].as_f64().unwrap_or(0.0),
            impact: entry["profile"] == "impact",
            onset: entry["onset_s"].as_f64().unwrap_or(0.0),
        })
        .collect();
    let cycles = parts
        .pop()
        .unwrap_or_default()
        .into_iter()
        .map(|(segment, _)| segment)
        .collect();
    Ok(CarryingData { cycles, trials })
}
