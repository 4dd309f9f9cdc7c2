//! The compiled-in parameter files and the `[fsw] params_dir` override: the embedded text is
//! the committed `fsw/data` byte for byte, an override directory replaces it (a changed value
//! flies), and a directory that is missing, incomplete or holds a bad file is refused naming
//! the key, the directory and the file.

use std::path::{Path, PathBuf};

use zulu_fsw::{FswConfig, FswParams, EMBEDDED, EMBEDDED_DIR, PARAM_FILES};

/// A fresh copy of the committed `fsw/data` in a directory of this test's own.
fn copy_of_fsw_data(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("zulu_fsw_params_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for f in PARAM_FILES {
        std::fs::copy(FswParams::source_dir().join(f), d.join(f)).unwrap();
    }
    d
}

fn with_dir(dir: &Path) -> FswConfig {
    FswConfig {
        params_dir: dir.to_path_buf(),
        ..FswConfig::default()
    }
}

#[test]
fn embedded_files_are_the_committed_fsw_data() {
    let files = EMBEDDED.files();
    assert_eq!(
        files.map(|(name, _)| name),
        PARAM_FILES,
        "every parameter file is embedded"
    );
    for (name, text) in files {
        let on_disk = std::fs::read_to_string(FswParams::source_dir().join(name)).unwrap();
        assert!(
            text == on_disk,
            "embedded {name} differs from fsw/data/{name}"
        );
    }
    let embedded = FswParams::embedded().unwrap();
    assert_eq!(embedded, FswParams::load(&FswParams::source_dir()).unwrap());
    // An empty params_dir (the default) is the embedded set.
    assert_eq!(
        FswParams::for_config(&FswConfig::default()).unwrap(),
        embedded
    );
}

#[test]
fn a_params_dir_replaces_the_embedded_files() {
    let d = copy_of_fsw_data("override");
    let same = FswParams::for_config(&with_dir(&d)).unwrap();
    assert_eq!(same, FswParams::embedded().unwrap(), "an unchanged copy");
    // One constant changed: the loaded set has it, the embedded one not.
    let path = d.join("fsw_params.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let changed = text.replacen("max_thrust_lbf = 800.0", "max_thrust_lbf = 650.0", 1);
    assert_ne!(
        changed, text,
        "fsw_params.toml has the line this test edits"
    );
    std::fs::write(&path, changed).unwrap();
    let p = FswParams::for_config(&with_dir(&d)).unwrap();
    assert_eq!(p.constants.rcs.max_thrust_lbf, 650.0);
    assert_eq!(
        FswParams::embedded().unwrap().constants.rcs.max_thrust_lbf,
        800.0
    );
    // One gain changed (Kq_q of the 5.0 s row).
    let path = d.join("fcs_gains.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let changed = text.replacen(
        "5.0,0.109,-0.275,-0.32,17.95,4.000,",
        "5.0,0.109,-0.275,-0.32,17.95,4.500,",
        1,
    );
    assert_ne!(changed, text, "fcs_gains.csv has the row this test edits");
    std::fs::write(&path, changed).unwrap();
    let p = FswParams::for_config(&with_dir(&d)).unwrap();
    assert_eq!(p.gains.at(5.0).kq[1], 4.5);
    assert_eq!(FswParams::embedded().unwrap().gains.at(5.0).kq[1], 4.0);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_unusable_params_dir_is_refused_naming_key_and_file() {
    let refused = |dir: &Path| {
        FswParams::for_config(&with_dir(dir))
            .unwrap_err()
            .to_string()
    };
    let gone = std::env::temp_dir().join(format!("zulu_fsw_params_gone_{}", std::process::id()));
    let e = refused(&gone);
    assert!(
        e.contains("params_dir") && e.contains(&gone.display().to_string()),
        "{e}"
    );
    // A file, not a directory.
    let d = copy_of_fsw_data("refused");
    let e = refused(&d.join("commands.csv"));
    assert!(
        e.contains("params_dir") && e.contains("not a directory"),
        "{e}"
    );
    // Each file missing in turn is named.
    for f in PARAM_FILES {
        let d = copy_of_fsw_data(&format!("missing_{f}"));
        std::fs::remove_file(d.join(f)).unwrap();
        let e = refused(&d);
        assert!(
            e.contains("params_dir") && e.contains(&format!("has no {f}")),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
    // A file that does not parse: the key, and the file with its line.
    std::fs::write(
        d.join("estimator_gains.csv"),
        "t_s,cz_alpha_per_deg,cz0,cy_beta_per_deg\n0.0,-0.3,zero,-0.06\n",
    )
    .unwrap();
    let e = refused(&d);
    assert!(
        e.contains("params_dir")
            && e.contains(&d.join("estimator_gains.csv").display().to_string())
            && e.contains("line 2"),
        "{e}"
    );
    // An unknown key inside a file is refused by the same checks as for the embedded set.
    let d2 = copy_of_fsw_data("unknown_key");
    let path = d2.join("fsw_params.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen("[rcs]", "[rcs]\nthrust_lbf = 1.0", 1)).unwrap();
    let e = refused(&d2);
    assert!(
        e.contains("fsw_params.toml") && e.contains("thrust_lbf"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::remove_dir_all(&d2).unwrap();
}

#[test]
fn embedded_errors_name_the_embedded_file() {
    let mut bad = EMBEDDED;
    bad.commands = "t_s,theta_cmd_deg\n0,1\n";
    let e = FswParams::parse(Path::new(EMBEDDED_DIR), &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("(embedded) fsw/data/commands.csv"), "{e}");
}
