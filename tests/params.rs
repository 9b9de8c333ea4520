//! No parameter value can panic a node: every parameter of every node, set to hostile
//! values (negative, NaN, infinite, huge, empty, wrong types, odd text) and to random ones
//! (proptest), either starts the node — which is then stopped at once — or fails with an
//! error; a value that the typed parameters reject names its parameter.
//! The nodes run in-process, in a scratch working directory (a recorder may create its bag).

use std::collections::BTreeMap;
use std::sync::Arc;

use proptest::prelude::*;
use serde_yaml_ng::Value;
use survfuse::nodes::{bus, params::NodeArgs, runtime::NodeContext};
use tokio_util::sync::CancellationToken;

fn hostile() -> Vec<Value> {
    let f = |x: f64| Value::from(x);
    let s = |x: &str| Value::String(x.to_string());
    vec![
        f(-1.0),
        f(f64::NAN),
        f(f64::INFINITY),
        f(f64::NEG_INFINITY),
        f(1e308),
        f(-1e308),
        f(0.0),
        f(5e-324),
        Value::from(i64::MIN),
        Value::from(u64::MAX),
        Value::from(70_000),
        Value::Bool(true),
        Value::Null,
        s(""),
        s("-1"),
        s("nan"),
        s("99999999999999999-01-01"),
        s("2026-13-45"),
        s("udp://"),
        s("udp://127.0.0.1:99999"),
        s("udp://127.0.0.1:0?iface=nope"),
        s("tcp://127.0.0.1:1"),
        s("no-such-file"),
        s("a,b,,c"),
        s(&"x".repeat(5000)),
        s("\u{0}\u{7f}é∞"),
        Value::Sequence(vec![f(1.0), s("x")]),
        serde_yaml_ng::from_str("{a: 1}").unwrap(),
    ]
}

/// Runs node `exec` with `name := value` (plus settings that keep it short) and stops it at
/// once; panics (failing the test) with the parameter and value if the node panics.
fn try_node(rt: &tokio::runtime::Runtime, exec: &str, name: &str, value: &Value) {
    let mut args = NodeArgs::new(exec);
    // quick, quiet defaults; the parameter under test overrides them
    args.params
        .insert("startup_timeout_s".into(), Value::from(0.0));
    args.params.insert("eos_timeout_s".into(), Value::from(0.0));
    args.params.insert("linger_s".into(), Value::from(0.0));
    args.params.insert(name.to_string(), value.clone());
    let local = bus::LocalBus::default();
    let shutdown = CancellationToken::new();
    let ctx = NodeContext {
        args,
        bus: bus::Bus::local(&local, BTreeMap::new()),
        shutdown: shutdown.clone(),
        ready: Arc::new(tokio::sync::Notify::new()),
    };
    let exec_owned = exec.to_string();
    let res = rt.block_on(async move {
        let h = tokio::spawn(async move { run(&exec_owned, ctx).await });
        tokio::time::sleep(std::time::Duration::from_millis(2)).await;
        shutdown.cancel();
        tokio::time::timeout(std::time::Duration::from_secs(20), h).await
    });
    let shown = format!("{value:?}");
    let shown: String = shown.chars().take(60).collect();
    match res {
        Err(_) => panic!("{exec} -p {name}:={shown}: did not stop within 20 s of SIGINT"),
        Ok(Err(join)) if join.is_panic() => {
            panic!("{exec} -p {name}:={shown}: the node panicked")
        }
        Ok(Err(join)) => panic!("{exec} -p {name}:={shown}: {join}"),
        Ok(Ok(Err(e))) => {
            let msg = format!("{e:#}");
            if msg.contains("parameter ") && msg.contains("is not") {
                assert!(
                    msg.contains(name),
                    "{exec} -p {name}:={shown}: the error does not name the parameter: {msg}"
                );
            }
        }
        Ok(Ok(Ok(_))) => {}
    }
}

fn all_nodes() -> Vec<&'static str> {
    survfuse::registry().execs()
}

