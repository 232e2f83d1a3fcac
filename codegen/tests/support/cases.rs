/// How many cases a randomised test draws: `quick` for `cargo test`, `exhaustive` where
/// `DH_EXHAUSTIVE` is set (`.ci/run`), so the README's test command stays quick on a cold
/// machine and CI still draws the full count.
pub fn cases(quick: u32, exhaustive: u32) -> u32 {
    match std::env::var_os("DH_EXHAUSTIVE") {
        Some(_) => exhaustive,
        None => quick,
    }
}
