//! The Wi-Fi link and the drone's sensors as the station meets them, for
//! the lock-step simulation: video frames arrive late by a latency that
//! wanders between 50 and 300 ms, in order (the video is a TCP stream),
//! and some are lost in bursts (the drone drops frames when the link
//! cannot carry them, so a lost frame is never encoded); navdata carries
//! the noise and bias of the drone's optical-flow velocities, the
//! ultrasound altimeter's noise and the gyro's heading drift, and a few
//! datagrams are lost. Every draw comes from the flight's seed, so a
//! flight stays a function of its spec. docs/SPEC.md, "The link model",
//! gives the processes and their constants.

use crate::scene::room::Rng;

/// The video link's constants.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoLink {
    /// Shortest latency from capture to arrival, seconds.
    pub latency_min: f64,
    /// Longest latency, seconds.
    pub latency_max: f64,
    /// Mean latency above the shortest, seconds.
    pub latency_excess_mean: f64,
    /// How much of the last frame's excess latency the next keeps (0..1).
    pub latency_memory: f64,
    /// Chance per frame of a latency spike (a retransmission storm).
    pub spike_chance: f64,
    /// Smallest and largest jump of a spike, seconds.
    pub spike: (f64, f64),
    /// Chance per frame that a burst of losses starts.
    pub burst_start: f64,
    /// Chance per frame that a burst ends.
    pub burst_end: f64,
}

impl Default for VideoLink {
    fn default() -> Self {
        VideoLink {
            latency_min: 0.05,
            latency_max: 0.3,
            latency_excess_mean: 0.05,
            latency_memory: 0.9,
            spike_chance: 0.02,
            spike: (0.05, 0.25),
            burst_start: 0.02,
            burst_end: 0.35,
        }
    }
}

/// The navdata sensors' constants.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorNoise {
    /// Velocity noise, m/s, standard deviation at rest.
    pub velocity_noise: f64,
    /// Velocity noise per m/s of speed (optical flow gets worse with speed).
    pub velocity_noise_per_speed: f64,
    /// Random walk of each velocity's bias, m/s per √s.
    pub velocity_bias_walk: f64,
    /// Largest velocity bias, m/s.
    pub velocity_bias_max: f64,
    /// Altitude noise, metres, standard deviation.
    pub altitude_noise: f64,
    /// Largest heading drift rate, degrees per second (each flight draws one in ±this).
    pub heading_drift_max: f64,
    /// Chance that a navdata datagram is lost.
    pub navdata_loss: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        SensorNoise {
            velocity_noise: 0.03,
            velocity_noise_per_speed: 0.05,
            velocity_bias_walk: 0.01,
            velocity_bias_max: 0.08,
            altitude_noise: 0.01,
            heading_drift_max: 0.02,
            navdata_loss: 0.01,
        }
    }
}

/// A standard normal draw (Box-Muller on two uniforms).
fn normal(rng: &mut Rng) -> f64 {
    let u1 = rng.range(f64::MIN_POSITIVE, 1.0);
    let u2 = rng.range(0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// What the link does with one captured frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Delivery {
    /// It arrives at this emulator time, seconds.
    At(f64),
    /// It is lost (never encoded).
    Lost,
}

/// The video link's state.
pub struct VideoLinkState {
    params: VideoLink,
    rng: Rng,
    excess: f64,
    in_burst: bool,
    last_arrival: f64,
    lost: u64,
}

impl VideoLinkState {
    /// A link with `params`, its draws from `seed`.
    pub fn new(params: VideoLink, seed: u64) -> VideoLinkState {
        VideoLinkState {
            excess: params.latency_excess_mean,
            params,
            rng: Rng::new(seed ^ 0x0057_1F1A_11CE),
            in_burst: false,
            last_arrival: f64::NEG_INFINITY,
            lost: 0,
        }
    }

    /// Frames lost so far.
    pub fn lost(&self) -> u64 {
        self.lost
    }

    /// The fate of a frame captured at `capture` seconds.
    pub fn frame(&mut self, capture: f64) -> Delivery {
        let p = &self.params;
        // Gilbert's two-state burst model: frames are lost while in a burst.
        self.in_burst = if self.in_burst {
            self.rng.range(0.0, 1.0) >= p.burst_end
        } else {
            self.rng.range(0.0, 1.0) < p.burst_start
        };
        // The excess latency: a first-order autoregression around its mean
        // (exponential innovations, so it stays positive), plus spikes that
        // jump it up and decay with the same memory.
        let m = p.latency_memory;
        let innovation = -self.rng.range(f64::MIN_POSITIVE, 1.0).ln() * p.latency_excess_mean;
        let spike = if self.rng.range(0.0, 1.0) < p.spike_chance {
            self.rng.range(p.spike.0, p.spike.1)
        } else {
            0.0
        };
        self.excess = m * self.excess + (1.0 - m) * innovation + spike;
        if self.in_burst {
            self.lost += 1;
            return Delivery::Lost;
        }
        let latency = (p.latency_min + self.excess).min(p.latency_max);
        // In order: a frame never overtakes the one before it.
        let arrival = (capture + latency).max(self.last_arrival);
        self.last_arrival = arrival;
        Delivery::At(arrival)
    }
}

/// The navdata sensors' state: biases and drift.
pub struct SensorState {
    params: SensorNoise,
    rng: Rng,
    bias: [f64; 2],
    drift_rate: f64,
    drift: f64,
    last: Option<f64>,
}

/// One navdata reading as the sensors give it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Body-frame velocity, forward and right, m/s.
    pub velocity: [f64; 2],
    /// Altitude, metres.
    pub altitude: f64,
    /// Heading, degrees, drifted.
    pub heading_deg: f64,
}

