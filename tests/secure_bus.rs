//! The secure bus profile: TLS with a certificate per node, and zenoh access control by the
//! certificate's name. A real recorder process on a `tls/` endpoint; peers in this test
//! join with a valid certificate, a certificate the rules do not name, or none at all.
//! (That the nodes run a day to the same decisions on the secure bus is in streaming.rs.)

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::{Node, free_port, refused, rosa};
use rosa_bus::config::BusSecurity;
use rosa_bus::messages::{ClockTick, Header};
use rosa_bus::recording::RecordingReader;
use rosa_bus::{BusConfig, Keys, Topic, encode};
use rosa_nodes::replay::wait_for_match;
use rosa_nodes::session;

fn make_certificates(dir: &Path, extra: &[&str]) {
    let out = dir.display().to_string();
    let mut args = vec!["certs", "--out", &out];
    let nodes = ["recorder", "replay", "optimizer"];
    for n in nodes.iter().chain(extra) {
        args.extend(["--node", n]);
    }
    let o = rosa(&args);
    assert!(o.status.success(), "{}", common::stderr(&o));
}

/// A bus config joining `hub` as `identity` with the certificates in `dir`.
fn joining(hub: &str, dir: &Path, identity: &str) -> BusConfig {
    BusConfig {
        listen: Vec::new(),
        connect: vec![hub.to_owned()],
        security: Some(BusSecurity {
            certificates: dir.display().to_string(),
            identity: Some(identity.to_owned()),
            access_control: None,
        }),
        ..BusConfig::default()
    }
}

fn tick(t: i64) -> Vec<u8> {
    encode(&ClockTick {
        header: Header::at(t),
        final_tick: false,
    })
}

#[test]
fn the_recorder_takes_only_what_each_certificate_may_put() {
    let dir = tempfile::tempdir().unwrap();
    let certs = dir.path().join("certs");
    make_certificates(&certs, &["intruder", "supervisor"]);
    // A certificate not from rosa's authority: same names, another CA.
    let foreign = dir.path().join("foreign");
    make_certificates(&foreign, &[]);
    let hub = format!("tls/localhost:{}", free_port());
    let record = dir.path().join("secure.mcap").display().to_string();
    let recorder = Node::start(&[
        "node",
        "recorder",
        "--listen",
        &hub,
        "--secure",
        &certs.display().to_string(),
        "--out",
        &record,
    ]);
    recorder.wait_for_stderr("recording ", Duration::from_secs(60));
    let keys = Keys::new("iad");
    let clock = keys.key(Topic::Clock);
    let recommended = keys.key(Topic::Recommended);
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let sees_recorder = |s: zenoh::Session| {
            let clock = clock.clone();
            async move {
                let deadline = Instant::now() + Duration::from_secs(5);
                wait_for_match(&s, &clock, true, deadline).await.unwrap()
            }
        };
        // No certificate at all: TLS to the hub without one, and plain TCP to it.
        let anonymous = BusConfig {
            listen: Vec::new(),
            connect: vec![hub.replace("tls/", "tcp/")],
            ..BusConfig::default()
        };
        let plain = session::open(&anonymous, "replay").await.unwrap();
        let mut no_cert = joining(&hub, &certs, "replay");
        no_cert.security.as_mut().unwrap().identity = Some("nobody".into());
        assert!(
            session::open(&no_cert, "replay").await.is_err(),
            "a node without its certificate files must not start"
        );
        let outsider = session::open(&joining(&hub, &foreign, "replay"), "replay")
            .await
            .unwrap();
        let intruder = session::open(&joining(&hub, &certs, "intruder"), "intruder")
            .await
            .unwrap();
        let replay = session::open(&joining(&hub, &certs, "replay"), "replay")
            .await
            .unwrap();
        assert!(
            sees_recorder(replay.clone()).await,
            "a valid node reaches the recorder"
        );
        for (name, s) in [
            ("tcp", &plain),
            ("foreign CA", &outsider),
            ("intruder", &intruder),
        ] {
            assert!(
                !sees_recorder(s.clone()).await,
                "{name}: joined the secure bus"
            );
            session::publish(s, &clock, tick(1_000)).await.unwrap();
            session::publish(s, &recommended, tick(1_000))
                .await
                .unwrap();
        }
        // A valid certificate that may put the clock but not the schedule.
        session::publish(&replay, &recommended, tick(2_000))
            .await
            .unwrap();
        session::publish(&replay, &clock, tick(3_000))
            .await
            .unwrap();
        // The optimizer may put the schedule.
        let optimizer = session::open(&joining(&hub, &certs, "optimizer"), "optimizer")
            .await
            .unwrap();
        assert!(sees_recorder(optimizer.clone()).await);
        session::publish(&optimizer, &recommended, tick(4_000))
            .await
            .unwrap();
        // The supervisor may set the runway configuration, and nothing else.
        let supervisor = session::open(&joining(&hub, &certs, "supervisor"), "supervisor")
            .await
            .unwrap();
        assert!(sees_recorder(supervisor.clone()).await);
        session::publish(&supervisor, &clock, tick(4_500))
            .await
            .unwrap();
        session::publish(&supervisor, &keys.key(Topic::RunwayConfig), tick(5_000))
            .await
            .unwrap();
        for s in [plain, outsider, intruder, replay, optimizer, supervisor] {
            s.close().await.unwrap();
        }
    });
    // Everything sent is in the recorder's queue once the sessions have closed; stop it.
    std::thread::sleep(Duration::from_millis(500));
    recorder.interrupt();
    let out = recorder.wait_with_output();
    assert!(out.status.success(), "{}", common::stderr(&out));
    let mut got = Vec::new();
    for m in RecordingReader::open(Path::new(&record)).unwrap() {
        let m = m.unwrap();
        let t = rosa_bus::codec::header(&m.data).unwrap().bus_time_ms;
        got.push((m.key.trim_start_matches("rosa/iad/").to_owned(), t));
    }
    assert_eq!(
        got,
        [
            ("clock".to_owned(), 3_000),
            ("schedule/recommended".to_owned(), 4_000),
            ("runway-config".to_owned(), 5_000)
        ],
        "only the replay's clock, the optimizer's schedule and the supervisor's runway configuration may reach the recorder"
    );
}

