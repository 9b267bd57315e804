use fonav_grouper::Dbscan;
use glam::DVec2;
use std::time::Instant;
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.unit()).sum::<f64>() - 6.0
    }
}
fn main() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut db = Dbscan::new(0.5, 10);
    for k in [1usize, 5, 10, 15, 20] {
        let mut pts = Vec::new();
        for p in 0..15 {
            let start = DVec2::new((p % 5) as f64 * 2.0, (p / 5) as f64 * 2.0);
            let v = DVec2::new(0.3, 0.05 * (p as f64 - 7.0));
            for _ in 0..100 {
                pts.push(
                    start + k as f64 * v + 0.05 * k as f64 * DVec2::new(rng.normal(), rng.normal()),
                );
            }
        }
        db.run(&pts);
        let t = Instant::now();
        for _ in 0..200 {
            db.run(&pts);
        }
        println!(
            "k {k}: {:.1} µs, {} clusters",
            t.elapsed().as_secs_f64() / 200.0 * 1e6,
            db.clusters()
        );
    }
}
