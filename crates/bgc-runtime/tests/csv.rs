//! The CSV writer: exact header, shortest round-trip numbers, `\n` line ends.

use bgc_runtime::{Trace, write_csv};

#[test]
fn csv_uses_shortest_round_trip_display() {
    let mut trace = Trace::new(2);
    trace.push(0.0, &[1.0, 1e-20]);
    trace.push(0.1, &[0.1 + 0.2, -2.5e300]);
    let mut out = Vec::new();
    write_csv(&mut out, &["x", "p.e"], &trace).unwrap();
    let text = String::from_utf8(out).unwrap();
    let mut expected =
        String::from("t,x,p.e\n0,1,0.00000000000000000001\n0.1,0.30000000000000004,-25");
    expected.push_str(&"0".repeat(299));
    expected.push('\n');
    assert_eq!(text, expected);
    // Every number parses back to the identical f64.
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows[0], vec![0.0, 1.0, 1e-20]);
    assert_eq!(rows[1], vec![0.1, 0.1 + 0.2, -2.5e300]);
}

#[test]
fn csv_of_an_empty_trace_is_the_header() {
    let trace = Trace::new(1);
    let mut out = Vec::new();
    write_csv(&mut out, &["y"], &trace).unwrap();
    assert_eq!(out, b"t,y\n");
}
