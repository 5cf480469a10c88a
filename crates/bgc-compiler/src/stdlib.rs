//! The standard library's `.bg` sources, compiled into the binary. They reach the
//! compiler through a `World` like any other file; this module only holds the text.

/// `(module path relative to stdlib/, text)`: `stdlib::vehicle` is `vehicle.bg`.
pub const FILES: &[(&str, &str)] = &[
    ("road.bg", include_str!("../../../stdlib/road.bg")),
    ("mech.bg", include_str!("../../../stdlib/mech.bg")),
    ("vehicle.bg", include_str!("../../../stdlib/vehicle.bg")),
    (
        "electrical.bg",
        include_str!("../../../stdlib/electrical.bg"),
    ),
    ("hydraulic.bg", include_str!("../../../stdlib/hydraulic.bg")),
    ("control.bg", include_str!("../../../stdlib/control.bg")),
];

/// The text of `stdlib/<rel>` (e.g. `vehicle.bg`), if it is part of the library.
pub fn file(rel: &str) -> Option<&'static str> {
    FILES
        .iter()
        .find(|(name, _)| *name == rel)
        .map(|(_, text)| *text)
}
