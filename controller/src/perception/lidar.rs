//! Planar LIDAR simulation (Section 1.7.1, Section 4.2): rays over [0, 180] degrees with
//! the heading at 90 degrees, resolution epsilon, range R_LIDAR, distance to the closest
//! obstacle boundary per ray (R_LIDAR where none), uniform seeded noise.

use super::geom::{ray_segment, P2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// LIDAR settings (SI units: metres and radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LidarConfig {
    /// Detection range R_LIDAR (m).
    pub range: f64,
    /// Angular resolution epsilon (rad).
    pub resolution: f64,
    /// Half-width of the uniform range noise (m); the thesis uses 0.1 m (Section 4.2).
    pub noise: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self { range: 100.0, resolution: 1f64.to_radians(), noise: 0.1, seed: 1 }
    }
}

impl LidarConfig {
    /// Number of rays covering [0, 180] degrees inclusive (181 at 1 degree).
    pub fn ray_count(&self) -> usize {
        if self.resolution.is_nan() || self.resolution <= 0.0 || !self.resolution.is_finite() {
            return 2;
        }
        ((PI / self.resolution).round() as usize).clamp(1, 100_000) + 1
    }
}

/// One scan: ranges per ray, in sensor order (ray 0 points to the right of the heading).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// LIDAR position (front centre of the vehicle), inertial.
    pub origin: P2,
    /// Vehicle heading psi (rad); ray k has inertial angle psi - pi/2 + k * pi/(n-1).
    pub heading: f64,
    pub range: f64,
    /// Measured distance per ray, in [0, range].
    pub ranges: Vec<f64>,
    /// Whether the ray returned an obstacle (false: nothing within range).
    pub hit: Vec<bool>,
    /// Noise half-width the scan was taken with (m).
    pub noise: f64,
}

impl Scan {
    /// Build a scan from raw ranges as a real sensor would report them: a value at (or
    /// above) the range is "no return". Non-finite values are treated as no return.
    pub fn from_ranges(origin: P2, heading: f64, range: f64, ranges: Vec<f64>, noise: f64) -> Self {
        let ranges: Vec<f64> =
            ranges.into_iter().map(|r| if r.is_finite() { r.clamp(0.0, range) } else { range }).collect();
        let hit = ranges.iter().map(|&r| r < range - 1e-9).collect();
        Self { origin, heading, range, ranges, hit, noise }
    }

    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Inertial angle of ray k.
    pub fn angle(&self, k: usize) -> f64 {
        let n = self.ranges.len().max(2);
        self.heading - FRAC_PI_2 + PI * k as f64 / (n - 1) as f64
    }

    /// Angular spacing of the rays (rad).
    pub fn resolution(&self) -> f64 {
        PI / (self.ranges.len().max(2) - 1) as f64
    }

    /// End point of ray k at its measured range.
    pub fn point(&self, k: usize) -> P2 {
        self.origin.plus(P2::polar(self.angle(k)).scale(self.ranges[k]))
    }
}

/// A field of static polygonal obstacles with an angular index for fast ray casting.
#[derive(Debug, Clone)]
pub struct ObstacleField {
    /// Obstacles as closed polygons (any orientation, convex or not).
    pub polygons: Vec<Vec<P2>>,
    edges: Vec<(P2, P2)>,
}

impl ObstacleField {
    pub fn new(polygons: Vec<Vec<P2>>) -> Self {
        let mut edges = Vec::new();
        for poly in &polygons {
            let n = poly.len();
            for i in 0..n {
                if n >= 2 {
                    edges.push((poly[i], poly[(i + 1) % n]));
                }
            }
        }
        Self { polygons, edges }
    }

    /// Simulate one scan from `origin` with heading `heading` (rad).
    ///
    /// Spatial index: every edge within range is binned into the contiguous interval of
    /// rays its angular extent covers, so each ray only tests the edges it can meet.
    pub fn scan(&self, origin: P2, heading: f64, cfg: &LidarConfig) -> Scan {
        let n = cfg.ray_count();
        let range = if cfg.range.is_finite() && cfg.range > 0.0 { cfg.range } else { 1.0 };
        let step = PI / (n - 1) as f64;
        let base = heading - FRAC_PI_2;
        let mut bins: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (e, &(a, b)) in self.edges.iter().enumerate() {
            if super::geom::point_segment_distance(origin, a, b) > range {
                continue;
            }
            // Angular interval of the edge relative to the heading, taken the short way
            // round (an edge not through the sensor subtends less than pi).
            let rel = |p: P2| super::geom::wrap_pi(p.minus(origin).y.atan2(p.minus(origin).x) - heading);
            let (ta, tb) = (rel(a), rel(b));
            let (mut lo, mut hi) = if ta <= tb { (ta, tb) } else { (tb, ta) };
            if hi - lo > PI {
                (lo, hi) = (hi, lo + 2.0 * PI);
            }
            let through_origin = super::geom::point_segment_distance(origin, a, b) < 1e-12;
            let fov = |lo: f64, hi: f64| -> Option<(usize, usize)> {
                let l = lo.max(-FRAC_PI_2);
                let h = hi.min(FRAC_PI_2);
                if l > h + step {
                    return None;
                }
                let k0 = (((l + FRAC_PI_2) / step).floor() - 1.0).max(0.0) as usize;
                let k1 = (((h + FRAC_PI_2) / step).ceil() + 1.0).clamp(0.0, (n - 1) as f64) as usize;
                (k0 <= k1).then_some((k0, k1))
            };
            let spans = if through_origin {
                [Some((0, n - 1)), None]
            } else {
                [fov(lo, hi), fov(lo - 2.0 * PI, hi - 2.0 * PI)]
            };
            for (k0, k1) in spans.into_iter().flatten() {
                for bin in bins.iter_mut().take(k1 + 1).skip(k0) {
                    bin.push(e as u32);
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let noise = if cfg.noise.is_finite() { cfg.noise.abs() } else { 0.0 };
        let mut ranges = Vec::with_capacity(n);
        let mut hit = Vec::with_capacity(n);
        for (k, bin) in bins.iter().enumerate() {
            let dir = P2::polar(base + step * k as f64);
            let mut best = f64::INFINITY;
            for &e in bin {
                let (a, b) = self.edges[e as usize];
                if let Some(t) = ray_segment(origin, dir, a, b) {
                    best = best.min(t);
                }
            }
            // Draw for every ray so the noise sequence does not depend on the field.
            let u: f64 = if noise > 0.0 { rng.random_range(-noise..=noise) } else { 0.0 };
            if best < range {
                ranges.push((best + u).clamp(0.0, range));
                hit.push(true);
            } else {
                ranges.push(range);
                hit.push(false);
            }
        }
        Scan { origin, heading, range, ranges, hit, noise }
    }

    /// Is `p` inside any obstacle?
    pub fn contains(&self, p: P2) -> bool {
        self.polygons.iter().any(|poly| super::geom::point_in_polygon(p, poly))
    }
}
