//! Newtypes for the physical units that are easy to mix up in configuration and metrics.

use serde::{Deserialize, Serialize};

macro_rules! unit {
    ($(#[$doc:meta])* $name:ident, $suffix:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl $name {
            /// The raw value in SI units.
            #[inline]
            pub const fn get(self) -> f64 {
                self.0
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{} {}", self.0, $suffix)
            }
        }
    };
}

unit!(
    /// A length in metres.
    Metres,
    "m"
);
unit!(
    /// A duration in seconds.
    Seconds,
    "s"
);
impl Seconds {
    /// The duration in milliseconds (latency budgets are declared in ms).
    #[inline]
    pub fn ms(self) -> f64 {
        self.0 * 1e3
    }
}

unit!(
    /// A linear speed in metres per second.
    MetresPerSecond,
    "m/s"
);
unit!(
    /// An angular speed in radians per second.
    RadiansPerSecond,
    "rad/s"
);
unit!(
    /// A linear acceleration in metres per second squared.
    MetresPerSecond2,
    "m/s²"
);
unit!(
    /// An angular acceleration in radians per second squared.
    RadiansPerSecond2,
    "rad/s²"
);
