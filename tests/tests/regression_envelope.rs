//! Full-flight SIL regression: the nominal lockstep flight over iceoryx2, flown once
//! through `zulu fly` (two processes) and shared by every test here:
//! * each row of the seed envelope (`docs/seed.md`, last section) is its
//!   own test, the measured value in its failure message;
//! * the golden tier (`tests/golden/nominal_iox2/`): altitude 0.5 %, speed 0.2 %, gamma
//!   0.2 deg, MaxQ 1 % anywhere in flight; `ZULU_UPDATE_GOLDEN=1` rewrites it (an explicit,
//!   reviewed step, `docs/flight_records.md`);
//! * `flight.mcap` read back with the `mcap` crate: every recorded message, bit-exact;
//! * `plots/*.png`: one PNG per seed figure 3.21-3.31.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod common;

use zulu_harness::output::envelope::{evaluate, EnvelopeRow};
use zulu_harness::output::flight_table::FlightTable;
use zulu_harness::output::golden;

struct Nominal {
    dir: PathBuf,
    rows: Vec<EnvelopeRow>,
    summary: serde_json::Value,
    table: FlightTable,
}

fn fly_nominal() -> Result<Nominal, String> {
    common::zulu_checked()?;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("regression_nominal_iox2");
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = common::config("nominal_iox2.toml");
    let out = common::fly::<&str>(&cfg, &dir, &[]);
    if !out.status.success() {
        return Err(format!(
            "zulu fly {} failed: {}",
            cfg.display(),
            common::stderr(&out)
        ));
    }
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json")).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    let rows = evaluate(&dir).map_err(|e| e.to_string())?;
    let table = FlightTable::read(&dir.join("flight.csv")).map_err(|e| e.to_string())?;
    Ok(Nominal {
        dir,
        rows,
        summary,
        table,
    })
}

fn nominal() -> &'static Nominal {
    static RUN: OnceLock<Result<Nominal, String>> = OnceLock::new();
    match RUN.get_or_init(fly_nominal) {
        Ok(n) => n,
        Err(e) => panic!("the nominal flight did not complete: {e}"),
    }
}

fn check_row(id: &str) {
    let n = nominal();
    let row = n
        .rows
        .iter()
        .find(|r| r.id == id)
        .unwrap_or_else(|| panic!("no envelope row `{id}`"));
    assert!(
        row.passed(),
        "envelope row `{id}`: {} (run in {})",
        row.describe(),
        n.dir.display()
    );
}

macro_rules! envelope_rows {
    ($($id:ident),* $(,)?) => {$(
        #[test]
        fn $id() {
            check_row(stringify!($id));
        }
    )*};
}

mod envelope {
    use super::check_row;
    envelope_rows!(
        qbar_at_release,
        gamma_min_4_8s,
        alpha_at_ignition,
        theta_peak,
        alpha_peak,
        gamma_peak,
        gamma_peak_time,
        h_at_30s,
        v_at_30s,
        qbar_at_30s,
        gamma_at_30s,
        maxq,
        maxq_time,
        alpha_at_maxq,
        qalpha_peak_pitch_up,
        qalpha_max_flight,
        h_at_91s,
        h_at_170s,
        v_at_170s,
        insertion_time,
        insertion_alt,
        insertion_gamma,
        perigee,
        apogee,
        beta_max,
        heading_change,
        heading_cmd_start,
        gimbal_mount_at_release,
        gimbal_excursion,
        gimbal_rate,
    );

    #[test]
    fn every_row_has_a_test() {
        let n = super::nominal();
        let here = include_str!("regression_envelope.rs");
        for r in &n.rows {
            assert!(
                here.contains(&format!("        {},\n", r.id)),
                "envelope row `{}` has no test",
                r.id
            );
        }
    }
}

#[test]
fn nominal_run_completes_without_rejections() {
    let s = &nominal().summary;
    assert_eq!(s["completed"], true, "{s}");
    assert_eq!(s["outcome"], "orbit", "{s}");
    assert_eq!(s["rejected_frames"], 0, "{s}");
    assert_eq!(s["fsw_safe_mode_cycles"], 0, "{s}");
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/nominal_iox2")
}

#[test]
fn golden_time_history_and_summary() {
    let n = nominal();
    let dir = golden_dir();
    let history = golden::decimate(&n.table, 1.0).unwrap();
    let reduced = golden::golden_summary(&n.summary);
    if std::env::var_os("ZULU_UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("history.csv"), &history).unwrap();
        std::fs::write(
            dir.join("summary.json"),
            serde_json::to_string_pretty(&reduced).unwrap() + "\n",
        )
        .unwrap();
        eprintln!(
            "ZULU_UPDATE_GOLDEN=1: rewrote {} (review and commit it)",
            dir.display()
        );
    }
    let gh = std::fs::read_to_string(dir.join("history.csv")).unwrap_or_else(|e| {
        panic!(
            "{}: {e}. Create it with ZULU_UPDATE_GOLDEN=1 (docs/flight_records.md)",
            dir.display()
        )
    });
    let gs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let devs = golden::compare(
        &gh,
        &gs,
        &n.table,
        &n.summary,
        &golden::Tolerances::default(),
    )
    .unwrap_or_else(|e| panic!("golden comparison: {e}"));
    let failed: Vec<String> = devs
        .iter()
        .filter(|d| !d.passed())
        .map(|d| d.to_string())
        .collect();
    for d in &devs {
        eprintln!("golden: {d}");
    }
    assert!(
        failed.is_empty(),
        "the nominal flight moved away from the golden run ({}); if the change is intended, \
         update it explicitly (docs/flight_records.md):\n{}",
        dir.display(),
        failed.join("\n")
    );
    assert_eq!(
        gs["completed"], n.summary["completed"],
        "golden completed flag"
    );
}

