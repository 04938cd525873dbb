//! Strip scheduling for the fused passes: a frame's rows cut into strips,
//! one a thread, each strip a job on rayon's pool with its own scratch and
//! its own rows of the outputs. A strip recomputes the border rows its
//! windows need, so the cut changes no output word, only how the work is
//! shared.

use rayon::prelude::*;
use std::ops::Range;

/// A frame's rows cut into strips: every strip `rows` high but the last,
/// which takes what is left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strips {
    rows: usize,
    height: usize,
}

impl Strips {
    /// One strip a thread of rayon's pool, but at most ⌈H / `min_rows`⌉
    /// strips (fewer on a short frame, so that a strip is not much less
    /// than `min_rows` high), and one at least when the frame has rows;
    /// the rows shared out evenly, ⌈H / strips⌉ a strip.
    pub fn new(height: usize, min_rows: usize) -> Strips {
        let strips = rayon::current_num_threads()
            .min(height.div_ceil(min_rows.max(1)))
            .max(1);
        Strips {
            rows: height.div_ceil(strips).max(1),
            height,
        }
    }

    /// Rows of a strip (the last may have fewer).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// How many strips.
    pub fn len(&self) -> usize {
        self.height.div_ceil(self.rows)
    }

    /// Whether there are none (a frame without rows).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rows of strip `i`.
    pub fn range(&self, i: usize) -> Range<usize> {
        let y0 = i * self.rows;
        y0..(y0 + self.rows).min(self.height)
    }

    /// A scratch a strip from `pool`, grown to the strips' count (kept
    /// between frames, so no allocation once warm).
    pub fn scratches<'a, S: Default>(&self, pool: &'a mut Vec<S>) -> std::slice::IterMut<'a, S> {
        pool.resize_with(self.len().max(pool.len()), S::default);
        pool[..self.len()].iter_mut()
    }

    /// Each strip's part of a buffer of `width` words a row (none each
    /// when there is no buffer): strip i's part starts at its first row.
    pub fn parts<'a, T>(
        &self,
        width: usize,
        buffer: Option<&'a mut [T]>,
    ) -> impl Iterator<Item = Option<&'a mut [T]>> {
        let (strips, step) = (self.len(), self.rows * width);
        let mut rest = buffer;
        (0..strips).map(move |_| {
            let buffer = rest.take()?;
            let (part, tail) = buffer.split_at_mut(step.min(buffer.len()));
            rest = Some(tail);
            Some(part)
        })
    }

    /// The strips' jobs on rayon's pool: each strip's rows with its item
    /// of `jobs` (one an item, in order; strips past the items get none).
    pub fn jobs<J: Send>(
        &self,
        jobs: impl Iterator<Item = J>,
    ) -> impl IndexedParallelIterator<Item = (Range<usize>, J)> {
        let jobs: Vec<(Range<usize>, J)> = jobs
            .take(self.len())
            .enumerate()
            .map(|(i, job)| (self.range(i), job))
            .collect();
        jobs.into_par_iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The strips cover the rows once, in order, at most one a thread and
    /// ⌈H / min_rows⌉ in all.
    #[test]
    fn strips_cover_every_row_once() {
        let threads = rayon::current_num_threads();
        for height in 0..200usize {
            for min_rows in [0, 1, 4, 12, 124] {
                let s = Strips::new(height, min_rows);
                let rows: Vec<usize> = (0..s.len()).flat_map(|i| s.range(i)).collect();
                assert_eq!(rows, (0..height).collect::<Vec<_>>(), "{height} {min_rows}");
                assert!(
                    s.len() <= threads.max(1),
                    "{height} {min_rows}: {}",
                    s.len()
                );
                let most = height.div_ceil(min_rows.max(1)).max(1);
                assert!(s.len() <= most, "{height} {min_rows}: {}", s.len());
                assert_eq!(s.is_empty(), height == 0);
            }
        }
    }

    /// Strips as the passes cut them before: ⌈H / n⌉ rows for n =
    /// min(threads, ⌈H / min_rows⌉) strips.
    #[test]
    fn strip_rows_are_the_height_over_the_strips() {
        let threads = rayon::current_num_threads();
        for height in 1..500usize {
            for min_rows in [4, 12, 60, 124] {
                let strips = threads.min(height.div_ceil(min_rows)).max(1);
                let s = Strips::new(height, min_rows);
                assert_eq!(s.rows(), height.div_ceil(strips), "{height} {min_rows}");
            }
        }
    }

    #[test]
    fn parts_are_the_strips_rows_of_a_buffer() {
        let s = Strips { rows: 3, height: 7 };
        let mut buf: Vec<u32> = (0..14).collect();
        let parts: Vec<Vec<u32>> = s
            .parts(2, Some(&mut buf))
            .map(|p| p.expect("a part").to_vec())
            .collect();
        assert_eq!(parts, [(0..6).collect(), (6..12).collect(), vec![12, 13]]);
        assert!(s.parts::<u32>(2, None).all(|p| p.is_none()));
        assert_eq!(s.parts::<u32>(2, None).count(), 3);
    }

    #[test]
    fn jobs_carry_their_strips_rows_and_scratch() {
        let s = Strips { rows: 3, height: 7 };
        let mut pool: Vec<Vec<usize>> = vec![vec![9]];
        s.jobs(s.scratches(&mut pool)).for_each(|(rows, scratch)| {
            scratch.clear();
            scratch.extend(rows);
        });
        assert_eq!(pool, [vec![0, 1, 2], vec![3, 4, 5], vec![6]]);
        let mut pool: Vec<u8> = vec![0; 5];
        assert_eq!(s.scratches(&mut pool).len(), 3);
        assert_eq!(pool.len(), 5, "a larger pool is kept");
    }
}