#[test]
fn the_default_bus_stays_on_loopback_without_multicast() {
    for (name, bus) in [
        ("built-in", BusConfig::default()),
        (
            "config/rosa.toml",
            rosa_stream::config::RosaConfig::load(Path::new("config/rosa.toml"))
                .unwrap()
                .bus,
        ),
    ] {
        let c = session::zenoh_config(&bus, "run").unwrap();
        let get = |key: &str| c.get_json(key).unwrap();
        assert_eq!(get("mode"), "\"peer\"", "{name}");
        assert_eq!(get("scouting/multicast/enabled"), "false", "{name}");
        assert_eq!(get("connect/endpoints"), "[]", "{name}");
        let listen: Vec<String> = serde_json::from_str(&get("listen/endpoints")).unwrap();
        assert!(!listen.is_empty(), "{name}");
        for e in listen {
            assert!(e.starts_with("tcp/127.0.0.1:"), "{name}: listens on {e}");
        }
        assert_eq!(get("access_control/enabled"), "false", "{name}");
    }
}

#[test]
fn the_secure_profile_refuses_plain_endpoints_and_missing_certificates() {
    let dir = tempfile::tempdir().unwrap();
    let certs = dir.path().join("certs").display().to_string();
    let said = refused(&[
        "node",
        "recorder",
        "--secure",
        &certs,
        "--listen",
        "tcp/127.0.0.1:0",
        "--out",
        "x.mcap",
    ]);
    assert!(
        said.contains("bus.listen[0]") && said.contains("tls/"),
        "{said}"
    );
    let o = rosa(&[
        "node",
        "recorder",
        "--secure",
        &certs,
        "--listen",
        "tls/localhost:0",
        "--out",
        "x.mcap",
    ]);
    let said = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{said}");
    assert!(
        said.contains("ca.pem") && said.contains("rosa certs"),
        "{said}"
    );
    // In a config file, the directory is relative to the file.
    let config = dir.path().join("rosa.toml");
    let airport = concat!(env!("CARGO_MANIFEST_DIR"), "/config/airports/iad.toml");
    let text = format!(
        "[traffic]\nairport = \"{airport}\"\n\n[bus]\nlisten = [\"tls/localhost:0\"]\n\n\
         [bus.security]\ncertificates = \"pki\"\n"
    );
    std::fs::write(&config, &text).unwrap();
    let file = config.display().to_string();
    let o = rosa(&["--config", &file, "node", "recorder", "--out", "x.mcap"]);
    let said = common::stderr(&o);
    let expected = dir.path().join("pki").join("ca.pem").display().to_string();
    assert!(said.contains(&expected), "{said}");
    // A plain endpoint beside [bus.security] in the file is refused at load.
    std::fs::write(&config, text.replace("tls/localhost:0", "tcp/127.0.0.1:0")).unwrap();
    let said = refused(&["--config", &file, "node", "recorder", "--out", "x.mcap"]);
    assert!(said.contains("bus.listen[0]"), "{said}");
}

