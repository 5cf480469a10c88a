//! One right-hand-side evaluation, per model and backend: the interpreter (native
//! code, and stepped), the
//! generated Rust and the hand-written Rust, at the same reproducible state.

use bgc_bench::{Case, generated, hand, interpreter, stepper};
use bgc_runtime::System;
use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

/// Time `sys.rhs` at `case`'s sample state (modes set there first).
fn time_rhs(bencher: Bencher, case: Case, mut sys: impl System) {
    let (t, x) = case.sample(1);
    sys.init_modes(t, &x);
    let mut dx = vec![0.0; sys.n_states()];
    bencher.bench_local(|| {
        sys.rhs(black_box(t), black_box(&x), &mut dx);
        black_box(&mut dx);
    });
}

fn interp(bencher: Bencher, case: Case) {
    time_rhs(bencher, case, interpreter(&case.system()));
}

fn steps(bencher: Bencher, case: Case) {
    time_rhs(bencher, case, stepper(&case.system()));
}

mod quarter_car {
    use super::*;
    const CASE: Case = Case::QuarterCar;

    #[divan::bench]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench]
    fn generated(b: Bencher) {
        time_rhs(b, CASE, generated::quarter_car::Model::new());
    }

    #[divan::bench]
    fn hand_written(b: Bencher) {
        time_rhs(b, CASE, hand::QuarterCar::new());
    }
}

mod bicycle {
    use super::*;
    const CASE: Case = Case::Bicycle;

    #[divan::bench]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench]
    fn generated(b: Bencher) {
        time_rhs(b, CASE, generated::bicycle::Model::new());
    }

    #[divan::bench]
    fn hand_written(b: Bencher) {
        time_rhs(b, CASE, hand::Bicycle::new());
    }
}

mod hydraulic_chambers {
    use super::*;
    const CASE: Case = Case::HydraulicChambers;

    #[divan::bench]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench]
    fn generated(b: Bencher) {
        time_rhs(b, CASE, generated::hydraulic_chambers::Model::new());
    }

    #[divan::bench]
    fn hand_written(b: Bencher) {
        time_rhs(b, CASE, hand::HydraulicChambers::new());
    }
}

mod chain {
    use super::*;

    const CELLS: [usize; 4] = [10, 100, 1_000, 10_000];

    #[divan::bench(args = CELLS)]
    fn interpreted(b: Bencher, n: usize) {
        interp(b, Case::Chain(n));
    }

    #[divan::bench(args = CELLS)]
    fn stepped(b: Bencher, n: usize) {
        steps(b, Case::Chain(n));
    }

    /// The 1000- and 10 000-cell chains are generated only with `BGC_BENCH_BIG_CHAINS=1`.
    #[divan::bench(args = CELLS)]
    fn generated(b: Bencher, n: usize) {
        let case = Case::Chain(n);
        match n {
            10 => time_rhs(b, case, generated::chain_10::Model::new()),
            100 => time_rhs(b, case, generated::chain_100::Model::new()),
            #[cfg(big_chains)]
            1_000 => time_rhs(b, case, generated::chain_1000::Model::new()),
            #[cfg(big_chains)]
            10_000 => time_rhs(b, case, generated::chain_10000::Model::new()),
            _ => {}
        }
    }

    #[divan::bench(args = CELLS)]
    fn hand_written(b: Bencher, n: usize) {
        time_rhs(b, Case::Chain(n), hand::Chain::new(n));
    }
}