impl SensorState {
    /// Sensors with `params`, their draws from `seed`.
    pub fn new(params: SensorNoise, seed: u64) -> SensorState {
        let mut rng = Rng::new(seed ^ 0x5E45_0A5E);
        let drift_rate = rng.range(-params.heading_drift_max, params.heading_drift_max);
        SensorState {
            params,
            rng,
            bias: [0.0; 2],
            drift_rate,
            drift: 0.0,
            last: None,
        }
    }

    /// Whether the datagram due at this reading is lost.
    pub fn lost(&mut self) -> bool {
        self.rng.range(0.0, 1.0) < self.params.navdata_loss
    }

    /// The reading at `time` of a drone whose true body velocity,
    /// altitude and heading are given.
    pub fn read(&mut self, time: f64, velocity: [f64; 2], altitude: f64, heading: f64) -> Reading {
        let p = self.params.clone();
        let dt = self.last.map_or(0.0, |t| (time - t).max(0.0));
        self.last = Some(time);
        self.drift += self.drift_rate * dt;
        let speed = velocity[0].hypot(velocity[1]);
        let sigma = p.velocity_noise + p.velocity_noise_per_speed * speed;
        let mut v = [0.0; 2];
        for (i, out) in v.iter_mut().enumerate() {
            let walk = p.velocity_bias_walk * dt.sqrt() * normal(&mut self.rng);
            self.bias[i] = (self.bias[i] + walk).clamp(-p.velocity_bias_max, p.velocity_bias_max);
            *out = velocity[i] + self.bias[i] + sigma * normal(&mut self.rng);
        }
        let altitude = (altitude + p.altitude_noise * normal(&mut self.rng)).max(0.0);
        Reading {
            velocity: v,
            altitude,
            heading_deg: (heading + self.drift).rem_euclid(360.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latencies_stay_in_range_arrive_in_order_and_losses_come_in_bursts() {
        let mut link = VideoLinkState::new(VideoLink::default(), 7);
        let (mut last, mut lat, mut bursts, mut lost, mut run) = (0.0, Vec::new(), 0, 0, 0);
        let n = 20_000;
        for k in 0..n {
            let capture = k as f64 * 0.06;
            match link.frame(capture) {
                Delivery::At(t) => {
                    assert!(t >= last, "in order");
                    let l = t - capture;
                    assert!(
                        (0.05 - 1e-12..=0.3 + 1e-12).contains(&l) || t == last,
                        "{l}"
                    );
                    lat.push(l);
                    last = t;
                    run = 0;
                }
                Delivery::Lost => {
                    lost += 1;
                    if run == 0 {
                        bursts += 1;
                    }
                    run += 1;
                }
            }
        }
        assert_eq!(link.lost(), lost);
        lat.sort_by(f64::total_cmp);
        let (p10, p50, p99) = (
            lat[lat.len() / 10],
            lat[lat.len() / 2],
            lat[lat.len() * 99 / 100],
        );
        assert!(
            p10 > 0.05 && p50 > 0.07 && p50 < 0.16 && p99 > 0.15,
            "{p10} {p50} {p99}"
        );
        assert!(
            lat[lat.len() - 1] > 0.25,
            "spikes reach the top of the range"
        );
        let share = lost as f64 / n as f64;
        assert!((0.03..0.09).contains(&share), "{share}");
        let mean_burst = lost as f64 / bursts as f64;
        assert!(mean_burst > 2.0, "{mean_burst}");
        // The same seed gives the same link.
        let mut a = VideoLinkState::new(VideoLink::default(), 3);
        let mut b = VideoLinkState::new(VideoLink::default(), 3);
        for k in 0..100 {
            assert_eq!(a.frame(k as f64), b.frame(k as f64));
        }
    }

    #[test]
    fn velocities_are_noisy_and_biased_headings_drift_and_altitude_stays_near() {
        let mut s = SensorState::new(SensorNoise::default(), 11);
        let (mut err, mut n) = (0.0, 0.0);
        let mut first = None;
        for k in 0..2000 {
            let t = k as f64 * 0.06;
            let r = s.read(t, [0.5, 0.0], 0.8, 10.0);
            assert!((r.altitude - 0.8).abs() < 0.06);
            assert!((r.velocity[0] - 0.5).abs() < 0.08 + 6.0 * 0.055);
            err += r.velocity[0] - 0.5;
            n += 1.0;
            first.get_or_insert(r.heading_deg);
            let drift = (r.heading_deg - 10.0).abs();
            assert!(drift <= 0.02 * t + 1e-9, "{drift} at {t}");
        }
        // The bias wanders but stays bounded.
        assert!((err / n).abs() <= 0.08 + 0.01);
        let mut quiet = SensorState::new(
            SensorNoise {
                navdata_loss: 0.5,
                ..SensorNoise::default()
            },
            1,
        );
        let lost = (0..1000).filter(|_| quiet.lost()).count();
        assert!((400..600).contains(&lost), "{lost}");
    }
}
