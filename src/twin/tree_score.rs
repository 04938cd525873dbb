//! Twin of `shaders/tree_score.wgsl`: the score of a tree ensemble at every
//! pixel of a band of rows (the `n` pixels from pixel `first`), from the
//! band's feature vector, written as a count the mask
//! kernel thresholds (`OFFSET - score`; floor where it is at most
//! `OFFSET - threshold`).
//!
//! The model buffer holds the roots of the trees (`trees` words), then two
//! words per node: (feature, left child) for a split, (`LEAF`, value as
//! i32 bits) for a leaf; a split's right child is its left child + 1. A
//! split sends a pixel left when its value is below the node's threshold,
//! `refdata[thr_base + node]`. Features `0..planes` are the vector's
//! planes, `planes..2·planes` the same planes against thresholds the host
//! transformed from bottom-relative units (docs/SPEC.md), and `2·planes`
//! the row position `1024·(row0 + y) / height`: the plan's rows are rows
//! `row0..` of a frame `height` rows high, the two refdata words at
//! `rows_at` (the engine writes them each run, so a band of rows scores
//! as the whole frame would).

crate::uniform::uniform! {
    /// Uniform of the kernel; fields as in the shader.
    pub struct Params {
        n,
        width,
        rows_at,
        planes,
        trees,
        thr_base,
        bias,
        first,
    }
}

/// The feature word of a leaf node.
pub const LEAF: u32 = u32::MAX;

/// Scores are offset by this to make the count non-negative (|score| < 2^30).
pub const OFFSET: u32 = 1 << 30;

/// Steps a walk down one tree may take (the model's depth bound).
pub const MAX_DEPTH: u32 = 32;

/// The row position of the plan's row `y`: `1024·(row0 + y) / height`,
/// with (row0, height) the refdata words at `rows_at` (a height of 0 read
/// as 1).
pub fn position(p: &Params, refdata: &[u32], y: u32) -> u32 {
    let (row0, height) = (refdata[p.rows_at as usize], refdata[p.rows_at as usize + 1]);
    ((row0 + y) * 1024) / height.max(1)
}

/// The value of feature `f` at the band's pixel `t` (row `y`).
pub fn feature_value(p: &Params, refdata: &[u32], vector: &[u32], f: u32, t: u32, y: u32) -> u32 {
    if f >= 2 * p.planes {
        return position(p, refdata, y);
    }
    let plane = if f >= p.planes { f - p.planes } else { f };
    vector[(plane * p.n + t) as usize]
}

/// Runs every thread of the kernel.
pub fn run(p: &Params, vector: &[u32], model: &[u32], refdata: &[u32], count: &mut [u32]) {
    for t in 0..p.n {
        let q = p.first + t;
        let y = q / p.width;
        let mut score = p.bias as i32;
        for tree in 0..p.trees {
            let mut node = model[tree as usize];
            for _ in 0..=MAX_DEPTH {
                let f = model[(p.trees + 2 * node) as usize];
                let next = model[(p.trees + 2 * node + 1) as usize];
                if f == LEAF {
                    score += next as i32;
                    break;
                }
                let v = feature_value(p, refdata, vector, f, t, y);
                node = if v < refdata[(p.thr_base + node) as usize] {
                    next
                } else {
                    next + 1
                };
            }
        }
        count[q as usize] = (OFFSET as i32 - score) as u32;
    }
}
