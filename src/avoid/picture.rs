//! The local map as a picture beside the frame: top-down in the body
//! frame (forward up, 6 m across, the drone a quarter from the bottom),
//! unknown grey, free green, obstacles red; the newest scan's ends
//! (yellow where it ranged an obstacle) and the planner's heading (cyan).

use super::grid::{EvidenceGrid, OCCUPIED_AT};
use super::odometry::OdoPose;
use super::planner::{heading_diff, Plan};
use super::scan::Scan;
use image::{Rgb, RgbImage};

/// Metres across the picture.
const SPAN: f64 = 6.0;

/// Draws the map around `pose` into a `side` x `side` picture.
pub fn draw_map(
    map: &EvidenceGrid,
    scan: Option<&Scan>,
    plan: Option<Plan>,
    pose: &OdoPose,
    side: u32,
) -> RgbImage {
    let side = side.max(16);
    let scale = side as f64 / SPAN;
    let origin = (side as f64 / 2.0, side as f64 * 0.75);
    let to_px = |forward: f64, right: f64| (origin.0 + right * scale, origin.1 - forward * scale);
    let mut img = RgbImage::from_fn(side, side, |u, v| {
        let right = (u as f64 + 0.5 - origin.0) / scale;
        let forward = (origin.1 - v as f64 - 0.5) / scale;
        let e = map
            .grid
            .get(map.grid.cell_of(pose.to_world(forward, right)));
        match e {
            e if e >= OCCUPIED_AT => Rgb([220, 40, 40]),
            e if e < 0 => Rgb([30, 90 + (-e as u8).min(8) * 10, 40]),
            e if e > 0 => Rgb([120, 70, 70]),
            _ => Rgb([70, 70, 70]),
        }
    });
    let mut dot = |(x, y): (f64, f64), r: i64, c: Rgb<u8>| {
        for dy in -r..=r {
            for dx in -r..=r {
                let (px, py) = (x as i64 + dx, y as i64 + dy);
                if (0..side as i64).contains(&px) && (0..side as i64).contains(&py) {
                    img.put_pixel(px as u32, py as u32, c);
                }
            }
        }
    };
    if let Some(scan) = scan {
        for ray in &scan.rays {
            let c = if ray.open {
                Rgb([160, 160, 90])
            } else {
                Rgb([255, 230, 0])
            };
            dot(
                to_px(ray.range * ray.bearing.cos(), ray.range * ray.bearing.sin()),
                0,
                c,
            );
        }
    }
    if let Some(t) = plan.and_then(|p| p.target_deg) {
        let a = heading_diff(t, pose.heading_deg).to_radians();
        for k in 0..=40 {
            let d = 2.0 * k as f64 / 40.0;
            dot(to_px(d * a.cos(), d * a.sin()), 0, Rgb([0, 230, 255]));
        }
    }
    let r = (0.26 * scale).round().max(1.0) as i64;
    dot(to_px(0.0, 0.0), r, Rgb([255, 255, 255]));
    img
}

/// `left` and `right` side by side on black, as tall as the taller.
pub fn beside(left: &RgbImage, right: &RgbImage) -> RgbImage {
    let h = left.height().max(right.height());
    let mut out = RgbImage::new(left.width() + right.width(), h);
    image::imageops::replace(&mut out, left, 0, 0);
    image::imageops::replace(&mut out, right, left.width() as i64, 0);
    out
}

#[cfg(test)]
mod tests {
    use super::super::scan::Ray;
    use super::*;

    #[test]
    fn an_obstacle_ahead_is_drawn_above_the_drone_and_the_heading_points_at_the_target() {
        let mut map = EvidenceGrid::new();
        let pose = OdoPose {
            heading_deg: 90.0,
            altitude: 0.8,
            ..Default::default()
        };
        let rays = vec![Ray {
            bearing: 0.0,
            range: 2.0,
            near: 1.0,
            open: false,
            confidence: 1.0,
        }];
        let scan = Scan { rays };
        map.insert(&scan, &pose);
        let plan = Plan {
            target_deg: Some(180.0),
            speed: 0.0,
            yaw: 0.5,
            clearance: 1.0,
        };
        let img = draw_map(&map, Some(&scan), Some(plan), &pose, 120);
        // 20 px a metre; the drone at (60, 90) (column 59 is the cells just
        // left of its axis): the obstacle 2 m up, the
        // free floor between, the target (90 degrees right) to the right.
        assert_eq!(img.get_pixel(60, 50), &Rgb([255, 230, 0]));
        assert_eq!(img.get_pixel(59, 49).0[0], 220);
        assert!(img.get_pixel(59, 62).0[1] >= 90 && img.get_pixel(59, 62).0[0] == 30);
        assert_eq!(img.get_pixel(90, 90), &Rgb([0, 230, 255]));
        assert_eq!(img.get_pixel(60, 90), &Rgb([255, 255, 255]));
        assert_eq!(img.get_pixel(5, 5), &Rgb([70, 70, 70]));
        let both = beside(&RgbImage::new(200, 100), &img);
        assert_eq!(both.dimensions(), (320, 120));
    }
}
