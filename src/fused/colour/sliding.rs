//! The sliding sums of one channel along a row: the padded column data
//! of a row (`Row`) slid into every pixel's window counts and sums
//! (`Windows`), in loops of plain adds the compiler vectorises.

/// One channel's padded column data for one row.
pub(super) struct Row<'a, const L: usize> {
    /// Each padded column's bin counts (column x at index x + r).
    pub(super) cols: &'a [[u16; L]],
    /// Each padded column's sum of values.
    pub(super) sums: &'a [u32],
    /// Each padded column's sum of squared values.
    pub(super) squares: &'a [u32],
    /// The row's pixels.
    pub(super) width: usize,
    /// The window's radius.
    pub(super) r: usize,
}

impl<const L: usize> Row<'_, L> {
    /// The window counts and sums of every pixel of the row, slid along it
    /// (a loop of plain adds over arrays, which the compiler vectorises;
    /// the lanes by index, as the slide's lanes below).
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn windows(&self, counts: &mut [[u16; L]], s1: &mut [u32], s2: &mut [u32]) {
        let d = 2 * self.r + 1;
        let mut win = [0u16; L];
        let (mut a, mut b) = (0u32, 0u32);
        for i in 0..d {
            for l in 0..L {
                win[l] += self.cols[i][l];
            }
            a += self.sums[i];
            b += self.squares[i];
        }
        let (counts, s1, s2) = (
            &mut counts[..self.width],
            &mut s1[..self.width],
            &mut s2[..self.width],
        );
        for x in 0..self.width {
            counts[x] = win;
            (s1[x], s2[x]) = (a, b);
            let (enter, leave) = (&self.cols[x + d], &self.cols[x]);
            for l in 0..L {
                win[l] = win[l].wrapping_add(enter[l]).wrapping_sub(leave[l]);
            }
            a = a.wrapping_add(self.sums[x + d]).wrapping_sub(self.sums[x]);
            b = b
                .wrapping_add(self.squares[x + d])
                .wrapping_sub(self.squares[x]);
        }
    }
}

/// One channel's window counts and sums along a row.
pub(super) struct Windows<'a, const L: usize> {
    /// Each pixel's window bin counts.
    pub(super) counts: &'a [[u16; L]],
    /// Each pixel's window sum S1.
    pub(super) sums: &'a [u32],
    /// Each pixel's window sum of squares S2.
    pub(super) squares: &'a [u32],
}

impl<const L: usize> Windows<'_, L> {
    /// Calls `f(x, counts, S1, S2)` for every pixel of the row.
    #[inline(always)]
    pub(super) fn slide(&self, mut f: impl FnMut(usize, &[u16; L], u32, u32)) {
        for (x, (win, (&s1, &s2))) in self
            .counts
            .iter()
            .zip(self.sums.iter().zip(self.squares))
            .enumerate()
        {
            f(x, win, s1, s2);
        }
    }
}
