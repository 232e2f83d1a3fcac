//! The robot files bundled with dh-dynamics (its `robots/` folder), embedded by `build.rs`.

include!(concat!(env!("OUT_DIR"), "/bundled.rs"));

/// The text of the bundled robot file `name`.
pub fn bundled(name: &str) -> Option<&'static str> {
    BUNDLED
        .iter()
        .find(|(bundled, _)| *bundled == name)
        .map(|(_, text)| *text)
}

/// The bundled robot files' names, for messages.
pub fn names() -> String {
    BUNDLED
        .iter()
        .map(|(name, _)| *name)
        .collect::<Vec<_>>()
        .join(", ")
}
