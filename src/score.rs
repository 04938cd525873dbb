//! Pixel scores of a mask against a label (255 floor, 0 obstacle, other
//! values ignored): the confusion counts and the figures derived from them.

/// Confusion counts over the labelled pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Score {
    /// Floor called floor.
    pub floor_hit: u64,
    /// Floor called obstacle.
    pub floor_miss: u64,
    /// Obstacle called obstacle.
    pub obstacle_hit: u64,
    /// Obstacle called floor.
    pub obstacle_miss: u64,
}

/// a / b, or 0 when b is 0 (an empty class).
pub fn ratio(a: u64, b: u64) -> f64 {
    if b == 0 {
        0.0
    } else {
        a as f64 / b as f64
    }
}

impl Score {
    /// Counts a mask against a label of the same size.
    pub fn of(mask: &[u8], label: &[u8]) -> Score {
        assert_eq!(mask.len(), label.len(), "mask and label sizes");
        let mut s = Score::default();
        for (&m, &l) in mask.iter().zip(label) {
            match (l, m == 255) {
                (255, true) => s.floor_hit += 1,
                (255, false) => s.floor_miss += 1,
                (0, false) => s.obstacle_hit += 1,
                (0, true) => s.obstacle_miss += 1,
                _ => {}
            }
        }
        s
    }

    /// Adds another score's counts.
    pub fn add(&mut self, o: &Score) {
        self.floor_hit += o.floor_hit;
        self.floor_miss += o.floor_miss;
        self.obstacle_hit += o.obstacle_hit;
        self.obstacle_miss += o.obstacle_miss;
    }

    /// Labelled pixels.
    pub fn total(&self) -> u64 {
        self.floor_hit + self.floor_miss + self.obstacle_hit + self.obstacle_miss
    }

    /// Fraction of labelled pixels classified right.
    pub fn pixel_accuracy(&self) -> f64 {
        ratio(self.floor_hit + self.obstacle_hit, self.total())
    }

    /// Mean of the floor and obstacle true-positive rates.
    pub fn balanced_accuracy(&self) -> f64 {
        let floor = ratio(self.floor_hit, self.floor_hit + self.floor_miss);
        let obstacle = ratio(self.obstacle_hit, self.obstacle_hit + self.obstacle_miss);
        (floor + obstacle) / 2.0
    }

    /// Intersection over union of the floor.
    pub fn floor_iou(&self) -> f64 {
        ratio(
            self.floor_hit,
            self.floor_hit + self.floor_miss + self.obstacle_miss,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // Labels: 2 floor, 2 obstacle, 1 ignored. Mask right on 1 floor, 2 obstacles.
        let label = [255, 255, 0, 0, 128];
        let mask = [255, 0, 0, 0, 255];
        let s = Score::of(&mask, &label);
        assert_eq!(
            s,
            Score {
                floor_hit: 1,
                floor_miss: 1,
                obstacle_hit: 2,
                obstacle_miss: 0
            }
        );
        assert_eq!(s.pixel_accuracy(), 0.75);
        assert_eq!(s.balanced_accuracy(), 0.75);
        assert_eq!(s.floor_iou(), 0.5);
    }
}
