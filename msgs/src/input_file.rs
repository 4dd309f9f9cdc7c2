//! Reading a file a user hands the system (a launch config, a parameter table, a vehicle data
//! table): every crate that reads one goes through [`read_text`], so none can hang on a FIFO or
//! a terminal, or exhaust memory on `/dev/zero` or a huge file. It lives in the crate every
//! other crate already depends on; it reads no message.

use std::io::Read as _;
use std::path::Path;

/// The largest input file taken, bytes. The biggest file of the data set is about 80 kB; a
/// config of a thousand shear points and sixty-four gusts is well under 100 kB.
pub const INPUT_FILE_MAX_BYTES: u64 = 16 * 1024 * 1024;

/// The text of the regular file `path` (symbolic links followed), at most
/// [`INPUT_FILE_MAX_BYTES`]. Anything else (a directory, a FIFO, a device, a socket) is refused
/// before it is opened, since opening a FIFO for reading blocks until a writer comes. The
/// error's kind is `InvalidInput` for those and `InvalidData` for non-UTF-8 text; its message
/// says what the file is.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let meta = std::fs::metadata(path)?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() {
            "a directory"
        } else {
            "not a regular file"
        };
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{what}: only a regular file is read"),
        ));
    }
    let mut text = String::new();
    let mut file = std::fs::File::open(path)?.take(INPUT_FILE_MAX_BYTES + 1);
    file.read_to_string(&mut text)?;
    if text.len() as u64 > INPUT_FILE_MAX_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("larger than {} MiB", INPUT_FILE_MAX_BYTES >> 20),
        ));
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("zulu_input_file_{}_{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_regular_file_is_read_whole() {
        let d = scratch("regular");
        std::fs::write(d.join("a.toml"), "x = 1\n").unwrap();
        assert_eq!(read_text(&d.join("a.toml")).unwrap(), "x = 1\n");
    }

    #[test]
    fn devices_directories_and_fifos_are_refused_without_opening_them() {
        let d = scratch("special");
        for p in [Path::new("/dev/zero"), Path::new("/dev/null"), d.as_path()] {
            let e = read_text(p).unwrap_err();
            assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput, "{p:?}: {e}");
        }
        // A FIFO with no writer: opening it would block for ever.
        let fifo = d.join("fifo.toml");
        // mkfifo(1) rather than libc: this crate has no unsafe code.
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_text(&fifo).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
    }

    #[test]
    fn a_file_over_the_limit_is_refused_and_non_utf8_is_invalid_data() {
        let d = scratch("big");
        let big = d.join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(INPUT_FILE_MAX_BYTES + 1).unwrap(); // sparse: no disk used
        let e = read_text(&big).unwrap_err();
        assert!(e.to_string().contains("larger than 16 MiB"), "{e}");
        std::fs::write(d.join("bad.toml"), [0xff, 0xfe]).unwrap();
        let e = read_text(&d.join("bad.toml")).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
    }
}
