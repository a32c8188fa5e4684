//! The named choices of a scenario — formulation, backend, mode, damping anchor — each a serde
//! enum with one spelling per value, parsed here for the file (keeping the value's span for the
//! error line) and for the [`crate::SessionOptions`] overrides.
use serde::de::{DeserializeOwned, Error as _, IntoDeserializer};
use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use toml::Spanned;

pub use osid_tasks::{DampingAnchor, Formulation};

/// The plant that runs the controller's commands (`osid_scenario::plant`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The native simulator.
    #[default]
    Native,
    /// The rapier backend (the independent engine).
    Rapier,
    /// A plant outside the session that the caller pushes the state of
    /// (`osid_scenario::ExternalPlant`).
    External,
}

/// How the controller's output drives the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Torques through the plant.
    #[default]
    Torque,
    /// Double integration of the controller's q̈ (no physics, the way HRP-2 was driven).
    Kinematic,
}

/// A choice: the field that names it in the scenario file and its values' spellings.
pub trait Choice: Copy + DeserializeOwned + Serialize {
    const FIELD: &'static str;
    const NAMES: &'static [&'static str];
}

macro_rules! choice {
    ($($t:ty: $field:literal = [$($name:literal),*];)*) => {$(
        impl Choice for $t {
            const FIELD: &'static str = $field;
            const NAMES: &'static [&'static str] = &[$($name),*];
        }
    )*};
}
choice! {
    Formulation: "formulation" = ["reduced", "full", "reduced_explicit_force"];
    DampingAnchor: "damping_anchor" = ["start", "reference"];
    Backend: "backend" = ["native", "rapier", "external"];
    Mode: "mode" = ["torque", "kinematic"];
}

/// `name` as a value of `T`, or the message "`field`: `name` is not one of `a`, `b`".
pub fn parse<T: Choice>(name: &str) -> Result<T, String> {
    let de: serde::de::value::StrDeserializer<'_, serde::de::value::Error> = name.into_deserializer();
    T::deserialize(de).map_err(|_| {
        let names: Vec<String> = T::NAMES.iter().map(|n| format!("`{n}`")).collect();
        format!("{}: `{name}` is not one of {}", T::FIELD, names.join(", "))
    })
}

/// The value of a choice: the override (a name, e.g. from the command line) if given, else the
/// scenario file's.
pub fn overridden<T: Choice>(name: Option<&str>, file: &Spanned<T>) -> Result<T, crate::ScenarioError> {
    match name {
        Some(n) => parse(n).map_err(crate::ScenarioError::Other),
        None => Ok(*file.get_ref()),
    }
}

/// The spelling of `value` (its serde name).
pub fn name<T: Choice>(value: T) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Deserializes a spanned choice (`#[serde(deserialize_with = "choice::spanned")]`).
pub fn spanned<'de, D: Deserializer<'de>, T: Choice>(d: D) -> Result<Spanned<T>, D::Error> {
    let s = Spanned::<String>::deserialize(d)?;
    let span = s.span();
    parse::<T>(s.get_ref()).map(|v| Spanned::new(span, v)).map_err(D::Error::custom)
}

/// [`spanned`] for an optional field.
pub fn spanned_opt<'de, D: Deserializer<'de>, T: Choice>(d: D) -> Result<Option<Spanned<T>>, D::Error> {
    spanned(d).map(Some)
}

macro_rules! display_from_str {
    ($($t:ty),*) => {$(
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&name(*self))
            }
        }
        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                parse(s)
            }
        }
    )*};
}
display_from_str!(Backend, Mode);

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T: Choice + PartialEq + fmt::Debug>() {
        for n in T::NAMES {
            let v: T = parse(n).unwrap();
            assert_eq!(&name(v), n);
        }
        assert!(parse::<T>("nope").unwrap_err().starts_with(T::FIELD));
    }

    #[test]
    fn every_name_is_one_value_and_back() {
        round_trip::<Formulation>();
        round_trip::<DampingAnchor>();
        round_trip::<Backend>();
        round_trip::<Mode>();
        assert!(parse::<Formulation>("reduced_explicit").is_err());
    }
}
