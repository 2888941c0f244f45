//! Values of every FMI 3.0 type, and arrays, through the exchange and the rows.

use super::*;

/// A slave of every FMI 3.0 type that keeps what is set by value reference; a step copies
/// the value at every `vr < 100` to `vr + 100`. An array is one value reference with several
/// values.
struct Store {
    name: String,
    journal: Journal,
    values: HashMap<u32, Value>,
}

macro_rules! store_methods {
    ($($v:ident $t:ty, $get:ident $set:ident;)*) => {$(
        fn $set(&mut self, vrs: &[u32], values: &[$t]) -> SlaveResult {
            if vrs.len() == 1 && values.len() != 1 {
                let array = Value::Array(crate::system::Array::$v(values.to_vec()));
                self.note(vrs[0], &array);
                self.values.insert(vrs[0], array);
            } else {
                for (vr, x) in vrs.iter().zip(values) {
                    self.note(*vr, &Value::$v(*x));
                    self.values.insert(*vr, Value::$v(*x));
                }
            }
            Ok(())
        }
        fn $get(&mut self, vrs: &[u32], values: &mut [$t]) -> SlaveResult {
            if vrs.len() == 1 && values.len() != 1 {
                if let Some(Value::Array(crate::system::Array::$v(a))) = self.values.get(&vrs[0]) {
                    values.copy_from_slice(a);
                }
            } else {
                for (vr, out) in vrs.iter().zip(values.iter_mut()) {
                    if let Some(Value::$v(x)) = self.values.get(vr) {
                        *out = *x;
                    }
                }
            }
            Ok(())
        }
    )*};
}

impl Store {
    fn new(name: &str, journal: &Journal) -> Box<Store> {
        Box::new(Store {
            name: name.into(),
            journal: journal.clone(),
            values: HashMap::new(),
        })
    }

    fn note(&self, vr: u32, value: &Value) {
        self.journal
            .borrow_mut()
            .push(format!("{}:set {vr}={value}", self.name));
    }
}

impl Slave for Store {
    fn name(&self) -> &str {
        &self.name
    }
    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi2
    }
    fn enter_initialization_mode(&mut self, _: Option<f64>, _: f64, _: Option<f64>) -> SlaveResult {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> SlaveResult {
        Ok(())
    }
    crate::value::copy_types!(store_methods);
    fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> SlaveResult {
        for (vr, b) in vrs.iter().zip(values) {
            self.note(*vr, &Value::Binary(b.to_vec()));
            self.values.insert(*vr, Value::Binary(b.to_vec()));
        }
        Ok(())
    }
    fn get_binary(&mut self, vrs: &[u32], values: &mut [Vec<u8>]) -> SlaveResult {
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            if let Some(Value::Binary(b)) = self.values.get(vr) {
                out.clone_from(b);
            }
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
        let inputs: Vec<(u32, Value)> = self
            .values
            .iter()
            .filter(|(vr, _)| **vr < 100)
            .map(|(vr, v)| (*vr + 100, v.clone()))
            .collect();
        self.values.extend(inputs);
        Ok(StepEnd::complete(t + h))
    }
    fn terminate(&mut self) -> SlaveResult {
        Ok(())
    }
    fn free_instance(&mut self) {}
    fn abandon(&mut self) {}
    fn recent_log(&self) -> Vec<String> {
        Vec::new()
    }
}

#[test]
fn every_fmi3_type_and_arrays_go_through_the_exchange_and_the_rows() {
    let journal = Journal::default();
    let mut slaves: Vec<Box<dyn Slave>> =
        vec![Store::new("a", &journal), Store::new("b", &journal)];
    let mut s = setup(2, fixed(1.0, 2), Algorithm::GaussSeidel);
    let mut array = port(0, 4, ValueType::Float64, "a.v");
    array.dimensions = vec![3];
    let starts = [
        (port(0, 0, ValueType::Int8, "a.i8"), Value::Int8(-7)),
        (
            port(0, 1, ValueType::UInt64, "a.u64"),
            Value::UInt64(u64::MAX),
        ),
        (port(0, 2, ValueType::Float32, "a.f32"), Value::Float32(0.1)),
        (
            port(0, 3, ValueType::Binary, "a.bytes"),
            Value::Binary(vec![1, 2]),
        ),
        (
            array.clone(),
            Value::Array(crate::system::Array::Float64(vec![1.0, 2.0, 3.0])),
        ),
    ];
    for (p, value) in starts.iter().cloned() {
        s.start_values.push(StartValue {
            port: p.clone(),
            value,
            phase: Phase::Instantiated,
        });
        // a's copy at vr + 100 drives b's input of the same vr.
        let mut from = p.clone();
        from.vr += 100;
        let mut to = p.clone();
        to.instance = 1;
        s.connections.push(Connection::new(from, to));
    }
    for (ty, vr) in [
        (ValueType::Int8, 0),
        (ValueType::UInt64, 1),
        (ValueType::Float32, 2),
    ] {
        s.records.push(port(1, vr + 100, ty, &format!("b.out{vr}")));
    }
    s.records.push(port(0, 100, ValueType::Int8, "a.out0"));
    let mut rows = Rows::default();
    go(&mut slaves, &s, &mut rows).unwrap();
    let last = &rows.0.last().unwrap().1;
    assert_eq!(
        last,
        &vec![
            Value::Int8(-7),
            Value::UInt64(u64::MAX),
            Value::Float32(0.1),
            Value::Int8(-7)
        ]
    );
    let j = journal.borrow();
    assert!(j.contains(&"b:set 3=0x0102".to_string()), "{j:?}");
    assert!(j.contains(&"b:set 4=[1.0, 2.0, 3.0]".to_string()), "{j:?}");
}
