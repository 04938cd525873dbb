//! Labelled pixels for training: one integer feature vector each (the raw
//! planes, their bottom-relative forms, the row position; the numbering of
//! `learn::model`), the class (1 floor, 0 obstacle) and the frame it came
//! from; and their binning, the quantised form the trainers split on.

/// Labelled feature vectors, one column per feature.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    /// Per feature, one value per sample.
    pub columns: Vec<Vec<i32>>,
    /// Per sample: 1 floor, 0 obstacle.
    pub labels: Vec<u8>,
    /// Per sample: the frame it came from (index into `frames`).
    pub frame: Vec<u32>,
    /// The frames, as `dataset/sequence/frame`.
    pub frames: Vec<String>,
}

impl Samples {
    /// Empty, with `features` columns.
    pub fn new(features: usize) -> Samples {
        Samples {
            columns: vec![Vec::new(); features],
            ..Samples::default()
        }
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether none are held.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Floor and obstacle samples.
    pub fn classes(&self) -> [usize; 2] {
        let floor = self.labels.iter().filter(|&&l| l == 1).count();
        [floor, self.len() - floor]
    }

    /// Adds the samples of `other` (its frames renumbered after ours).
    pub fn extend(&mut self, other: Samples) {
        let base = self.frames.len() as u32;
        if self.columns.is_empty() {
            self.columns = vec![Vec::new(); other.columns.len()];
        }
        for (c, o) in self.columns.iter_mut().zip(other.columns) {
            c.extend(o);
        }
        self.labels.extend(other.labels);
        self.frame.extend(other.frame.iter().map(|f| f + base));
        self.frames.extend(other.frames);
    }
}

/// Most bins a feature is cut into.
pub const MAX_BINS: usize = 256;

/// Samples quantised per feature: bin(v) is the number of cuts at or below
/// v, so the split "bins 0..=b left" is the test `v < cuts[b]`.
#[derive(Clone, Debug)]
pub struct Binned {
    /// Per feature, one bin per sample.
    pub bins: Vec<Vec<u8>>,
    /// Per feature, the ascending cut values (at most 255).
    pub cuts: Vec<Vec<i64>>,
}

impl Binned {
    /// Cuts every feature at up to 255 of its sample quantiles (every
    /// distinct value when there are at most 256).
    pub fn of(samples: &Samples) -> Binned {
        use rayon::prelude::*;
        let (bins, cuts) = samples
            .columns
            .par_iter()
            .map(|col| {
                let cuts = cuts_of(col);
                let bins = col
                    .iter()
                    .map(|&v| cuts.partition_point(|&c| c <= v as i64) as u8)
                    .collect();
                (bins, cuts)
            })
            .unzip();
        Binned { bins, cuts }
    }
}

fn cuts_of(col: &[i32]) -> Vec<i64> {
    let mut sorted = col.to_vec();
    sorted.sort_unstable();
    let mut distinct = sorted.clone();
    distinct.dedup();
    if distinct.len() <= MAX_BINS {
        return distinct.iter().skip(1).map(|&v| v as i64).collect();
    }
    let n = sorted.len();
    let mut cuts: Vec<i64> = (1..MAX_BINS)
        .map(|k| sorted[k * n / MAX_BINS] as i64)
        .collect();
    cuts.dedup();
    // A cut at the smallest value would leave bin 0 empty.
    cuts.retain(|&c| c > sorted[0] as i64);
    cuts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_follow_their_cuts() {
        let mut s = Samples::new(2);
        for i in 0..5000i32 {
            s.columns[0].push(i % 7);
            s.columns[1].push(i * 37 % 1000 - 500);
            s.labels.push((i % 2) as u8);
            s.frame.push(0);
        }
        let b = Binned::of(&s);
        assert_eq!(b.cuts[0], vec![1, 2, 3, 4, 5, 6]);
        assert!(b.cuts[1].len() <= 255 && b.cuts[1].windows(2).all(|w| w[0] < w[1]));
        for f in 0..2 {
            for (i, &v) in s.columns[f].iter().enumerate() {
                let bin = b.bins[f][i] as usize;
                // bins ≤ k are exactly the values below cuts[k].
                for (k, &c) in b.cuts[f].iter().enumerate() {
                    assert_eq!(bin <= k, (v as i64) < c);
                }
            }
        }
    }
}
