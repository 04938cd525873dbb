//! Frames whose plan has a buffer larger than the backend holds (a GPU
//! adapter's binding limit), run in row bands: the plan of a band of
//! whole rows, run on each band of the frame with `plan::halo` rows of
//! context on either side, its inner rows stitched into buffers laid out
//! as the whole frame's plan lays them out (docs/SPEC.md, "Row bands").

use super::Engine;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::methods::{build_plan, PlanKey, Role};
use crate::plan::{BufId, Plan};

/// How a frame size runs in bands: the band plan's height and the rows
/// of context it needs on each side of the rows it keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Bands {
    /// Rows of each band's plan.
    pub(super) rows: u32,
    /// Rows of context on each side.
    pub(super) halo: u32,
}

impl Bands {
    /// Per band of a frame `height` rows high: its first row in the frame,
    /// the first row it keeps and how many. The kept rows tile the frame;
    /// each lies `halo` rows or more inside its band, except where the
    /// band's edge is the frame's.
    pub(super) fn windows(&self, height: u32) -> Vec<(u32, u32, u32)> {
        let keep = self.rows - 2 * self.halo;
        (0..height)
            .step_by(keep as usize)
            .map(|y0| {
                let first = y0.saturating_sub(self.halo).min(height - self.rows);
                (first, y0, keep.min(height - y0))
            })
            .collect()
    }
}

/// The most bytes of all the buffers of a band's plan: a quarter of the
/// plan cache's budget, so that a frame size's front and bottom band plans
/// stay cached side by side (and a band's memory stays bounded).
pub const BAND_PLAN_BYTES: u64 = super::PLAN_BUDGET_BYTES / 4;

/// The most bytes of all the buffers of a whole frame's plan: a larger
/// one runs in bands where its backend allocates the buffers and the plan
/// is row-local (so a GPU or the reference holds a few hundred MB at
/// 4096x2160, not gigabytes), else whole.
pub const WHOLE_PLAN_BYTES: u64 = super::PLAN_BUDGET_BYTES;

/// The largest buffer of a plan: its name and bytes.
fn largest_buffer(plan: &Plan) -> (&str, u64) {
    plan.buffers
        .iter()
        .map(|b| (b.name.as_str(), 4 * b.words as u64))
        .max_by_key(|&(_, bytes)| bytes)
        .expect("a plan has buffers")
}

/// Every buffer a run may read, for the halo: the mask, the counts, the
/// channel plane, the gradient and the feature buffers.
fn readable(plan: &Plan) -> Vec<BufId> {
    let mut v: Vec<BufId> = [plan.mask, plan.count, plan.gradient, Some(plan.channels)]
        .into_iter()
        .flatten()
        .collect();
    v.extend(plan.features.iter().chain(&plan.tested).map(|f| f.buf));
    v
}

/// How a per-pixel buffer lies: `planes` planes, each of the frame's rows
/// in turn, `row_bytes` bytes a row.
#[derive(Clone, Copy, Debug)]
struct RowLayout {
    planes: usize,
    row_bytes: usize,
}

impl RowLayout {
    /// The layout of a buffer of the plan, or an error naming it when it
    /// is not one row after another (reference data, models, scratch).
    fn of(plan: &Plan, buf: BufId) -> Result<RowLayout> {
        let w = plan.width as usize;
        let one = |row_bytes| {
            Ok(RowLayout {
                planes: 1,
                row_bytes,
            })
        };
        if plan.mask == Some(buf) {
            return one(w);
        }
        if plan.channels == buf {
            return one(8 * w);
        }
        if plan.count == Some(buf) || plan.gradient == Some(buf) {
            return one(4 * w);
        }
        if let Some(f) = plan
            .features
            .iter()
            .chain(&plan.tested)
            .find(|f| f.buf == buf)
        {
            let row_words = if f.packed { w.div_ceil(2) } else { w };
            return Ok(RowLayout {
                planes: f.planes as usize,
                row_bytes: 4 * row_words,
            });
        }
        Err(Error::Backend(format!(
            "buffer `{}` is not a per-pixel buffer, so it cannot be read in row bands",
            plan.buffers[buf].name
        )))
    }

