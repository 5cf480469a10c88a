//! Whole simulations (the interpreter's native compile included), per model and
//! backend, through the same `bgc_runtime::simulate`
//! with the model's own `experiment` settings (solver, tolerance, output interval).

use bgc_bench::{Case, generated, hand, interpreter, options, stepper};
use bgc_runtime::{System, simulate};
use divan::Bencher;

fn main() {
    divan::main();
}

fn time_simulation<S: System>(bencher: Bencher, case: Case, make: impl Fn() -> S) {
    let opts = options(&case.system(), None);
    bencher.bench_local(|| {
        let mut sys = make();
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert!(trace.status.is_ok(), "{}: {:?}", case.name(), trace.status);
        trace
    });
}

fn interp(bencher: Bencher, case: Case) {
    let sys = case.system();
    time_simulation(bencher, case, || interpreter(&sys));
}

fn steps(bencher: Bencher, case: Case) {
    let sys = case.system();
    time_simulation(bencher, case, || stepper(&sys));
}

mod quarter_car {
    use super::*;
    const CASE: Case = Case::QuarterCar;

    #[divan::bench(sample_count = 20)]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn generated(b: Bencher) {
        time_simulation(b, CASE, generated::quarter_car::Model::new);
    }

    #[divan::bench(sample_count = 20)]
    fn hand_written(b: Bencher) {
        time_simulation(b, CASE, hand::QuarterCar::new);
    }
}

mod bicycle {
    use super::*;
    const CASE: Case = Case::Bicycle;

    #[divan::bench(sample_count = 20)]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn generated(b: Bencher) {
        time_simulation(b, CASE, generated::bicycle::Model::new);
    }

    #[divan::bench(sample_count = 20)]
    fn hand_written(b: Bencher) {
        time_simulation(b, CASE, hand::Bicycle::new);
    }
}

mod hydraulic_chambers {
    use super::*;
    const CASE: Case = Case::HydraulicChambers;

    #[divan::bench(sample_count = 20)]
    fn interpreted(b: Bencher) {
        interp(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn stepped(b: Bencher) {
        steps(b, CASE);
    }

    #[divan::bench(sample_count = 20)]
    fn generated(b: Bencher) {
        time_simulation(b, CASE, generated::hydraulic_chambers::Model::new);
    }

    #[divan::bench(sample_count = 20)]
    fn hand_written(b: Bencher) {
        time_simulation(b, CASE, hand::HydraulicChambers::new);
    }
}

mod chain {
    use super::*;

    const CELLS: [usize; 4] = [10, 100, 1_000, 10_000];

    #[divan::bench(args = CELLS, sample_count = 10)]
    fn interpreted(b: Bencher, n: usize) {
        interp(b, Case::Chain(n));
    }

    #[divan::bench(args = CELLS, sample_count = 10)]
    fn stepped(b: Bencher, n: usize) {
        steps(b, Case::Chain(n));
    }

    /// The 1000- and 10 000-cell chains are generated only with `BGC_BENCH_BIG_CHAINS=1`.
    #[divan::bench(args = CELLS, sample_count = 10)]
    fn generated(b: Bencher, n: usize) {
        let case = Case::Chain(n);
        match n {
            10 => time_simulation(b, case, generated::chain_10::Model::new),
            100 => time_simulation(b, case, generated::chain_100::Model::new),
            #[cfg(big_chains)]
            1_000 => time_simulation(b, case, generated::chain_1000::Model::new),
            #[cfg(big_chains)]
            10_000 => time_simulation(b, case, generated::chain_10000::Model::new),
            _ => {}
        }
    }

    #[divan::bench(args = CELLS, sample_count = 10)]
    fn hand_written(b: Bencher, n: usize) {
        time_simulation(b, Case::Chain(n), || hand::Chain::new(n));
    }
}
