// cnn_input.wgsl: the convolutional classifier's input grid, one thread a
// cell of cell x cell pixels: the floored means of R, G, B over the cell's pixels inside the
// frame, then each relative to the bottom frames' value of its channel,
// clamp(128 + mean - bottom, 0, 255). Planes of the grid, channel-major.
// Twin: src/cpu/cnn_input.rs. docs/SPEC.md, "The convolutional classifier".

struct Params {
    n: u32,           // cells
    width: u32,
    height: u32,
    grid_width: u32,
    ref_base: u32,    // the bottom values of R, G, B in refdata
    cell: u32,        // side of a cell, pixels
    _p6: u32,
    _p7: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rgb: array<u32>;
@group(0) @binding(2) var<storage, read> refdata: array<u32>;
@group(0) @binding(3) var<storage, read_write> grid: array<u32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let t = flat_index(gid, nwg);
    if (t >= params.n) {
        return;
    }
    let x0 = params.cell * (t % params.grid_width);
    let y0 = params.cell * (t / params.grid_width);
    let x1 = min(x0 + params.cell, params.width);
    let y1 = min(y0 + params.cell, params.height);
    var sums = vec3<u32>(0u, 0u, 0u);
    for (var y = y0; y < y1; y++) {
        for (var x = x0; x < x1; x++) {
            let px = rgb[y * params.width + x];
            sums += vec3<u32>(px & 255u, (px >> 8u) & 255u, (px >> 16u) & 255u);
        }
    }
    let count = (x1 - x0) * (y1 - y0);
    for (var c = 0u; c < 3u; c++) {
        let mean = sums[c] / count;
        let bottom = i32(refdata[params.ref_base + c]);
        grid[c * params.n + t] = mean;
        grid[(3u + c) * params.n + t] = u32(clamp(128 + i32(mean) - bottom, 0, 255));
    }
}
