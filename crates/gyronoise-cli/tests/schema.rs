//! `docs/schema/fit.schema.json` against real `gyronoise fit --json` output (issue #24,
//! item 2): every key the schema requires is there with the type it says, and every
//! top-level key of the output is described by the schema. The checker reads the
//! subset of JSON Schema the file uses (`const`, `type`, `required`, `properties`,
//! `items`, `minItems`, `maxItems`); no schema crate is needed for that.

mod common;

use serde_json::Value;
use std::path::Path;

/// The schema file, from the repository's docs.
fn schema() -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/schema/fit.schema.json");
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

/// JSON Schema's name of the type of `v`; an integral number is also a "number".
fn is_type(v: &Value, t: &str) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        other => panic!("schema type {other:?} unknown to the checker"),
    }
}

/// The violations of `schema` by `v` at `path`, as messages.
fn check(v: &Value, schema: &Value, path: &str, errs: &mut Vec<String>) {
    if let Some(c) = schema.get("const") {
        if v != c {
            errs.push(format!("{path}: {v} is not the constant {c}"));
        }
    }
    if let Some(t) = schema.get("type") {
        let ok = match t {
            Value::String(t) => is_type(v, t),
            Value::Array(ts) => ts.iter().any(|t| is_type(v, t.as_str().unwrap())),
            _ => panic!("bad type in the schema at {path}"),
        };
        if !ok {
            errs.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let Value::Object(m) = v {
        for k in schema["required"].as_array().into_iter().flatten() {
            let k = k.as_str().unwrap();
            if !m.contains_key(k) {
                errs.push(format!("{path}: required key {k:?} missing"));
            }
        }
        if let Some(Value::Object(props)) = schema.get("properties") {
            for (k, sub) in props {
                if let Some(x) = m.get(k) {
                    check(x, sub, &format!("{path}.{k}"), errs);
                }
            }
        }
    }
    if let Value::Array(a) = v {
        if let Some(n) = schema.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < n {
                errs.push(format!("{path}: {} items, fewer than {n}", a.len()));
            }
        }
        if let Some(n) = schema.get("maxItems").and_then(Value::as_u64) {
            if a.len() as u64 > n {
                errs.push(format!("{path}: {} items, more than {n}", a.len()));
            }
        }
        if let Some(items) = schema.get("items") {
            for (i, x) in a.iter().enumerate() {
                check(x, items, &format!("{path}[{i}]"), errs);
            }
        }
    }
}

/// `fit FILE --json` of the rate samples `y` (deg/h, tau0 = 1 s).
fn fit_json(dir: &Path, name: &str, y: &[f64]) -> Value {
    let p = dir.join(name);
    let text: String = y.iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(&p, text).unwrap();
    let out = common::gyronoise()
        .args([
            "fit",
            p.to_str().unwrap(),
            "--input",
            "rate",
            "--unit",
            "deg/h",
        ])
        .args(["--tau0", "1", "--json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn fit_json_output_follows_its_schema() {
    let schema = schema();
    let dir = tempfile::tempdir().unwrap();
    let white = common::normals(20_000, 11);
    let mut spiked = white.clone();
    for k in [3_000, 9_000, 15_000] {
        spiked[k] += 40.0;
    }
    for (name, y) in [("white.txt", &white), ("spiked.txt", &spiked)] {
        let v = fit_json(dir.path(), name, y);
        let mut errs = Vec::new();
        check(&v, &schema, "$", &mut errs);
        assert!(errs.is_empty(), "{name}: {errs:#?}");
        // Every top-level key of the output is described by the schema.
        let props = schema["properties"].as_object().unwrap();
        for k in v.as_object().unwrap().keys() {
            assert!(props.contains_key(k), "{name}: key {k:?} not in the schema");
        }
        if name == "spiked.txt" {
            assert!(v.get("outliers").is_some(), "the spikes are reported: {v}");
        }
    }
}

/// The checker fails where it should: a missing key, a wrong type, another version.
#[test]
fn the_checker_rejects_what_breaks_the_schema() {
    let schema = schema();
    let dir = tempfile::tempdir().unwrap();
    let good = fit_json(dir.path(), "w.txt", &common::normals(4_000, 3));
    let mut errs = Vec::new();
    check(&good, &schema, "$", &mut errs);
    assert!(errs.is_empty(), "{errs:#?}");
    let broken = |f: &dyn Fn(&mut Value)| {
        let mut v = good.clone();
        f(&mut v);
        let mut errs = Vec::new();
        check(&v, &schema, "$", &mut errs);
        errs
    };
    let e = broken(&|v| {
        v.as_object_mut().unwrap().remove("terms");
    });
    assert!(e.iter().any(|e| e.contains("\"terms\" missing")), "{e:?}");
    let e = broken(&|v| v["terms"]["arw_deg_per_sqrt_h"]["resolved"] = Value::from(1));
    assert!(
        e.iter().any(|e| e.contains("arw_deg_per_sqrt_h.resolved")),
        "{e:?}"
    );
    let e = broken(&|v| v["schema_version"] = Value::from(2));
    assert!(e.iter().any(|e| e.contains("constant 3")), "{e:?}");
}
