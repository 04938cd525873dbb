//! The sequence-number filter: drops stale and repeated navdata packets
//! and notices the drone restarting its count (docs/PROTOCOL.md, "Navdata").

/// What became of a packet's sequence number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Newer than every packet before: use it.
    Fresh,
    /// Older than the newest seen (reordered or late): drop it.
    Stale,
    /// The same number as the newest: drop it.
    Repeated,
    /// Far below the newest: the drone restarted its count (a reconnect);
    /// use it and start over from it.
    Reset,
}

/// Keeps the newest sequence number and judges each packet against it.
#[derive(Clone, Debug, Default)]
pub struct SequenceFilter {
    newest: Option<u32>,
}

impl SequenceFilter {
    /// A drop of more than this many below the newest is a restart, not
    /// reordering (256 packets is over 1 s even at the full 200 Hz rate).
    pub const REORDER_WINDOW: u32 = 256;

    /// A filter that has seen nothing.
    pub fn new() -> SequenceFilter {
        SequenceFilter::default()
    }

    /// Forgets the newest number (call on a new handshake).
    pub fn reset(&mut self) {
        self.newest = None;
    }

    /// Judges `sequence` and, when the packet is used, remembers it.
    pub fn judge(&mut self, sequence: u32) -> Verdict {
        let verdict = match self.newest {
            None => Verdict::Fresh,
            Some(n) if sequence > n => Verdict::Fresh,
            Some(n) if sequence == n => Verdict::Repeated,
            Some(n) if n - sequence > Self::REORDER_WINDOW => Verdict::Reset,
            Some(_) => Verdict::Stale,
        };
        if matches!(verdict, Verdict::Fresh | Verdict::Reset) {
            self.newest = Some(sequence);
        }
        verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_filter() {
        let mut f = SequenceFilter::new();
        assert_eq!(f.judge(5), Verdict::Fresh);
        assert_eq!(f.judge(5), Verdict::Repeated);
        assert_eq!(f.judge(7), Verdict::Fresh);
        assert_eq!(f.judge(6), Verdict::Stale);
        assert_eq!(f.judge(8), Verdict::Fresh);
        assert_eq!(f.judge(100_000), Verdict::Fresh);
        assert_eq!(f.judge(1), Verdict::Reset);
        assert_eq!(f.judge(2), Verdict::Fresh);
        f.reset();
        assert_eq!(f.judge(1), Verdict::Fresh);
    }
}
