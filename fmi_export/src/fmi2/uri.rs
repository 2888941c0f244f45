//! Parsing of the `fmuResourceLocation` argument of fmi2Instantiate.
//!
//! Importers disagree on the spelling of a file URI: fmpy passes `file:///abs/path/`, others
//! `file:/abs/path` or `file://localhost/abs`, and paths with spaces arrive `%20`-escaped. All of
//! these name a local directory. Anything else (another scheme, a relative path, a host) is an
//! error the caller reports; our FMUs carry no resources, so that error is logged as a warning
//! and instantiation goes on.

#![forbid(unsafe_code)]

use std::path::PathBuf;

use percent_encoding::percent_decode_str;

/// Turn a resource-location URI into a local path.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location \"{uri}\" is not a file: URI"))?;
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        // file://host/path: the host must be empty or localhost.
        let slash = authority_and_path
            .find('/')
            .ok_or_else(|| format!("resource location \"{uri}\" has no path"))?;
        let host = &authority_and_path[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location \"{uri}\" names the remote host \"{host}\""
            ));
        }
        &authority_and_path[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "resource location \"{uri}\" is not an absolute path"
        ));
    }
    let decoded = percent_decode_str(path)
        .decode_utf8()
        .map_err(|_| format!("resource location \"{uri}\" is not UTF-8 after %-decoding"))?;
    Ok(PathBuf::from(decoded.into_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_spellings_importers_use() {
        for uri in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
        ] {
            assert_eq!(
                resource_path(uri).unwrap(),
                PathBuf::from("/tmp/my fmu/resources"),
                "{uri}"
            );
        }
        assert_eq!(
            resource_path("file:///tmp/r/").unwrap(),
            PathBuf::from("/tmp/r/")
        );
    }

    #[test]
    fn refuses_what_is_not_a_local_directory() {
        for (uri, word) in [
            ("http://example.invalid/r", "not a file"),
            ("file://server/share", "remote host"),
            ("file:relative/path", "absolute"),
            ("file://", "no path"),
            ("/tmp/plain", "not a file"),
        ] {
            let e = resource_path(uri).unwrap_err();
            assert!(e.contains(word), "{uri}: {e}");
        }
    }
}
