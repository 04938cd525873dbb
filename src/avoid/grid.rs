//! A local evidence grid around the drone, in the odometry frame
//! (docs/SPEC.md, "The local map"): each scan clears the floor it saw and
//! marks its obstacles; evidence decays so that dead-reckoning drift
//! stays small; the grid rolls with the drone so its memory is bounded.

use super::odometry::OdoPose;
use super::scan::Scan;

/// A square grid of `side` x `side` cells of `cell` metres that rolls
/// (by whole cells) to keep the drone near its middle.
#[derive(Clone, Debug)]
pub struct Rolling<T> {
    /// Cell side, metres.
    pub cell: f64,
    side: usize,
    /// World cell index of the grid's first cell.
    origin: [i64; 2],
    values: Vec<T>,
}

impl<T: Copy + Default> Rolling<T> {
    /// A grid centred on the odometry origin.
    pub fn new(cell: f64, side: usize) -> Rolling<T> {
        let half = side as i64 / 2;
        Rolling {
            cell,
            side,
            origin: [-half, -half],
            values: vec![T::default(); side * side],
        }
    }

    /// Cells a side.
    pub fn side(&self) -> usize {
        self.side
    }

    /// The world cell holding point `p`.
    pub fn cell_of(&self, p: [f64; 2]) -> [i64; 2] {
        [
            (p[0] / self.cell).floor() as i64,
            (p[1] / self.cell).floor() as i64,
        ]
    }

    /// The centre of world cell `c`, metres.
    pub fn centre(&self, c: [i64; 2]) -> [f64; 2] {
        [
            (c[0] as f64 + 0.5) * self.cell,
            (c[1] as f64 + 0.5) * self.cell,
        ]
    }

    fn index(&self, c: [i64; 2]) -> Option<usize> {
        let (x, y) = (c[0] - self.origin[0], c[1] - self.origin[1]);
        let n = self.side as i64;
        ((0..n).contains(&x) && (0..n).contains(&y)).then(|| (y * n + x) as usize)
    }

    /// The value of world cell `c` (the default outside the grid).
    pub fn get(&self, c: [i64; 2]) -> T {
        self.index(c).map_or_else(T::default, |i| self.values[i])
    }

    /// Changes world cell `c` (nothing outside the grid).
    pub fn update(&mut self, c: [i64; 2], f: impl FnOnce(T) -> T) {
        if let Some(i) = self.index(c) {
            self.values[i] = f(self.values[i]);
        }
    }

    /// Rolls the grid so that point `p` is within a quarter of its side of
    /// the middle; cells that leave are forgotten, new ones are default.
    pub fn follow(&mut self, p: [f64; 2]) {
        let c = self.cell_of(p);
        let n = self.side as i64;
        let mid = [self.origin[0] + n / 2, self.origin[1] + n / 2];
        if (c[0] - mid[0]).abs() <= n / 4 && (c[1] - mid[1]).abs() <= n / 4 {
            return;
        }
        let origin = [c[0] - n / 2, c[1] - n / 2];
        let mut values = vec![T::default(); self.values.len()];
        for y in 0..n {
            for x in 0..n {
                let world = [origin[0] + x, origin[1] + y];
                values[(y * n + x) as usize] = self.get(world);
            }
        }
        self.origin = origin;
        self.values = values;
    }

    /// Every cell's world index and value.
    pub fn cells(&self) -> impl Iterator<Item = ([i64; 2], T)> + '_ {
        let n = self.side as i64;
        self.values.iter().enumerate().map(move |(i, &v)| {
            (
                [self.origin[0] + i as i64 % n, self.origin[1] + i as i64 / n],
                v,
            )
        })
    }

    /// Changes every cell.
    pub fn map_all(&mut self, f: impl Fn(T) -> T) {
        for v in &mut self.values {
            *v = f(*v);
        }
    }
}

/// Evidence bounds and steps (docs/SPEC.md, "The local map").
pub const OCCUPIED_MAX: i8 = 16;
/// Most free evidence.
pub const FREE_MIN: i8 = -8;
/// Added for an obstacle seen.
pub const HIT: i8 = 4;
/// Evidence at which a cell counts as an obstacle.
pub const OCCUPIED_AT: i8 = 2;
/// Seconds between decay steps (each moves every cell one step to 0).
pub const DECAY_EVERY: f64 = 0.5;

