use sampled_data::margins::BrokenLoop;
use sampled_data::multirate::{FeedbackGroup, MultirateLaw};
use sampled_data::{Continuous, DMatrix};
fn main() {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    let p = Continuous::with_state_output(a, b).unwrap();
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    let law = MultirateLaw::new(
        0.0125,
        vec![
            FeedbackGroup {
                multiple: 1,
                gain: h1,
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: 4,
                gain: h2,
                mixing: DMatrix::identity(2, 2),
            },
        ],
        0,
    )
    .unwrap()
    .with_input_hold(vec![1, 4])
    .unwrap();
    let mk = |base: f64| {
        MultirateLaw::new(base, law.groups().to_vec(), 0)
            .unwrap()
            .with_input_hold(vec![1, 4])
            .unwrap()
    };
    for k in 1..=40 {
        let b = k as f64 * 0.001;
        let ok0 = BrokenLoop::multirate(&p, &mk(b), 0).is_ok();
        let ok1 = BrokenLoop::multirate(&p, &mk(b), 1).is_ok();
        if !(ok0 && ok1) {
            println!("unstable at base {b}");
        }
    }
    let t0 = std::time::Instant::now();
    for k in 1..=100 {
        let b = 0.0002 * k as f64 + 0.0025;
        for j in 0..2 {
            let _ = BrokenLoop::multirate(&p, &mk(b), j)
                .unwrap()
                .margins()
                .unwrap();
        }
    }
    println!("100 periods, 2 breaks: {:?}", t0.elapsed());
    let lt = BrokenLoop::multirate(&p, &law, 1).unwrap();
    let t0 = std::time::Instant::now();
    let _ = lt.delay_margin();
    println!("thrust delay {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let _ = lt.margins();
    println!("thrust all {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    for k in 0..256 {
        let _ = lt.loci(k as f64 * 0.01);
    }
    println!("thrust 256 loci {:?}", t0.elapsed());
    let l = BrokenLoop::multirate(&p, &law, 0).unwrap();
    let t0 = std::time::Instant::now();
    let m = l.margins().unwrap();
    println!("{:?} in {:?}", m, t0.elapsed());
    let tau = m.delay.unwrap();
    for f in [0.9, 0.95, 0.98, 1.02] {
        let z = l.delayed(f * tau).unwrap();
        let r = sampled_data::c2d::eigenvalues(&z, "x")
            .unwrap()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        println!("{f}: rho {r} per 50 ms, e-fold time {} s", -0.05 / r.ln());
    }
    let l1 = BrokenLoop::new(
        &p,
        0.0125,
        &(law.groups()[0].gain.clone() + &law.groups()[1].gain),
        0,
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let m = l1.margins().unwrap();
    println!("unirate {:?} in {:?}", m, t0.elapsed());
    let t0 = std::time::Instant::now();
    for k in 0..2000 {
        let _ = l.loci(k as f64 * 0.001);
    }
    println!("2000 loci {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    for k in 0..2000 {
        let _ = l.at(sampled_data::Complex::from_polar(1.0, k as f64 * 0.001));
    }
    println!("2000 at {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let _ = l.delay_margin();
    println!("mr delay {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let mut mm = DMatrix::zeros(1, 1);
    for k in 0..100 {
        mm = l1.delayed(0.0125 * 6.7 * (k as f64 / 100.0)).unwrap();
    }
    println!("100 delayed {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    for _ in 0..100 {
        let _ = sampled_data::c2d::eigenvalues(&mm, "x");
    }
    println!("100 eig of {} {:?}", mm.nrows(), t0.elapsed());
    let t0 = std::time::Instant::now();
    let _ = l1.delay_margin();
    println!("delay only {:?}", t0.elapsed());
}
#[allow(dead_code)]
fn more() {}
#[allow(dead_code)]
fn unused() {}
