//! The arithmetic interpreter: semantics, protection, batch agreement.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use snakeswarm_gp::init::ramped_half_and_half;
use snakeswarm_gp::{Limits, Program};

#[test]
fn arithmetic_semantics_and_argument_order() {
    let set = common::robot_set();
    let eval = |s: &str, inputs: &[f64]| {
        Program::compile(&common::sexpr(&set, s), &set)
            .unwrap()
            .eval(inputs)
    };
    let x = [3.0, 5.0, 7.0, 11.0, 0.5];
    assert_eq!(eval("(sub lowestPH requests)", &x), -2.0);
    assert_eq!(eval("(div largestModuleSize requests)", &x), 7.0 / 5.0);
    assert_eq!(eval("(add (mul lowestPH requests) moduleImpact)", &x), 26.0);
    assert_eq!(eval("(sub float:0.25 int:3)", &x), -2.75);
    // The random terminal reads the slot after the variables.
    assert_eq!(eval("(mul random int:2)", &x), 1.0);
    assert_eq!(set.random_slot(), Some(4));
}

#[test]
fn protected_division_and_finite_outputs() {
    let set = common::robot_set();
    let eval = |s: &str, inputs: &[f64]| {
        Program::compile(&common::sexpr(&set, s), &set)
            .unwrap()
            .eval(inputs)
    };
    let zero = [0.0, 0.0, 1e300, -1e300, 0.0];
    assert_eq!(eval("(div requests lowestPH)", &zero), 1.0);
    assert_eq!(eval("(div int:5 (sub lowestPH float:0.0))", &zero), 1.0);
    assert_eq!(eval("(div int:5 float:0.00000000000001)", &zero), 1.0);
    // Overflow to infinity is clamped, and inf - inf (NaN) becomes 0.
    assert_eq!(
        eval("(mul largestModuleSize largestModuleSize)", &zero),
        f64::MAX
    );
    assert_eq!(
        eval("(mul largestModuleSize moduleImpact)", &zero),
        -f64::MAX
    );
    assert_eq!(
        eval(
            "(sub (mul largestModuleSize largestModuleSize) (mul largestModuleSize largestModuleSize))",
            &zero
        ),
        0.0
    );
}

#[test]
fn batch_agrees_with_single_row_and_outputs_are_finite() {
    let set = common::robot_set();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let pop = ramped_half_and_half(&set, &mut rng, 300, 1, 2, 8, &Limits::default());
    let rows = 77; // not a multiple of the block size
    let cols: Vec<Vec<f64>> = (0..5)
        .map(|_| {
            (0..rows)
                .map(|_| rng.random_range(-1e3..1e3) * if rng.random_bool(0.1) { 0.0 } else { 1.0 })
                .collect()
        })
        .collect();
    let col_refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
    for g in &pop {
        let p = Program::compile(&g.trees[0], &set).unwrap();
        let mut out = vec![0.0; rows];
        p.eval_batch(&col_refs, &mut out);
        for (r, o) in out.iter().enumerate() {
            let row: Vec<f64> = cols.iter().map(|c| c[r]).collect();
            let single = p.eval(&row);
            assert_eq!(single.to_bits(), o.to_bits());
            assert!(o.is_finite());
        }
    }
}

#[test]
fn non_arithmetic_sets_are_refused() {
    let set = common::mixed_set();
    let t = common::sexpr(&set, "(neg a)");
    assert!(Program::compile(&t, &set).is_err());
}