/// The evidence grid: 0 unknown, negative free, positive obstacle.
#[derive(Clone, Debug)]
pub struct EvidenceGrid {
    /// The cells.
    pub grid: Rolling<i8>,
    decayed_at: Option<f64>,
}

impl Default for EvidenceGrid {
    fn default() -> Self {
        EvidenceGrid::new()
    }
}

impl EvidenceGrid {
    /// A 12.8 m grid of 10 cm cells.
    pub fn new() -> EvidenceGrid {
        EvidenceGrid {
            grid: Rolling::new(0.1, 128),
            decayed_at: None,
        }
    }

    /// Moves every cell one step towards unknown per `DECAY_EVERY` since
    /// the last step.
    pub fn decay(&mut self, now: f64) {
        let since = *self.decayed_at.get_or_insert(now);
        let steps = ((now - since) / DECAY_EVERY).floor();
        if steps < 1.0 {
            return;
        }
        self.decayed_at = Some(since + steps * DECAY_EVERY);
        let k = steps.min(OCCUPIED_MAX as f64) as i8;
        self.grid.map_all(|v| {
            if v > 0 {
                (v - k).max(0)
            } else {
                (v + k).min(0)
            }
        });
    }

    /// Adds a scan taken at `pose`: along each ray the floor from its
    /// nearest visible point to just short of the range is free; the
    /// range's cell is an obstacle unless the ray is open.
    pub fn insert(&mut self, scan: &Scan, pose: &OdoPose) {
        self.grid.follow(pose.position);
        let cell = self.grid.cell;
        for ray in &scan.rays {
            let (s, c) = ray.bearing.sin_cos();
            let at = |d: f64| pose.to_world(d * c, d * s);
            let free_to = if ray.open {
                ray.range
            } else {
                ray.range - 1.5 * cell
            };
            let mut d = ray.near;
            let mut last = None;
            while d < free_to {
                let k = self.grid.cell_of(at(d));
                if last != Some(k) {
                    self.grid.update(k, |v| (v - 1).max(FREE_MIN));
                    last = Some(k);
                }
                d += cell / 2.0;
            }
            if !ray.open {
                let k = self.grid.cell_of(at(ray.range));
                self.grid
                    .update(k, |v| v.max(0).saturating_add(HIT).min(OCCUPIED_MAX));
            }
        }
    }

    /// Makes world point `p`'s cell an obstacle with the most evidence
    /// (a bump the camera did not see).
    pub fn mark_obstacle(&mut self, p: [f64; 2]) {
        let k = self.grid.cell_of(p);
        self.grid.update(k, |_| OCCUPIED_MAX);
    }

    /// Whether world point `p` holds an obstacle.
    pub fn occupied(&self, p: [f64; 2]) -> bool {
        self.grid.get(self.grid.cell_of(p)) >= OCCUPIED_AT
    }

    /// The obstacle cells' centres within `radius` metres of `p`.
    pub fn obstacles_near(&self, p: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
        let r2 = radius * radius;
        self.grid
            .cells()
            .filter(|&(_, v)| v >= OCCUPIED_AT)
            .map(|(c, _)| self.grid.centre(c))
            .filter(|q| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) <= r2)
            .collect()
    }

    /// Whether the floor along direction `heading_deg` from `p`, between
    /// `from` and `to` metres, has been observed (free or not) in at least
    /// half of its cells.
    pub fn observed(&self, p: [f64; 2], heading_deg: f64, from: f64, to: f64) -> bool {
        let (s, c) = heading_deg.to_radians().sin_cos();
        let (mut seen, mut all) = (0, 0);
        let mut d = from;
        while d <= to {
            let k = self.grid.cell_of([p[0] + d * s, p[1] + d * c]);
            seen += (self.grid.get(k) != 0) as u32;
            all += 1;
            d += self.grid.cell;
        }
        all > 0 && 2 * seen >= all
    }
}

