//! The segmentation methods: a feature family and a test.

use crate::error::{Error, Result};
use std::fmt;

/// A family of per-pixel features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Window histograms and statistics of H, S and V.
    Hsv,
    /// Window histograms and statistics of R, G and B.
    Rgb,
    /// Window edgeness (fraction of Sobel magnitudes at or above a threshold).
    Edges,
    /// The 9 rotation-invariant Laws energy maps.
    Laws,
    /// Ulrich & Nourbakhsh (2000): hue and intensity against a trapezoid
    /// reference area at the bottom of the previous front frames.
    Ulrich,
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 5] = [
        Family::Hsv,
        Family::Rgb,
        Family::Edges,
        Family::Laws,
        Family::Ulrich,
    ];

    /// The families whose reference is the bottom camera.
    pub const BOTTOM: [Family; 4] = [Family::Hsv, Family::Rgb, Family::Edges, Family::Laws];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Hsv => "hsv",
            Family::Rgb => "rgb",
            Family::Edges => "edges",
            Family::Laws => "laws",
            Family::Ulrich => "ulrich",
        }
    }

    /// The channels (index into the packed channel plane) and their ranges,
    /// for the two colour families.
    pub fn channels(self) -> &'static [(u32, u32, &'static str)] {
        match self {
            Family::Hsv => &[(0, 180, "H"), (1, 256, "S"), (2, 256, "V")],
            Family::Rgb => &[(4, 256, "R"), (5, 256, "G"), (6, 256, "B")],
            Family::Edges | Family::Laws | Family::Ulrich => &[],
        }
    }
}

/// How a pixel's features are tested against the bottom reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Test {
    /// Quartile fences of the bottom features; count of outliers.
    Outlier,
    /// Distance of the window to the bottom image; floor where all pass.
    Distance,
}

/// One segmentation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Method {
    /// Its feature family.
    pub family: Family,
    /// Its test.
    pub test: Test,
}

impl Method {
    /// Every method, in the order the CLI lists them.
    pub fn all() -> Vec<Method> {
        let mut v = Vec::new();
        for test in [Test::Outlier, Test::Distance] {
            for family in Family::BOTTOM {
                v.push(Method { family, test });
            }
        }
        v.push(Method {
            family: Family::Ulrich,
            test: Test::Outlier,
        });
        v.push(Method {
            family: Family::Ulrich,
            test: Test::Distance,
        });
        v
    }

    /// Parses a name such as `hsv-outlier`.
    pub fn parse(name: &str) -> Result<Method> {
        Method::all()
            .into_iter()
            .find(|m| m.to_string() == name)
            .ok_or_else(|| {
                let known: Vec<String> = Method::all().iter().map(|m| m.to_string()).collect();
                Error::UnknownMethod(name.to_string(), known.join(", "))
            })
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.family == Family::Ulrich {
            // Ulrich's own test (bin counts) and the thesis's window variant.
            return f.write_str(if self.test == Test::Outlier {
                "ulrich"
            } else {
                "ulrich-window"
            });
        }
        let test = match self.test {
            Test::Outlier => "outlier",
            Test::Distance => "distance",
        };
        write!(f, "{}-{}", self.family.name(), test)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Method::all() {
            assert_eq!(Method::parse(&m.to_string()).unwrap(), m);
        }
        let e = Method::parse("hsv").unwrap_err().to_string();
        assert!(
            e.contains("hsv-outlier") && e.contains("laws-distance"),
            "{e}"
        );
    }
}
