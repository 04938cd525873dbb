// tree_score.wgsl: the score of a tree ensemble (the learned classifiers)
// at every pixel of a band of rows (the n pixels from pixel first), from
// the band's feature vector, written as the count
// the mask kernel thresholds: OFFSET - score, floor where it is at most
// OFFSET - threshold. Integer only: integer thresholds on integer
// features, leaf values summed in fixed point (i32; the model file bounds
// |score| < 2^30, so nothing wraps).
//
// The model buffer: the roots of the trees (params.trees words), then two
// words per node, (feature, left child) for a split and (LEAF, value bits)
// for a leaf; a split's right child is its left child + 1. A split sends
// the pixel left when its value is below refdata[thr_base + node].
// Features 0..planes are the vector's planes, planes..2*planes the same
// planes (their thresholds transformed on the host from bottom-relative
// units), 2*planes the row position 1024*(row0 + y)/height, where the
// plan's rows are rows row0.. of a frame height rows high (the refdata
// words at rows_at, written by the engine each run).
// Twin: src/cpu/tree_score.rs. docs/SPEC.md, "Learned classifiers".

struct Params {
    n: u32,          // pixels of the band
    width: u32,
    rows_at: u32,    // refdata index of (row0, frame height)
    planes: u32,     // planes of the feature vector
    trees: u32,
    thr_base: u32,   // refdata index of node 0's threshold
    bias: u32,       // i32 bits: the score before any tree
    first: u32,      // the band's first pixel
}

const LEAF: u32 = 0xffffffffu;
const OFFSET: i32 = 1073741824;
const MAX_DEPTH: u32 = 32u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> vector: array<u32>;
@group(0) @binding(2) var<storage, read> model: array<u32>;
@group(0) @binding(3) var<storage, read> refdata: array<u32>;
@group(0) @binding(4) var<storage, read_write> count: array<u32>;

fn feature_value(f: u32, t: u32, y: u32) -> u32 {
    if (f >= 2u * params.planes) {
        let row0 = refdata[params.rows_at];
        let height = max(refdata[params.rows_at + 1u], 1u);
        return ((row0 + y) * 1024u) / height;
    }
    var plane = f;
    if (f >= params.planes) {
        plane = f - params.planes;
    }
    return vector[plane * params.n + t];
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let p = params.first + t;
    let y = p / params.width;
    var score = bitcast<i32>(params.bias);
    for (var tree = 0u; tree < params.trees; tree++) {
        var node = model[tree];
        for (var step = 0u; step <= MAX_DEPTH; step++) {
            let f = model[params.trees + 2u * node];
            let next = model[params.trees + 2u * node + 1u];
            if (f == LEAF) {
                score = score + bitcast<i32>(next);
                break;
            }
            let v = feature_value(f, t, y);
            if (v < refdata[params.thr_base + node]) {
                node = next;
            } else {
                node = next + 1u;
            }
        }
    }
    count[p] = bitcast<u32>(OFFSET - score);
}
