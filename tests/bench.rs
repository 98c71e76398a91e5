//! `cel3d bench --quick`: the command runs every case and reports complete figures. No timing
//! is asserted (timings go in docs/PERFORMANCE.md, measured with the full benchmark).

#[test]
fn quick_bench_reports_every_case() {
    let report = cel3d::bench::run(true, 1, |_| {}).unwrap();
    let names: Vec<&str> = report.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["gas", "solid", "concrete", "void"]);
    assert_eq!(report.skipped.len(), 1);
    assert_eq!(report.skipped[0].name, "rebar");
    assert!(report.triad_bytes_per_second > 0.0);
    for c in &report.cases {
        assert!(c.cells > 0 && c.steps > 0 && c.wall_seconds >= 0.0, "{c:?}");
        assert!(c.cell_updates_per_second > 0.0 && c.bytes_per_cell > 0, "{c:?}");
        let sum: f64 = c.kernel_share.values().sum();
        if c.name == "void" {
            // a void grid runs no kernel
            assert_eq!(sum, 0.0);
            assert_eq!(c.bytes_per_cell_update, 0);
        } else {
            // shares of the stepping time add up to one (round-off of the division)
            assert!((sum - 1.0).abs() < 1e-12, "{}: shares sum to {sum}", c.name);
            assert_eq!(c.bytes_per_cell_update, 2 * c.bytes_per_cell);
        }
    }
    // the CloverLeaf problem at the quick size
    assert_eq!(report.cases[0].cells, 16 * 16 * 16);
    // JSON round trip of the report
    let text = serde_json::to_string(&report).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 4);
}
