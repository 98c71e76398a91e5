//! `cel3d bench --quick`: the command runs every case and reports complete figures. No timing
//! is asserted (timings go in docs/PERFORMANCE.md, measured with the full benchmark).

#[test]
fn quick_bench_reports_every_case() {
    let report = cel3d::bench::run(true, 1, |_| {}).unwrap();
    let names: Vec<&str> = report.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["gas", "solid", "concrete", "void", "rebar", "plain_slab"]);
    assert!(report.skipped.is_empty());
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
    // the particles' figures exist for the reinforced slab only, on the same grid as the plain
    let (rebar, plain) = (&report.cases[4], &report.cases[5]);
    assert!(rebar.particles > 0 && rebar.particle_updates_per_second > 0.0, "{rebar:?}");
    assert_eq!((plain.particles, plain.particle_updates_per_second), (0, 0.0));
    assert_eq!(rebar.cells, plain.cells);
    for c in &report.cases[..4] {
        assert_eq!(c.particles, 0, "{}", c.name);
    }
    // the CloverLeaf problem at the quick size
    assert_eq!(report.cases[0].cells, 16 * 16 * 16);
    // the concrete / gas ratio of the one round, from the two cases' rates
    assert_eq!(report.concrete_to_gas_each.len(), 1);
    let ratio = report.cases[2].cell_updates_per_second / report.cases[0].cell_updates_per_second;
    assert!((report.concrete_to_gas - ratio).abs() <= 1e-12 * ratio, "{} vs {ratio}", report.concrete_to_gas);
    // JSON round trip of the report
    let text = serde_json::to_string(&report).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 6);
}
