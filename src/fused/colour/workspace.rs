//! The memory the colour pass keeps between frames, and a frame's start:
//! the blur when the spec asks for one, the channel planes, and the
//! strips with their scratch.

use super::planes::channel_planes;
use super::spec::{ColourSpec, Prepared};
use crate::fused::strips::Strips;

/// Per-strip working memory, kept between frames.
#[derive(Default)]
pub struct Scratch {
    /// Per channel, the padded columns' bin counts (L lanes a column).
    pub(super) columns: Vec<u16>,
    /// Per channel, the padded columns' sums.
    pub(super) sums: Vec<u32>,
    /// Per channel, the padded columns' sums of squares.
    pub(super) squares: Vec<u32>,
    /// The row's counts of failed tests (or entropy sums, on a bottom run).
    pub(super) row_count: Vec<u32>,
    /// The row's window bin counts (L lanes a pixel).
    pub(super) windows: Vec<u16>,
    /// The row's window sums S1.
    pub(super) window_sums: Vec<u32>,
    /// The row's window sums of squares S2.
    pub(super) window_squares: Vec<u32>,
}

/// Memory the pass keeps between frames (no allocation per frame once warm).
#[derive(Default)]
pub struct Workspace {
    blurred: Vec<u32>,
    planes: Vec<[u8; 4]>,
    strips: Vec<Scratch>,
}

impl Workspace {
    /// The pixels the last pass took its channels from: `rgb`, or its blur
    /// when the spec asks for one.
    pub fn source<'a>(&'a self, spec: &ColourSpec, rgb: &'a [u32]) -> &'a [u32] {
        if spec.blur {
            &self.blurred
        } else {
            rgb
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.planes.capacity() + self.blurred.capacity())
            + self
                .strips
                .iter()
                .map(|s| {
                    2 * s.columns.capacity()
                        + 4 * (s.sums.capacity() + s.squares.capacity() + s.row_count.capacity())
                })
                .sum::<usize>()
    }
}

/// The frame's channel planes (of its blur, when the spec asks for one),
/// its strips (one a thread, at most one per four windows' rows) and a
/// scratch a strip.
pub(super) fn prepare<'w>(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &'w mut Workspace,
) -> (&'w [[u8; 4]], Strips, std::slice::IterMut<'w, Scratch>) {
    let source = if prepared.spec.blur {
        crate::fused::blur::binomial(rgb, width, height, &mut ws.blurred);
        &ws.blurred
    } else {
        rgb
    };
    channel_planes(&prepared.spec, source, width, prepared.avx2, &mut ws.planes);
    let strips = Strips::new(height, 4 * prepared.spec.window as usize);
    (&ws.planes, strips, strips.scratches(&mut ws.strips))
}
