use super::*;

fn port(name: &str, ty: ValueType) -> Port {
    Port::scalar(0, 0, ty, name)
}

#[test]
fn the_memory_sink_preallocates_and_keeps_typed_columns() {
    let columns = [
        port("a.x", ValueType::Float64),
        port("a.n", ValueType::Int32),
        port("a.b", ValueType::Boolean),
        port("a.s", ValueType::String),
    ];
    let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
    sink.check(&columns, 3).unwrap();
    sink.begin(&columns, 3).unwrap();
    assert!(sink.time.capacity() >= 3);
    for k in 0..3 {
        sink.row(
            k as f64,
            &[
                Value::Float64(0.5 * k as f64),
                Value::Int32(k),
                Value::Boolean(k == 1),
                Value::String(format!("s{k}")),
            ],
        )
        .unwrap();
    }
    let r = sink.into_recording(RunStatus::Completed, Vec::new());
    assert_eq!(r.time, vec![0.0, 1.0, 2.0]);
    assert_eq!(r.values("a.x"), Some(&[0.0, 0.5, 1.0][..]));
    assert_eq!(r.values("a.n"), Some(&[0.0, 1.0, 2.0][..]));
    assert_eq!(r.values("a.b"), Some(&[0.0, 1.0, 0.0][..]));
    assert_eq!(r.text("a.s").unwrap()[2], "s2");
    assert_eq!(r.end_text(), "");
}

#[test]
fn limits_are_named_with_their_option() {
    let columns = [port("a.x", ValueType::Float64)];
    let memory = MemorySink::new(1000);
    let e = memory.check(&columns, 1000).unwrap_err().to_string();
    assert!(
        e.contains("16000 bytes of in-memory results") && e.contains("Limits::max_memory_bytes"),
        "{e}"
    );
    memory.check(&columns, 62).unwrap();
    let csv = CsvSink::new(Path::new("/nonexistent/x.csv"), 1 << 20);
    let e = csv.check(&columns, 1 << 20).unwrap_err().to_string();
    assert!(
        e.contains("bytes of CSV output") && e.contains("--max-output-bytes"),
        "{e}"
    );
    // A refused run never creates its file.
    assert!(!Path::new("/nonexistent/x.csv").exists());
    // The estimate bounds what is written: the longest value texts, row after row.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.csv");
    let mut sink = CsvSink::new(&path, u64::MAX);
    let worst = [
        port("a.x", ValueType::Float64),
        port("a.n", ValueType::Int32),
    ];
    sink.begin(&worst, 100).unwrap();
    for _ in 0..100 {
        sink.row(
            -2.2250738585072014e-308,
            &[
                Value::Float64(-2.2250738585072014e-308),
                Value::Int32(i32::MIN),
            ],
        )
        .unwrap();
    }
    sink.finish().unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size <= sink.estimate(&worst, 100), "{size}");
    assert_eq!(sink.rows(), 100);
}

#[test]
fn a_saturated_count_is_said_as_more_than() {
    let e = LimitExceeded {
        quantity: "steps".into(),
        needed: u64::MAX,
        limit: 1000,
        option: "--max-steps",
        field: "Limits::max_steps",
    };
    let text = e.to_string();
    assert!(
        text.starts_with("the run needs more than 10^19 steps, more than the limit of 1000"),
        "{text}"
    );
    assert!(!text.contains("18446744073709551615"), "{text}");
}

#[test]
fn a_failed_allocation_is_an_error() {
    let columns = [port("a.x", ValueType::Float64)];
    let mut sink = MemorySink::new(u64::MAX);
    let e = sink.begin(&columns, u64::MAX / 4).unwrap_err();
    assert!(matches!(e, SinkError::Memory { .. }), "{e}");
}

#[test]
fn binaries_are_not_recorded_and_other_numbers_are() {
    let csv = CsvSink::new(Path::new("x.csv"), u64::MAX);
    assert!(csv.check(&[port("a.b", ValueType::Binary)], 1).is_err());
    let columns = [
        port("a.f", ValueType::Float32),
        port("a.u", ValueType::UInt64),
        port("a.i", ValueType::Int8),
    ];
    let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
    sink.check(&columns, 1).unwrap();
    sink.begin(&columns, 1).unwrap();
    sink.row(
        0.0,
        &[Value::Float32(0.5), Value::UInt64(7), Value::Int8(-3)],
    )
    .unwrap();
    let r = sink.into_recording(RunStatus::Completed, Vec::new());
    assert_eq!(r.values("a.f"), Some(&[0.5][..]));
    assert_eq!(r.values("a.u"), Some(&[7.0][..]));
    assert_eq!(r.values("a.i"), Some(&[-3.0][..]));
    // 64-bit integers are also kept exactly.
    let wide = [
        port("a.w", ValueType::UInt64),
        port("a.v", ValueType::Int64),
    ];
    let mut sink = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
    sink.begin(&wide, 1).unwrap();
    sink.row(0.0, &[Value::UInt64(u64::MAX), Value::Int64(i64::MIN + 1)])
        .unwrap();
    let r = sink.into_recording(RunStatus::Completed, Vec::new());
    assert!(matches!(&r.columns[0].data, ColumnData::UInt64 { exact, .. } if exact == &[u64::MAX]));
    assert!(
        matches!(&r.columns[1].data, ColumnData::Int64 { exact, .. } if exact == &[i64::MIN + 1])
    );
    assert_eq!(MemorySink::estimate(&wide, 1), 5 * MEMORY_BYTES_PER_VALUE);
}

#[test]
fn an_array_is_recorded_as_a_column_per_element_named_row_major() {
    let mut v = port("a.y", ValueType::Int8);
    v.dimensions = vec![3];
    let mut m = port("a.A", ValueType::Float32);
    m.dimensions = vec![2, 2];
    let columns = [port("a.x", ValueType::Float64), v, m];
    assert_eq!(
        columns[2].column_names(),
        ["a.A[1,1]", "a.A[1,2]", "a.A[2,1]", "a.A[2,2]"]
    );
    let row = [
        Value::Float64(0.5),
        Value::Array(Array::Int8(vec![-1, 0, 127])),
        Value::Array(Array::Float32(vec![0.1, 2.0, -3.5, 1e-3])),
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.csv");
    let mut sink = CsvSink::new(&path, u64::MAX);
    sink.check(&columns, 1).unwrap();
    sink.begin(&columns, 1).unwrap();
    sink.row(1.0, &row).unwrap();
    sink.finish().unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "\"time\",\"a.x\",\"a.y[1]\",\"a.y[2]\",\"a.y[3]\",\"a.A[1,1]\",\"a.A[1,2]\",\
         \"a.A[2,1]\",\"a.A[2,2]\"\n1.0,0.5,-1,0,127,0.1,2.0,-3.5,0.001\n"
    );
    assert!(std::fs::metadata(&path).unwrap().len() <= sink.estimate(&columns, 1));
    let mut memory = MemorySink::new(DEFAULT_MAX_MEMORY_BYTES);
    memory.check(&columns, 1).unwrap();
    memory.begin(&columns, 1).unwrap();
    memory.row(1.0, &row).unwrap();
    // A row of the wrong shape is refused, not spread over the columns.
    assert!(memory.row(2.0, &row[..2]).is_err());
    let r = memory.into_recording(RunStatus::Completed, Vec::new());
    assert_eq!(r.columns.len(), 8);
    assert_eq!(r.values("a.y[3]"), Some(&[127.0][..]));
    assert_eq!(r.values("a.A[2,1]"), Some(&[-3.5][..]));
    assert_eq!(r.columns[5].ty, ValueType::Float32);
}
