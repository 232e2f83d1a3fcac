//! Reading the reference fixtures of `validation/fixtures`.

/// Reference data written by `validation/make_fixtures.py` (Pinocchio and MuJoCo), in a
/// folder of `validation/fixtures` or of `DH_REFERENCE_DIR` (CI points it at freshly made data).
pub struct Fixture {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Fixture {
    /// `name`: the file's path under the fixtures folder, without `.csv` (`payload/kuka_kr1000`).
    pub fn load(name: &str) -> Fixture {
        let dir = std::env::var("DH_REFERENCE_DIR").unwrap_or_else(|_| {
            concat!(env!("CARGO_MANIFEST_DIR"), "/validation/fixtures").to_owned()
        });
        let path = format!("{dir}/{name}.csv");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        Fixture { header, rows }
    }

    pub fn columns(&self, row: &[f64], names: impl IntoIterator<Item = String>) -> Vec<f64> {
        names
            .into_iter()
            .map(|name| {
                let k = self
                    .header
                    .iter()
                    .position(|h| *h == name)
                    .unwrap_or_else(|| panic!("no column {name}"));
                row[k]
            })
            .collect()
    }
}
