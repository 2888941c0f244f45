use super::*;
use crate::Bound;
use zip::write::SimpleFileOptions;

fn make(dir: &Path, entries: &[(&str, &[u8])], deflate: bool) -> PathBuf {
    let path = dir.join("a.zip");
    let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
    let options = if deflate {
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated)
    } else {
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored)
    };
    for (name, data) in entries {
        w.start_file(*name, options).unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap();
    path
}

const SMALL: Bound = Bound {
    what: "a small entry",
    limit: 4,
};

#[test]
fn entries_are_read_within_a_bound_and_copied_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = make(dir.path(), &[("a", b"1234"), ("b", b"12345")], false);
    let mut archive = Archive::open(&path, "a.zip", &Limits::default()).unwrap();
    assert_eq!(archive.entries().len(), 2);
    let a = archive.index_for_name("a").unwrap();
    let b = archive.index_for_name("b").unwrap();
    assert_eq!(archive.read(a, SMALL).unwrap(), b"1234");
    let e = archive.read(b, SMALL).unwrap_err().to_string();
    assert_eq!(
        e,
        "a.zip: entry \"b\" holds more than 4 bytes, the limit of a small entry"
    );
    let mut out = Vec::new();
    assert_eq!(archive.copy(b, &mut out).unwrap(), 5);
    assert_eq!(out, b"12345");
}

#[test]
fn the_bytes_of_every_entry_read_count_against_the_total() {
    let dir = tempfile::tempdir().unwrap();
    let path = make(dir.path(), &[("a", &[1; 600]), ("b", &[2; 600])], false);
    let limits = Limits {
        max_total_size: 1000,
        ..Limits::default()
    };
    // The declared total is beyond the limit: refused before anything is read.
    let e = Archive::open(&path, "a.zip", &limits).err().unwrap();
    assert!(
        matches!(&e, ArchiveError::TotalTooLarge { entry, .. } if entry == "b"),
        "{e}"
    );
    let mut archive = Archive::open(&path, "a.zip", &Limits::default()).unwrap();
    archive.limits.max_total_size = 1000;
    archive.copy(0, &mut io::sink()).unwrap();
    let e = archive.copy(1, &mut io::sink()).unwrap_err();
    assert!(
        matches!(&e, ArchiveError::TotalTooLarge { entry, .. } if entry == "b"),
        "{e}"
    );
}

#[test]
fn a_bomb_is_refused_before_a_byte_is_decompressed() {
    let dir = tempfile::tempdir().unwrap();
    let zeros = vec![0u8; 4 << 20];
    let path = make(dir.path(), &[("resources/zeros", &zeros)], true);
    let e = Archive::open(&path, "bomb.zip", &Limits::default())
        .err()
        .unwrap();
    assert!(
        matches!(&e, ArchiveError::RatioTooHigh { entry, .. } if entry == "resources/zeros"),
        "{e}"
    );
    assert!(e
        .to_string()
        .starts_with("bomb.zip: entry \"resources/zeros\" expands"));
}

#[test]
fn not_a_file_and_not_a_zip_are_refused_with_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let e = Archive::open(dir.path(), "d", &Limits::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.ends_with("is a directory, not a regular file"), "{e}");
    let path = dir.path().join("x.zip");
    fs::write(&path, b"not a zip").unwrap();
    assert!(matches!(
        Archive::open(&path, "x.zip", &Limits::default()),
        Err(ArchiveError::Zip { .. })
    ));
}

#[test]
fn a_name_listed_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = make(dir.path(), &[("one.ssd", b"1"), ("two.ssd", b"2")], false);
    let bytes = fs::read(&path).unwrap();
    let mut patched = bytes.clone();
    for i in 0..patched.len() - 7 {
        if &patched[i..i + 7] == b"two.ssd" {
            patched[i..i + 7].copy_from_slice(b"one.ssd");
        }
    }
    fs::write(&path, &patched).unwrap();
    let e = Archive::open(&path, "a.zip", &Limits::default())
        .err()
        .unwrap();
    assert!(
        matches!(&e, ArchiveError::Duplicate { entry, .. } if entry == "one.ssd"),
        "{e}"
    );
}

#[test]
fn entry_names_are_checked() {
    assert_eq!(
        safe_relative_path("binaries/linux64/m.so").unwrap(),
        PathBuf::from("binaries/linux64/m.so")
    );
    assert_eq!(safe_relative_path("./a//b").unwrap(), PathBuf::from("a/b"));
    assert!(safe_relative_path("../evil").is_err());
    assert!(safe_relative_path("a/../../evil").is_err());
    assert!(safe_relative_path("a\\..\\evil").is_err());
    assert!(safe_relative_path("/etc/passwd").is_err());
    assert!(safe_relative_path("\\x").is_err());
    assert!(safe_relative_path("C:/x").is_err());
    assert!(safe_relative_path("a\0b").is_err());
}
