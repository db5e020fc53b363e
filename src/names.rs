//! Named choices: an enum whose variants each have one name, used alike on the command line (clap), in
//! files (serde), in reports (`Display`) and in code that parses a name (`FromStr`).
//!
//! `named!` declares such an enum from one table of variants and names, so that
//! no name is written twice: `ALL`, `name()`, `Display`, `FromStr` (an unknown name is refused with the
//! valid ones), `Serialize`/`Deserialize` as the name, and `clap::ValueEnum` (so that `--help` lists the
//! names and clap refuses a wrong one with its suggestion).

/// Declares an enum of named choices; see the [module](self).
///
/// ```ignore
/// named! {
///     /// The world a policy runs in.
///     pub enum EnvKind ("env") {
///         /// The grid.
///         Grid = "grid",
///         /// The physics world.
///         Physics = "physics",
///     }
/// }
/// ```
macro_rules! named {
    (
        $(#[$meta:meta])*
        pub enum $ty:ident ($what:literal) {
            $( $(#[$vmeta:meta])* $variant:ident = $name:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $ty {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $ty {
            /// Every choice, in order.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// Its name on the command line, in files and in reports.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::error::Error;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                Self::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| $crate::error::Error::Unknown {
                    what: $what,
                    given: s.to_string(),
                    valid: Self::ALL.iter().map(|v| v.name()).collect::<Vec<_>>().join(", "),
                })
            }
        }

        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = <std::borrow::Cow<'de, str> as serde::Deserialize>::deserialize(d)?;
                s.parse().map_err(serde::de::Error::custom)
            }
        }

        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                Self::ALL
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()))
            }
        }
    };
}

pub(crate) use named;

#[cfg(test)]
mod tests {
    named! {
        /// A test's choices.
        pub enum Fruit ("fruit") {
            /// The first.
            Apple = "apple",
            /// The second.
            BloodOrange = "blood-orange",
        }
    }

    #[test]
    fn one_name_serves_every_format() {
        assert_eq!(Fruit::ALL, [Fruit::Apple, Fruit::BloodOrange]);
        assert_eq!(Fruit::BloodOrange.to_string(), "blood-orange");
        assert_eq!("apple".parse::<Fruit>().unwrap(), Fruit::Apple);
        let e = "pear".parse::<Fruit>().unwrap_err().to_string();
        assert_eq!(e, "unknown fruit 'pear'; valid: apple, blood-orange");
        assert_eq!(serde_json::to_string(&Fruit::BloodOrange).unwrap(), "\"blood-orange\"");
        assert_eq!(serde_json::from_str::<Fruit>("\"apple\"").unwrap(), Fruit::Apple);
        let e = serde_json::from_str::<Fruit>("\"pear\"").unwrap_err().to_string();
        assert!(e.contains("unknown fruit 'pear'"), "{e}");
        let bytes = postcard::to_allocvec(&Fruit::BloodOrange).unwrap();
        assert_eq!(postcard::from_bytes::<Fruit>(&bytes).unwrap(), Fruit::BloodOrange);
        use clap::ValueEnum;
        assert_eq!(Fruit::from_str("blood-orange", false).unwrap(), Fruit::BloodOrange);
    }
}
