//! Twin of `shaders/colour.wgsl`: RGB8 to the packed channel plane.
//! Word 0 of a pixel: H | S<<8 | V<<16 | I<<24; word 1: R | G<<8 | B<<16 | Y<<24.

crate::uniform::uniform! {
    /// Uniform of the colour kernel.
    pub struct Params {
        /// Pixels.
        n,
        _p1,
        _p2,
        _p3,
    }
}

/// H (0..179, half degrees, rounded half up), S and V (0..255) of one RGB8
/// pixel, in the shader's shape (explicit guards rather than checked ops).
#[allow(clippy::manual_checked_ops)]
pub fn hsv(r: u32, g: u32, b: u32) -> [u32; 3] {
    let v = r.max(g.max(b));
    let mn = r.min(g.min(b));
    let d = v - mn;
    let mut s = 0;
    if v > 0 {
        s = (255 * d + v / 2) / v;
    }
    let mut h = 0;
    if d > 0 {
        let (base, num) = if v == r {
            (0i32, g as i32 - b as i32)
        } else if v == g {
            (60, b as i32 - r as i32)
        } else {
            (120, r as i32 - g as i32)
        };
        let di = d as i32;
        let top = ((base + 180) * 2 * di + 60 * num + di) as u32;
        h = (top / (2 * d)) % 180;
    }
    [h, s, v]
}

fn rgb(px: u32) -> (u32, u32, u32) {
    (px & 255, (px >> 8) & 255, (px >> 16) & 255)
}

/// Word 0 of a packed RGB pixel (R | G<<8 | B<<16): H | S<<8 | V<<16 | I<<24.
pub fn hsv_word(px: u32) -> u32 {
    let (r, g, b) = rgb(px);
    let [h, s, v] = hsv(r, g, b);
    let intensity = (r + g + b) / 3;
    h | (s << 8) | (v << 16) | (intensity << 24)
}

/// Word 1 of a packed RGB pixel: R | G<<8 | B<<16 | Y<<24.
pub fn rgb_word(px: u32) -> u32 {
    let (r, g, b) = rgb(px);
    let grey = (77 * r + 150 * g + 29 * b + 128) >> 8;
    r | (g << 8) | (b << 16) | (grey << 24)
}

/// The two channel words of one packed RGB pixel (R | G<<8 | B<<16).
pub fn channel_words(px: u32) -> [u32; 2] {
    [hsv_word(px), rgb_word(px)]
}

/// Runs the kernel over all pixels.
pub fn run(params: &Params, rgb: &[u32], channels: &mut [u32]) {
    for p in 0..params.n as usize {
        let [w0, w1] = channel_words(rgb[p]);
        channels[2 * p] = w0;
        channels[2 * p + 1] = w1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hsv_by_hand() {
        assert_eq!(hsv(0, 0, 0), [0, 0, 0]);
        assert_eq!(hsv(255, 255, 255), [0, 0, 255]);
        assert_eq!(hsv(255, 0, 0), [0, 255, 255]);
        // Green 120 degrees, blue 240 degrees: half degrees 60 and 120.
        assert_eq!(hsv(0, 255, 0), [60, 255, 255]);
        assert_eq!(hsv(0, 0, 255), [120, 255, 255]);
        // Magenta-ish red: R=200, G=0, B=100 is 330 degrees -> 165.
        assert_eq!(hsv(200, 0, 100), [165, 255, 200]);
        // Orange 30 degrees -> 15; S = (255*200 + 100) / 200 = 255.
        assert_eq!(hsv(200, 100, 0), [15, 255, 200]);
        // Grey-blue: V=100, min=50, S = (255*50 + 50) / 100 = 128.
        assert_eq!(hsv(50, 50, 100), [120, 128, 100]);
    }

    #[test]
    fn intensity_and_grey() {
        let [_, w1] = channel_words(10 | (20 << 8) | (31 << 16));
        assert_eq!(w1 & 0xffffff, 10 | (20 << 8) | (31 << 16));
        // Y = (770 + 3000 + 899 + 128) >> 8 = 18.
        assert_eq!(w1 >> 24, 18);
        let [w0, _] = channel_words(10 | (20 << 8) | (31 << 16));
        assert_eq!(w0 >> 24, 61 / 3);
    }
}
