fn main() {
    let l =
        seigyo::expr::parse("feedback(0.8*(s+1)*exp(-0.1*s)/(s*(0.5*s+1)*(0.2*s+1)*(0.1*s+1)))")
            .unwrap();
    let q = l.den();
    let n = 200;
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(seigyo::stability::characteristic_roots(q, 10).unwrap());
    }
    println!("roots10 {:?}", t.elapsed() / n);
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(seigyo::freq::rhp_zeros_quasi(q).unwrap());
    }
    println!("rhp count {:?}", t.elapsed() / n);
    let r = seigyo::stability::characteristic_roots(q, 10).unwrap();
    println!(
        "order {} notes {:?} last {:?}",
        r.pade_order,
        r.notes,
        r.roots.last()
    );
    let sh = seigyo::stability::shift_quasi(q, r.roots.last().unwrap().re - 1.0);
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(seigyo::freq::rhp_zeros_quasi(&sh).unwrap());
    }
    println!("shifted rhp count {:?}", t.elapsed() / n);
    let p = seigyo::Poly::new(vec![1.0; 47]);
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(p.roots().unwrap());
    }
    println!("roots deg 46 {:?}", t.elapsed() / n);
}