/// The node `exec` of this build, to its end.
async fn run(exec: &str, ctx: NodeContext) -> anyhow::Result<survfuse::nodes::runtime::NodeReport> {
    survfuse::registry().get(exec)?.run(ctx).await
}

/// The parameters of the node `exec`, if this build has it.
fn param_docs(exec: &str) -> Option<Vec<survfuse::nodes::params::ParamDoc>> {
    survfuse::registry().get(exec).ok().map(|k| k.param_docs())
}

/// A scratch working directory for the whole test binary (a recorder writes its bag there).
fn in_scratch() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::env::set_current_dir(&dir).unwrap();
    });
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

#[test]
fn hostile_values_for_every_parameter_of_every_node() {
    in_scratch();
    let rt = runtime();
    let mut tried = 0;
    for exec in all_nodes() {
        let Some(docs) = param_docs(exec) else {
            eprintln!("SKIPPED: {exec} is not in this build");
            continue;
        };
        assert!(!docs.is_empty(), "{exec}");
        for d in &docs {
            // a real interface list would let DDS use other networks; the bus here is local
            for v in hostile() {
                try_node(&rt, exec, d.name, &v);
                tried += 1;
            }
        }
    }
    eprintln!("{tried} node starts with hostile parameter values");
    assert!(tried > 500, "{tried}");
}

#[test]
fn typed_parameters_reject_out_of_range_values_by_name() {
    // values that once panicked or were silently changed (a negative linger, a date past
    // year 9999, a port above 65535 …): each must be an error naming the parameter
    for (exec, name, v) in [
        ("recorder", "linger_s", Value::from(-1.0)),
        (
            "asterix_ingest",
            "date",
            Value::from("99999999999999999-01-01"),
        ),
        ("asterix_ingest", "port", Value::from(70_000)),
        ("asterix_ingest", "reference_lat_deg", Value::from(f64::NAN)),
        ("asterix_ingest", "reference_lat_deg", Value::from(91.0)),
        ("replay", "rate", Value::from("fast")),
        // shorter than min_duration_s (120 s): every section would have been dropped
        ("track_association", "max_duration_s", Value::from(100.0)),
    ] {
        let rt = runtime();
        let mut args = NodeArgs::new(exec);
        // the other half of the reference point, so that only the value under test is wrong
        args.params
            .insert("reference_lon_deg".into(), Value::from(5.0));
        args.params
            .insert("reference_lat_deg".into(), Value::from(44.5));
        if exec == "replay" {
            args.params
                .insert("bag".into(), Value::from("no-such.mcap"));
        }
        args.params.insert(name.into(), v.clone());
        let local = bus::LocalBus::default();
        let ctx = NodeContext {
            args,
            bus: bus::Bus::local(&local, BTreeMap::new()),
            shutdown: CancellationToken::new(),
            ready: Arc::new(tokio::sync::Notify::new()),
        };
        let r = rt.block_on(async {
            tokio::time::timeout(std::time::Duration::from_secs(20), run(exec, ctx)).await
        });
        let Ok(r) = r else {
            panic!("{exec} -p {name}:={v:?} was accepted: the node ran on");
        };
        let e = r.expect_err(&format!("{exec} -p {name}:={v:?} was accepted"));
        let msg = format!("{e:#}");
        assert!(msg.contains(name), "{exec} {name}: {msg}");
    }
}

fn any_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<f64>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        any::<bool>().prop_map(Value::Bool),
        "[ -~]{0,40}".prop_map(|s| Value::String(s.replace(['/', '\\'], ""))),
        prop::collection::vec("[a-z0-9_.:]{0,12}", 0..4)
            .prop_map(|v| Value::Sequence(v.into_iter().map(Value::String).collect())),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn random_values_never_panic(node in 0usize..7, param in 0usize..64, value in any_value()) {
        in_scratch();
        let nodes = all_nodes();
        let exec = nodes[node % nodes.len()];
        if let Some(docs) = param_docs(exec) {
            let d = &docs[param % docs.len()];
            let rt = runtime();
            try_node(&rt, exec, d.name, &value);
        }
    }
}
