//! What a recording says of its flight (`Header`, its first record) and
//! how a replay flies (`ReplaySetup`: the recorded method and parameters
//! unless others are asked for, and the verdict on the replay).

use super::ReplayReport;
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::params::Params;
use crate::station::PilotParams;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A recording's first record: what `replay` needs to fly the same way.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The version of groundseg that recorded the flight.
    pub groundseg: String,
    /// The segmentation method's name.
    pub method: String,
    /// The engine's parameters.
    pub params: Params,
    /// The pilot's parameters.
    pub pilot: PilotParams,
}

impl Header {
    /// The header of a flight of this groundseg with `method`, the
    /// engine's `params` and the `pilot`'s.
    pub fn new(method: Method, params: Params, pilot: PilotParams) -> Header {
        Header {
            groundseg: env!("CARGO_PKG_VERSION").to_string(),
            method: method.name().to_string(),
            params,
            pilot,
        }
    }

    /// The header's JSON as every recording holds it: one line, the keys
    /// of each object in sorted order.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_value(self)
            .map(|v| v.to_string())
            .map_err(|e| Error::param("record", format!("header: {e}")))
    }

    /// Parses a header record; the error names the field. A recording
    /// from before the planner choice names none: it flew the columns rule.
    pub fn parse(bytes: &[u8]) -> std::result::Result<Header, String> {
        let mut value: serde_json::Value =
            serde_json::from_slice(bytes).map_err(|e| format!("header: {e}"))?;
        if let Some(pilot) = value.get_mut("pilot").and_then(|p| p.as_object_mut()) {
            pilot
                .entry("planner")
                .or_insert_with(|| serde_json::Value::from("columns"));
        }
        serde_json::from_value(value).map_err(|e| format!("header: {e}"))
    }
}

/// How a replay flies: the recorded method and parameters unless others
/// are asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplaySetup {
    /// The method: the asked-for one, else the recorded one.
    pub method: Method,
    /// The pilot's parameters: the asked-for ones, else the recorded ones.
    pub pilot: PilotParams,
    /// The engine's parameters to fly with: the recorded ones, or None
    /// where the caller's engine keeps its own (a parameter file given).
    pub params: Option<Params>,
    /// Whether it flies with the recorded method and pilot, so that any
    /// difference from the recording is an error.
    pub same_setup: bool,
}

impl ReplaySetup {
    /// The setup of a replay of `header` with another `method` or `pilot`
    /// where given; `own_params`: the engine keeps its own parameters.
    pub fn from_header(
        header: &Header,
        method: Option<Method>,
        pilot: Option<PilotParams>,
        own_params: bool,
    ) -> Result<ReplaySetup> {
        let same_setup = method.is_none() && pilot.is_none();
        Ok(ReplaySetup {
            method: match method {
                Some(m) => m,
                None => Method::parse(&header.method)?,
            },
            pilot: pilot.unwrap_or_else(|| header.pilot.clone()),
            params: (!own_params).then(|| header.params.clone()),
            same_setup,
        })
    }

    /// The verdict on a replay of the recording at `path`: with the
    /// recorded setup, a replay that differs is an error.
    pub fn verdict(&self, report: &ReplayReport, path: &Path) -> Result<()> {
        if self.same_setup && !report.identical() {
            let why = format!(
                "{} differs from its replay with the recorded method and parameters",
                path.display()
            );
            return Err(Error::param("replay", why));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        let method = Method::parse("hsv-outlier").unwrap();
        Header::new(method, Params::default(), PilotParams::default())
    }

    #[test]
    fn the_header_keeps_the_layout_of_earlier_recordings() {
        let h = header();
        // What recordings held before the header was typed.
        let earlier = serde_json::json!({
            "groundseg": env!("CARGO_PKG_VERSION"),
            "method": "hsv-outlier",
            "params": Params::default(),
            "pilot": PilotParams::default(),
        })
        .to_string();
        assert_eq!(h.to_json().unwrap(), earlier);
        assert_eq!(Header::parse(earlier.as_bytes()).unwrap(), h);
        // One recorded before the planner choice flew the columns rule.
        let mut old = serde_json::json!({
            "groundseg": "0.1.0",
            "method": "hsv-outlier",
            "params": Params::default(),
            "pilot": PilotParams::default(),
        });
        old["pilot"].as_object_mut().unwrap().remove("planner");
        let old = Header::parse(old.to_string().as_bytes()).unwrap();
        assert_eq!(old.pilot.planner, crate::station::PlannerKind::Columns);
        assert_eq!(h.pilot.planner, crate::station::PlannerKind::Vfh);
        let no_pilot = earlier.replace("\"pilot\"", "\"pilots\"");
        let e = Header::parse(no_pilot.as_bytes()).unwrap_err();
        assert!(e.starts_with("header: ") && e.contains("`pilot`"), "{e}");
    }

    #[test]
    fn a_replay_flies_the_recorded_setup_unless_told_otherwise() {
        let mut h = header();
        h.pilot.fresh = 0.5;
        h.params.navigation.min_region = 0.125;
        let recorded = ReplaySetup::from_header(&h, None, None, false).unwrap();
        assert_eq!(recorded.method.name(), "hsv-outlier");
        assert_eq!(
            (&recorded.pilot, recorded.params.as_ref()),
            (&h.pilot, Some(&h.params))
        );
        assert!(recorded.same_setup);
        let edges = Method::parse("edges-outlier").unwrap();
        let other = ReplaySetup::from_header(&h, Some(edges), None, true).unwrap();
        assert_eq!(
            (other.method, other.params, other.same_setup),
            (edges, None, false)
        );
        let pilot =
            ReplaySetup::from_header(&h, None, Some(PilotParams::default()), false).unwrap();
        assert_eq!(
            (pilot.pilot, pilot.same_setup),
            (PilotParams::default(), false)
        );
        h.method = "no-such-method".into();
        assert!(ReplaySetup::from_header(&h, None, None, false).is_err());
        assert!(ReplaySetup::from_header(&h, Some(edges), None, false).is_ok());
    }

    #[test]
    fn the_verdict_refuses_a_differing_replay_only_with_the_recorded_setup() {
        let path = Path::new("f.rec");
        let same = ReplaySetup::from_header(&header(), None, None, false).unwrap();
        let other = ReplaySetup {
            same_setup: false,
            ..same.clone()
        };
        let mut report = ReplayReport {
            ticks: 2,
            ticks_equal: 2,
            ..Default::default()
        };
        assert!(same.verdict(&report, path).is_ok() && report.check_ticks(path).is_ok());
        assert_eq!(report.outcome(), "the replay equals the recording");
        report.ticks_equal = 1;
        report.differ("the tick of 0.030 s".into());
        let e = same.verdict(&report, path).unwrap_err().to_string();
        assert!(e.contains("f.rec differs from its replay"), "{e}");
        assert!(other.verdict(&report, path).is_ok());
        assert_eq!(report.outcome(), "first difference: the tick of 0.030 s");
        assert!(report
            .counts()
            .starts_with("replayed 2 ticks: 1 records equal; 0 AT"));
        let empty = ReplayReport::default();
        let e = empty.check_ticks(path).unwrap_err().to_string();
        assert!(e.contains("f.rec") && e.contains("no tick"), "{e}");
    }
}
