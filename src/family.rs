//! Feature families: the per-pixel features a plan computes and the
//! reference kept for them. The bottom-camera families (HSV, RGB, edges,
//! Laws) are computed on bottom frames for the reference and on front
//! frames for the tests; Ulrich's family is the blurred channel plane whose
//! trapezoid of previous front frames is that baseline's reference. A leaf:
//! methods (`methods`) combine families; this module knows none of them.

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

    /// The channels (index into the packed channel plane), their ranges and
    /// names, for the two colour families.
    pub fn channels(self) -> &'static [(u32, u32, &'static str)] {
        match self {
            Family::Hsv => &[(0, 180, "H"), (1, 256, "S"), (2, 256, "V")],
            Family::Rgb => &[(4, 256, "R"), (5, 256, "G"), (6, 256, "B")],
            Family::Edges | Family::Laws | Family::Ulrich => &[],
        }
    }
}
