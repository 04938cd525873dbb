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
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 4] = [Family::Hsv, Family::Rgb, Family::Edges, Family::Laws];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Hsv => "hsv",
            Family::Rgb => "rgb",
            Family::Edges => "edges",
            Family::Laws => "laws",
        }
    }

    /// The channels (index into the packed channel plane) and their ranges,
    /// for the two colour families.
    pub fn channels(self) -> &'static [(u32, u32, &'static str)] {
        match self {
            Family::Hsv => &[(0, 180, "H"), (1, 256, "S"), (2, 256, "V")],
            Family::Rgb => &[(4, 256, "R"), (5, 256, "G"), (6, 256, "B")],
            Family::Edges | Family::Laws => &[],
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
            for family in Family::ALL {
                v.push(Method { family, test });
            }
        }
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
