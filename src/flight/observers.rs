//! What a live flight (`demo`, `fly`) tells of every tick besides its
//! printer: the live view (`--view`) and the recorder (`--record`), each
//! only when asked for.

use crate::error::{Error, Result};
use crate::station::net::{Both, Observer, Quiet};
use crate::station::record::mcap::McapRecorder;
use crate::station::record::{Header, Recorder};
use crate::station::view::{LiveView, ViewObserver};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

/// The live view and the recorder of a flight, each when asked for.
pub struct Observers {
    view: Option<(LiveView, ViewObserver)>,
    recorder: Option<(Recorder, PathBuf)>,
    mcap: Option<(McapRecorder, PathBuf)>,
}

impl Observers {
    /// Serves the live view on `addr` when given, for masks split into
    /// `columns`; an address it cannot serve on is an error naming it.
    pub fn serve(addr: Option<SocketAddr>, columns: u32) -> Result<Observers> {
        let view = match addr {
            Some(addr) => {
                let view = LiveView::start(addr)
                    .map_err(|e| Error::param("view", format!("cannot serve on {addr}: {e}")))?;
                let observer = view.observer().columns(columns);
                Some((view, observer))
            }
            None => None,
        };
        Ok(Observers {
            view,
            recorder: None,
            mcap: None,
        })
    }

    /// The live view's address for a browser, when it is served.
    pub fn view_url(&self) -> Option<String> {
        self.view.as_ref().map(|(v, _)| v.url())
    }

    /// Records the flight into `path` with `header`, when given.
    pub fn record(&mut self, path: Option<&Path>, header: &Header) -> Result<()> {
        if let Some(p) = path {
            self.recorder = Some((Recorder::create(p, header)?, p.to_path_buf()));
        }
        Ok(())
    }

    /// Writes the flight as MCAP into `path`, when given.
    pub fn record_mcap(&mut self, path: Option<&Path>) -> Result<()> {
        if let Some(p) = path {
            self.mcap = Some((McapRecorder::create(p)?, p.to_path_buf()));
        }
        Ok(())
    }

    /// Runs `fly` with an observer that tells `printer`, then the live
    /// view, then the recorder, then the MCAP writer.
    pub fn run<T>(
        &mut self,
        printer: &mut dyn Observer,
        fly: impl FnOnce(&mut dyn Observer) -> Result<T>,
    ) -> Result<T> {
        let (mut no_view, mut no_recorder, mut no_mcap) = (Quiet, Quiet, Quiet);
        let view: &mut dyn Observer = match self.view.as_mut() {
            Some((_, o)) => o,
            None => &mut no_view,
        };
        let recorder: &mut dyn Observer = match self.recorder.as_mut() {
            Some((r, _)) => r,
            None => &mut no_recorder,
        };
        let mcap: &mut dyn Observer = match self.mcap.as_mut() {
            Some((m, _)) => m,
            None => &mut no_mcap,
        };
        let mut files = Both(recorder, mcap);
        let mut rest = Both(view, &mut files);
        fly(&mut Both(printer, &mut rest))
    }

    /// Stops the live view and finishes the recording: its path, if one
    /// was made.
    pub fn finish(self) -> Result<Option<PathBuf>> {
        drop(self.view);
        if let Some((m, path)) = self.mcap {
            m.finish()?;
            println!("mcap: {} (open it in Foxglove Studio)", path.display());
        }
        match self.recorder {
            Some((r, path)) => {
                r.finish()?;
                Ok(Some(path))
            }
            None => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::Method;
    use crate::params::Params;
    use crate::station::record::{read, Kind};
    use crate::station::PilotParams;

    /// Counts what it is told.
    struct Count(usize);
    impl Observer for Count {
        fn traffic(&mut self, _kind: &'static str, _time: f64, _bytes: &[u8]) {
            self.0 += 1;
        }
    }

    #[test]
    fn without_a_view_or_a_recording_only_the_printer_is_told() {
        let mut o = Observers::serve(None, 3).unwrap();
        o.record(None, &header()).unwrap();
        assert_eq!(o.view_url(), None);
        let mut printer = Count(0);
        let v = o.run(&mut printer, |obs| {
            obs.traffic("navdata", 0.5, b"n");
            Ok(7)
        });
        assert_eq!((v.unwrap(), printer.0), (7, 1));
        assert_eq!(o.finish().unwrap(), None);
    }

    #[test]
    fn the_view_is_served_and_the_recording_holds_what_the_flight_told() {
        let dir = std::env::temp_dir().join(format!("groundseg-observers-{}", std::process::id()));
        let path = dir.join("flight.rec");
        let mut o = Observers::serve(Some("127.0.0.1:0".parse().unwrap()), 3).unwrap();
        assert!(o.view_url().unwrap().starts_with("http://127.0.0.1:"));
        o.record(Some(&path), &header()).unwrap();
        let mut printer = Count(0);
        let flown: Result<()> = o.run(&mut printer, |obs| {
            obs.traffic("navdata", 0.5, b"n");
            obs.traffic("at", 0.53, b"AT*REF=1,0\r");
            Err(Error::param("flight", "cut short"))
        });
        assert!(flown.is_err() && printer.0 == 2);
        // The recording is finished even though the flight failed.
        assert_eq!(o.finish().unwrap(), Some(path.clone()));
        let (h, records) = read(&path).unwrap();
        assert_eq!(h, header());
        let kinds: Vec<Kind> = records.iter().map(|r| r.kind).collect();
        assert_eq!(kinds, [Kind::Header, Kind::Navdata, Kind::At]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_address_it_cannot_serve_on_is_named() {
        let first = Observers::serve(Some("127.0.0.1:0".parse().unwrap()), 3).unwrap();
        let url = first.view_url().unwrap();
        let addr: SocketAddr = url
            .trim_start_matches("http://")
            .trim_end_matches('/')
            .parse()
            .unwrap();
        let e = Observers::serve(Some(addr), 3)
            .err()
            .expect("in use")
            .to_string();
        assert!(
            e.contains(&addr.to_string()) && e.contains("cannot serve"),
            "{e}"
        );
    }

    fn header() -> Header {
        let method = Method::parse("hsv-outlier").unwrap();
        Header::new(method, Params::default(), PilotParams::default())
    }
}
