// sobel.wgsl: integer Sobel gradient magnitude of the grey channel,
// floor(sqrt(gx^2 + gy^2)) in 0..1442, replicate border.
// Twin: src/cpu/sobel.rs. docs/SPEC.md, "Stage 3".

struct Params {
    n: u32,
    width: u32,
    height: u32,
    _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> channels: array<u32>;
@group(0) @binding(2) var<storage, read_write> gradient: array<u32>;

fn grey(x: i32, y: i32) -> i32 {
    let p = clamp_coord(y, params.height) * params.width + clamp_coord(x, params.width);
    return i32(channels[2u * p + 1u] >> 24u);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let x = i32(p % params.width);
    let y = i32(p / params.width);
    let gx = (grey(x + 1, y - 1) + 2 * grey(x + 1, y) + grey(x + 1, y + 1))
        - (grey(x - 1, y - 1) + 2 * grey(x - 1, y) + grey(x - 1, y + 1));
    let gy = (grey(x - 1, y + 1) + 2 * grey(x, y + 1) + grey(x + 1, y + 1))
        - (grey(x - 1, y - 1) + 2 * grey(x, y - 1) + grey(x + 1, y - 1));
    gradient[p] = isqrt(u32(gx * gx + gy * gy));
}