#[cfg(test)]
mod tests {
    use super::super::scan::Ray;
    use super::*;

    fn scan(range: f64, open: bool) -> Scan {
        let rays = (-10..=10)
            .map(|k| Ray {
                bearing: k as f64 * 0.05,
                range,
                near: 1.0,
                open,
                confidence: 1.0,
            })
            .collect();
        Scan { rays }
    }

    fn pose(x: f64, y: f64, heading_deg: f64) -> OdoPose {
        OdoPose {
            position: [x, y],
            heading_deg,
            altitude: 0.8,
            ..Default::default()
        }
    }

    #[test]
    fn a_scan_clears_its_floor_and_marks_its_obstacles_where_the_pose_puts_them() {
        let mut g = EvidenceGrid::new();
        // Heading east: an obstacle 3 m ahead lands at x = 3.
        g.insert(&scan(3.0, false), &pose(0.0, 0.0, 90.0));
        assert!(g.occupied([3.02, 0.0]));
        assert!(!g.occupied([2.0, 0.0]) && g.grid.get(g.grid.cell_of([2.0, 0.0])) < 0);
        // Nearer than the nearest floor seen stays unknown.
        assert_eq!(g.grid.get(g.grid.cell_of([0.5, 0.0])), 0);
        assert!(g.observed([0.0, 0.0], 90.0, 1.2, 2.8));
        assert!(!g.observed([0.0, 0.0], 270.0, 1.2, 2.8));
        let near = g.obstacles_near([0.0, 0.0], 3.5);
        assert!(
            !near.is_empty() && near.iter().all(|q| (q[0].hypot(q[1]) - 3.0).abs() < 0.1),
            "{near:?}"
        );
        // An open scan marks nothing.
        let mut open = EvidenceGrid::new();
        open.insert(&scan(4.0, true), &pose(0.0, 0.0, 0.0));
        assert!(open.obstacles_near([0.0, 0.0], 10.0).is_empty());
    }

    #[test]
    fn an_obstacle_is_remembered_after_a_turn_and_fades_when_unseen() {
        let mut g = EvidenceGrid::new();
        g.decay(0.0);
        for _ in 0..4 {
            g.insert(&scan(2.0, false), &pose(0.0, 0.0, 0.0));
        }
        // Turned away: the obstacle north is still there 5 s later ...
        g.decay(5.0);
        assert!(g.occupied([0.0, 2.02]));
        // ... and gone after the decay has run its course.
        g.decay(9.0);
        assert!(!g.occupied([0.0, 2.02]));
    }

    #[test]
    fn an_obstacle_is_kept_through_a_90_degree_turn() {
        let mut g = EvidenceGrid::new();
        g.decay(0.0);
        for k in 0..4 {
            g.insert(&scan(2.0, false), &pose(0.0, 0.0, 0.0));
            g.decay(k as f64 * 0.1);
        }
        // Turning right over 1.5 s, seeing open floor all the way round.
        for k in 0..=15 {
            let t = 0.4 + k as f64 * 0.1;
            g.insert(&scan(4.0, true), &pose(0.0, 0.0, 6.0 * k as f64));
            g.decay(t);
        }
        assert!(g.occupied([0.0, 2.02]), "the obstacle north is still there");
        assert!(!g.occupied([4.0, 0.0]) && g.grid.get(g.grid.cell_of([3.0, 0.0])) < 0);
    }

    #[test]
    fn the_grid_rolls_with_the_drone_and_keeps_what_stays_inside() {
        let mut g = EvidenceGrid::new();
        g.insert(&scan(2.0, false), &pose(0.0, 0.0, 0.0));
        assert!(g.occupied([0.0, 2.02]));
        g.insert(&scan(2.0, false), &pose(0.0, 4.0, 0.0));
        assert!(g.occupied([0.0, 2.02]) && g.occupied([0.0, 6.02]));
        g.insert(&scan(2.0, false), &pose(0.0, 30.0, 0.0));
        assert!(!g.occupied([0.0, 2.02]), "left the grid");
        assert!(g.occupied([0.0, 32.02]));
        assert_eq!(g.grid.cells().count(), 128 * 128);
    }
}