    /// Words of the buffer at a height.
    fn words(&self, height: u32) -> usize {
        (self.planes * height as usize * self.row_bytes).div_ceil(4)
    }

    /// Copies `rows` rows from row `from` of `src` (`src_height` rows a
    /// plane) to row `to` of `dst` (`dst_height` rows a plane), every plane.
    #[allow(clippy::too_many_arguments)]
    fn copy_rows(
        &self,
        src: &[u32],
        src_height: u32,
        from: u32,
        dst: &mut [u32],
        dst_height: u32,
        to: u32,
        rows: u32,
    ) {
        let (src, dst) = (
            bytemuck::cast_slice::<u32, u8>(src),
            bytemuck::cast_slice_mut::<u32, u8>(dst),
        );
        let len = rows as usize * self.row_bytes;
        for p in 0..self.planes {
            let a = (p * src_height as usize + from as usize) * self.row_bytes;
            let b = (p * dst_height as usize + to as usize) * self.row_bytes;
            dst[b..b + len].copy_from_slice(&src[a..a + len]);
        }
    }
}

impl Engine {
    /// The most bytes one buffer may hold: the backend's limit and the
    /// engine's own (`with_buffer_limit`), whichever is smaller; None where
    /// any size fits.
    pub fn buffer_limit(&self) -> Option<u64> {
        match (self.backend.buffer_limit(), self.buffer_limit) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The rows of each band a frame of this size and role runs in on this
    /// engine, or None where it runs whole; an error where it must run in
    /// bands and cannot.
    pub fn band_rows(&mut self, width: u32, height: u32, role: Role) -> Result<Option<u32>> {
        let key = PlanKey {
            width,
            height,
            role,
        };
        Ok(self.bands(key)?.map(|b| b.rows))
    }

    /// An error naming `what` where frames of `key` run in bands: what
    /// needs the whole frame's plan (its buffers, a trace, a profile)
    /// cannot have it on this backend.
    pub(super) fn whole(&mut self, key: PlanKey, what: &str) -> Result<()> {
        match self.bands(key)? {
            None => Ok(()),
            Some(b) => Err(Error::FrameSize {
                width: key.width,
                height: key.height,
                reason: format!(
                    "{what} needs the whole frame's plan, and on {} frames of this size run in row bands of {} rows",
                    self.backend.name(),
                    b.rows
                ),
            }),
        }
    }

    /// Whether the plan of `key` runs in bands on this backend, and how: it
    /// must where a buffer is over the limit, and does where its buffers
    /// are over `WHOLE_PLAN_BYTES` and the backend allocates them; an
    /// error where it must and cannot (a plan that is not row-local, or a
    /// frame whose bands would hold no row of their own).
    pub(super) fn bands(&mut self, key: PlanKey) -> Result<Option<Bands>> {
        if let Some(b) = self.bands.get(&key) {
            return Ok(*b);
        }
        let limit = self.buffer_limit();
        let plan = build_plan(key, &self.params)?;
        let (name, bytes) = largest_buffer(&plan);
        // Must: a buffer over the limit. Should: a plan whose buffers the
        // backend allocates, over the budget of a whole frame's plan.
        let must = limit.is_some_and(|l| bytes > l);
        let should = plan.bytes() > WHOLE_PLAN_BYTES && self.backend.allocates(&plan);
        let fits = |p: &Plan| {
            limit.is_none_or(|l| largest_buffer(p).1 <= l) && p.bytes() <= BAND_PLAN_BYTES
        };
        let bands = if !must && !should {
            None
        } else {
            let fail = |reason: String| {
                Error::FrameSize {
                width: key.width,
                height: key.height,
                reason: format!(
                    "buffer `{name}` needs {bytes} bytes, over the {} bytes {} holds in one buffer, and {reason}",
                    limit.unwrap_or(0),
                    self.backend.name()
                ),
            }
            };
            let halo = match crate::plan::halo(&plan, &readable(&plan)) {
                Ok(h) => h,
                Err(why) if must => {
                    return Err(fail(format!("the plan cannot run in row bands: {why}")))
                }
                Err(_) => return Ok(self.remember(key, None)), // it fits: whole
            };
            let mut rows = key.height;
            loop {
                let band = build_plan(
                    PlanKey {
                        height: rows,
                        ..key
                    },
                    &self.params,
                )?;
                if fits(&band) {
                    break;
                }
                // The buffers grow with the rows: shrink in proportion.
                let (_, b) = largest_buffer(&band);
                let shrink = limit
                    .map_or(1.0, |l| l as f64 / b as f64)
                    .min(BAND_PLAN_BYTES as f64 / band.bytes() as f64);
                rows = ((rows as f64 * shrink) as u32).min(rows - 1);
                if rows <= 2 * halo {
                    if !must {
                        return Ok(self.remember(key, None));
                    }
                    return Err(fail(format!(
                        "a band that fits leaves no row inside its {halo} rows of context on each side"
                    )));
                }
            }
            Some(Bands { rows, halo })
        };
        Ok(self.remember(key, bands))
    }

    /// Keeps how frames of `key` run.
    fn remember(&mut self, key: PlanKey, bands: Option<Bands>) -> Option<Bands> {
        self.bands.insert(key, bands);
        bands
    }

    /// Runs the plan of `key` on a frame, in bands when the backend needs
    /// them, and returns the `read` buffers laid out as the whole frame's
    /// plan lays them out, with the key of the plan that ran (whose
    /// feature descriptions they follow).
    pub(super) fn run_rows(
        &mut self,
        frame: &Frame,
        key: PlanKey,
        refdata: Option<&[u32]>,
        read: impl Fn(&Plan) -> Vec<BufId>,
    ) -> Result<(Vec<Vec<u32>>, PlanKey)> {
        let layout = crate::methods::ref_layout(key.role, &self.params);
        let Some(bands) = self.bands(key)? else {
            let placed = refdata.map(|r| layout.placed(r, 0, frame.height));
            return Ok((self.run(frame, key, placed.as_deref(), read)?, key));
        };
        let band_key = PlanKey {
            height: bands.rows,
            ..key
        };
        let mut whole: Vec<Vec<u32>> = Vec::new();
        for (first, kept, count) in bands.windows(frame.height) {
            let part = frame.rows(first, bands.rows);
            let placed = refdata.map(|r| layout.placed(r, first, frame.height));
            let out = self.run(&part, band_key, placed.as_deref(), &read)?;
            let plan = &self.cache.plans[&band_key].plan;
            let layouts = read(plan)
                .into_iter()
                .map(|b| RowLayout::of(plan, b))
                .collect::<Result<Vec<_>>>()?;
            if whole.is_empty() {
                whole = layouts
                    .iter()
                    .map(|l| vec![0; l.words(frame.height)])
                    .collect();
            }
            for ((dst, src), l) in whole.iter_mut().zip(&out).zip(&layouts) {
                l.copy_rows(
                    src,
                    bands.rows,
                    kept - first,
                    dst,
                    frame.height,
                    kept,
                    count,
                );
            }
        }
        Ok((whole, band_key))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_rows_tile_the_frame_inside_their_bands() {
        for (rows, halo, height) in [
            (40, 7, 1000),
            (15, 7, 16),
            (3, 1, 3),
            (9, 0, 10),
            (64, 15, 65),
        ] {
            let b = Bands { rows, halo };
            let mut next = 0;
            for (first, keep, n) in b.windows(height) {
                assert_eq!(keep, next, "{rows} {halo} {height}");
                assert!(n >= 1 && first + rows <= height);
                assert!(first == 0 || keep >= first + halo);
                assert!(first + rows == height || keep + n + halo <= first + rows);
                next = keep + n;
            }
            assert_eq!(next, height);
        }
    }
}
