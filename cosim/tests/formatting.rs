//! Reals in results and messages are laid out exactly as Python's `repr(float)`: checked
//! against the interpreter itself on exact ties and on random doubles of every magnitude.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use cosim::recorder::repr;

/// `FSIC_PYTHON`, else the workspace's `.venv/bin/python`, else `python3` on the PATH (any
/// CPython 3 has the same `repr`).
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("FSIC_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if venv.is_file() {
        venv
    } else {
        PathBuf::from("python3")
    }
}

/// Python's `repr` of each double, given by its bits.
fn python_repr(values: &[f64]) -> Vec<String> {
    let mut child = Command::new(python())
        .args([
            "-c",
            "import struct,sys\n\
             out=[repr(struct.unpack('<d', bytes.fromhex(l.strip()))[0]) for l in sys.stdin]\n\
             sys.stdout.write('\\n'.join(out)+'\\n')",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("run python");
    let mut input = String::with_capacity(values.len() * 17);
    for v in values {
        for b in v.to_le_bytes() {
            input.push_str(&format!("{b:02x}"));
        }
        input.push('\n');
    }
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()).unwrap());
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

#[test]
fn exact_ties_are_rounded_to_even_like_python() {
    // N + k/128 in [2^34, 2^35) with k odd needs 18 digits, ending in 5; its two 17-digit
    // neighbours both parse back to it, and Python's repr keeps the even one.
    let mut rng = Rng(0x1234_5678_9abc_def1);
    // -22776896235.0390625, exactly.
    let mut values = vec![-(22776896235.0 + 5.0 / 128.0)];
    for _ in 0..2000 {
        let n = (1u64 << 34) + rng.next() % (1u64 << 34);
        let k = (rng.next() % 64) * 2 + 1;
        let v = n as f64 + k as f64 / 128.0;
        values.push(if rng.next().is_multiple_of(2) { v } else { -v });
    }
    let expected = python_repr(&values);
    assert_eq!(expected[0], "-22776896235.039062");
    for (v, e) in values.iter().zip(&expected) {
        assert_eq!(&repr(*v), e, "bits {:#x}", v.to_bits());
    }
}

#[test]
fn random_doubles_of_every_magnitude_match_python_repr() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut values: Vec<f64> = Vec::with_capacity(100_000);
    while values.len() < 100_000 {
        let bits = rng.next();
        // Half uniform over all bit patterns (every exponent, subnormals, NaN and inf), half
        // short decimals around the positional/scientific thresholds.
        let v = if values.len().is_multiple_of(2) {
            f64::from_bits(bits)
        } else {
            let digits = (bits % 100_000) as f64;
            let exponent = ((bits >> 20) % 44) as i32 - 22;
            digits * 10f64.powi(exponent)
        };
        values.push(v);
    }
    values.extend([
        0.0,
        -0.0,
        1e16,
        1e-5,
        1e-4,
        9999999999999998.0,
        5e-324,
        f64::MAX,
    ]);
    let expected = python_repr(&values);
    assert_eq!(expected.len(), values.len());
    let mut mismatches = Vec::new();
    for (v, e) in values.iter().zip(&expected) {
        let got = repr(*v);
        if &got != e {
            mismatches.push(format!("{:#x}: ours {got}, python {e}", v.to_bits()));
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} mismatches, first: {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(10)]
    );
}