#[test]
fn rosa_certs_writes_a_ca_and_one_key_pair_per_node_with_private_keys() {
    let dir = tempfile::tempdir().unwrap();
    let o = rosa(&["certs", "--out", &dir.path().display().to_string()]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    for node in rosa_nodes::certificates::NODES.iter().chain(&["ca"]) {
        let cert = std::fs::read_to_string(dir.path().join(format!("{node}.pem"))).unwrap();
        assert!(cert.starts_with("-----BEGIN CERTIFICATE-----"), "{node}");
        let key = dir.path().join(format!("{node}-key.pem"));
        assert!(
            std::fs::read_to_string(&key)
                .unwrap()
                .contains("PRIVATE KEY")
        );
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&key).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "{node}'s key is readable by others");
    }
}

#[test]
fn a_remote_recorder_on_the_secure_bus_records_everything_rosa_run_puts() {
    let dir = tempfile::tempdir().unwrap();
    let certs = common::certificates(&dir.path().join("certs"));
    let hub = format!("tls/localhost:{}", free_port());
    let remote = dir.path().join("remote.mcap").display().to_string();
    let local = dir.path().join("local.mcap").display().to_string();
    let recorder = Node::start(&[
        "node",
        "recorder",
        "--secure",
        &certs,
        "--listen",
        &hub,
        "--out",
        &remote,
        "--stop-after-last",
    ]);
    recorder.wait_for_stderr("recording ", Duration::from_secs(60));
    let run = rosa(&[
        "run",
        "--secure",
        &certs,
        "--connect",
        &hub,
        "--listen",
        "tls/localhost:0",
        "--wait-remote",
        "30",
        "--until",
        "2400",
        "--budget-evals",
        "300",
        "--record",
        &local,
        "--json",
    ]);
    assert!(run.status.success(), "{}", common::stderr(&run));
    let out = recorder.wait_with_output();
    assert!(out.status.success(), "{}", common::stderr(&out));
    // `rosa run` hosts the replay, the horizon manager and the optimizer: the remote
    // recorder takes all they put, as the run's own recording has it.
    let topics = |file: &str| {
        let mut count = std::collections::BTreeMap::<String, usize>::new();
        for m in RecordingReader::open(Path::new(file)).unwrap() {
            *count.entry(m.unwrap().key).or_default() += 1;
        }
        count
    };
    let (remote, local) = (topics(&remote), topics(&local));
    for topic in [
        "flight-arrival",
        "horizon/window",
        "schedule/recommended",
        "clock",
    ] {
        let key = format!("rosa/iad/{topic}");
        assert!(
            remote.get(&key).is_some_and(|n| *n > 0),
            "{topic}: {remote:?}"
        );
        assert_eq!(remote.get(&key), local.get(&key), "{topic}");
    }
}
