//! One definition per run-time choice. `choice!` declares an enum of named options and derives
//! from that one list its serde names (JSON and TOML), its command-line values (clap's
//! `ValueEnum`, behind the `clap` feature), [`std::fmt::Display`], [`std::str::FromStr`], `ALL`
//! and `name()`. Each name is written once, in the invocation.

/// Declare a choice enum: `Variant = "name"` per option, doc comments carried to `--help`.
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $( $(#[$vmeta:meta])* $var:ident = $s:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        #[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
        pub enum $name {
            $(
                $(#[$vmeta])*
                #[serde(rename = $s)]
                #[cfg_attr(feature = "clap", value(name = $s))]
                $var
            ),+
        }

        impl $name {
            /// Every option, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$var),+];

            /// The option's name in files and on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$var => $s),+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                $name::ALL
                    .iter()
                    .copied()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| {
                        let names: Vec<&str> = $name::ALL.iter().map(|v| v.name()).collect();
                        format!("unknown {} '{}': one of {}", stringify!($name), s, names.join(", "))
                    })
            }
        }
    };
}