#[test]
fn plots_are_written_for_every_seed_figure() {
    let n = nominal();
    let files = zulu_harness::output::plots::plot_files();
    assert_eq!(files.len(), 11, "Figs. 3.21 to 3.31");
    for f in files {
        let p = n.dir.join("plots").join(f);
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(
            &bytes[..8],
            b"\x89PNG\r\n\x1a\n",
            "{} is a PNG",
            p.display()
        );
        assert!(
            bytes.len() > 20_000,
            "{} is drawn ({} bytes)",
            p.display(),
            bytes.len()
        );
    }
}

mod mcap_readback {
    use super::nominal;
    use std::collections::BTreeMap;
    use zulu_msgs::{ActuatorCommand, PlantTruth};

    fn rows(path: &std::path::Path) -> usize {
        std::fs::read_to_string(path).unwrap().lines().count() - 1
    }

    #[test]
    fn mcap_holds_every_recorded_message_in_ros2_encodings() {
        let n = nominal();
        let bytes = std::fs::read(n.dir.join("flight.mcap")).unwrap();
        let summary = mcap::Summary::read(&bytes)
            .unwrap()
            .expect("summary section");
        let stats = summary.stats.as_ref().expect("statistics");
        let mut counts: BTreeMap<String, u64> = BTreeMap::new();
        for (id, ch) in &summary.channels {
            let schema = ch.schema.as_ref().expect("schema");
            assert_eq!(schema.encoding, "ros2msg", "{}", ch.topic);
            assert_eq!(ch.message_encoding, "cdr", "{}", ch.topic);
            assert!(schema.name.starts_with("zulu_msgs/msg/"), "{}", schema.name);
            let text = std::str::from_utf8(&schema.data).unwrap();
            assert!(text.ends_with("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec"));
            counts.insert(ch.topic.clone(), stats.channel_message_counts[id]);
        }
        let truth_rows = rows(&n.dir.join("plant_truth.csv")) as u64;
        // Every bus topic has its channel, one message per row of the record of its sender.
        for (topic, file) in [
            ("/zulu/sensor_frame", "plant_sensors.csv"),
            ("/zulu/actuator_command", "fsw_record.csv"),
            ("/zulu/fsw_telemetry", "fsw_record.csv"),
            ("/zulu/plant_truth", "plant_truth.csv"),
            ("/zulu/fsw/health", "fsw_health.csv"),
            ("/zulu/plant/health", "plant_health.csv"),
        ] {
            let recorded = rows(&n.dir.join(file)) as u64;
            assert_eq!(
                counts.get(topic),
                Some(&recorded),
                "{topic}: channel missing or not one message per row of {file}: {counts:?}"
            );
        }
        assert_eq!(counts.len(), 6, "one channel per bus topic: {counts:?}");
        assert_eq!(
            counts["/zulu/sensor_frame"], truth_rows,
            "a frame per truth"
        );
        assert_eq!(
            truth_rows as usize,
            n.table.len(),
            "one truth per flight.csv row"
        );
        eprintln!("flight.mcap channels: {counts:?}");
    }

    #[test]
    fn mcap_messages_decode_to_the_flown_values_bit_exactly() {
        let n = nominal();
        let bytes = std::fs::read(n.dir.join("flight.mcap")).unwrap();
        let (mut last_truth, mut cutoffs, mut last_log) = (None::<PlantTruth>, 0u64, 0u64);
        let mut truths = 0usize;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            assert!(m.log_time >= last_log, "messages in log-time order");
            last_log = m.log_time;
            assert_eq!(&m.data[..4], &[0, 1, 0, 0], "CDR_LE encapsulation header");
            match m.channel.topic.as_str() {
                "/zulu/plant_truth" => {
                    let (t, _) = cdr_encoding::from_bytes::<PlantTruth, byteorder::LittleEndian>(
                        &m.data[4..],
                    )
                    .unwrap();
                    assert_eq!(
                        m.log_time,
                        t.stamp.as_nanos() as u64,
                        "log time = sim stamp"
                    );
                    let alt = n.table.col("alt_ft").unwrap()[truths];
                    assert_eq!(t.alt_ft.to_bits(), alt.to_bits(), "row {truths}");
                    truths += 1;
                    last_truth = Some(t);
                }
                "/zulu/actuator_command" => {
                    let (c, _) =
                        cdr_encoding::from_bytes::<ActuatorCommand, byteorder::LittleEndian>(
                            &m.data[4..],
                        )
                        .unwrap();
                    cutoffs += c.cutoff.is_set() as u64;
                }
                _ => {}
            }
        }
        let last = last_truth.expect("truth messages");
        let alt = *n.table.col("alt_ft").unwrap().last().unwrap();
        assert_eq!(last.alt_ft.to_bits(), alt.to_bits());
        assert!(cutoffs > 0, "the cutoff command is in the record");
    }
}
