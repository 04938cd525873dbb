// colour.wgsl: RGB8 to the packed channel plane (HSV, HSI intensity, grey).
// Twin: src/cpu/colour.rs. Formulas: docs/SPEC.md, "Stage 1".

struct Params {
    n: u32,        // pixels
    _p1: u32, _p2: u32, _p3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rgb: array<u32>;
@group(0) @binding(2) var<storage, read_write> channels: array<u32>;

// H in 0..179 (half degrees, rounded half up), S and V in 0..255.
fn hsv(r: u32, g: u32, b: u32) -> vec3<u32> {
    let v = max(r, max(g, b));
    let mn = min(r, min(g, b));
    let d = v - mn;
    var s = 0u;
    if (v > 0u) {
        s = (255u * d + v / 2u) / v;
    }
    var h = 0u;
    if (d > 0u) {
        var base = 0i;
        var num = 0i;
        if (v == r) {
            base = 0i;
            num = i32(g) - i32(b);
        } else if (v == g) {
            base = 60i;
            num = i32(b) - i32(r);
        } else {
            base = 120i;
            num = i32(r) - i32(g);
        }
        let di = i32(d);
        let top = u32((base + 180i) * 2i * di + 60i * num + di);
        h = (top / (2u * d)) % 180u;
    }
    return vec3<u32>(h, s, v);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = flat_index(gid, nwg);
    if (p >= params.n) {
        return;
    }
    let px = rgb[p];
    let r = px & 255u;
    let g = (px >> 8u) & 255u;
    let b = (px >> 16u) & 255u;
    let c = hsv(r, g, b);
    let intensity = (r + g + b) / 3u;
    let grey = (77u * r + 150u * g + 29u * b + 128u) >> 8u;
    channels[2u * p] = c.x | (c.y << 8u) | (c.z << 16u) | (intensity << 24u);
    channels[2u * p + 1u] = r | (g << 8u) | (b << 16u) | (grey << 24u);
}
