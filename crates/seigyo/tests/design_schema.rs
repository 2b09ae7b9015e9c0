#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The JSON Schema of each design method's parameters (`design::schema().params`, what the studio builds its
//! forms from) against the parameters' own `Deserialize`: the two are derived separately (schemars and
//! serde), so the test checks that they describe the same keys and that every value the schema allows for a
//! key is one `Deserialize` accepts for it.

use seigyo::design::{Method, MethodKind, schema};
use serde_json::{Value, json};

/// A value of a property's schema: the first of its choices, else one of its type.
fn sample(p: &Value, defs: &Value) -> Value {
    if let Some(r) = p.get("$ref").and_then(Value::as_str) {
        let name = r.rsplit('/').next().unwrap();
        return sample(&defs[name], defs);
    }
    // `Option<T>` of a named type: `anyOf: [T, null]`
    if let Some(alts) = p.get("anyOf").and_then(Value::as_array) {
        let t = alts.iter().find(|a| a["type"] != "null").unwrap();
        return sample(t, defs);
    }
    if let Some(e) = p.get("enum").and_then(Value::as_array) {
        return e[0].clone();
    }
    let ty = match &p["type"] {
        Value::Array(ts) => ts.iter().find(|t| *t != "null").cloned().unwrap(),
        t => t.clone(),
    };
    match ty.as_str().unwrap() {
        "number" => json!(2.5),
        "integer" => json!(2),
        "boolean" => json!(true),
        "string" => json!("1/(s+1)"),
        "array" => {
            let n = p.get("minItems").and_then(Value::as_u64).unwrap_or(1);
            Value::Array((0..n).map(|k| json!(1.0 + k as f64)).collect())
        }
        t => panic!("a parameter of type {t}: {p}"),
    }
}

#[test]
fn every_method_has_a_schema_of_its_keys() {
    let sc = serde_json::to_value(schema()).unwrap();
    let params = sc["params"].as_object().unwrap();
    assert_eq!(params.len(), MethodKind::ALL.len());
    let mut keys = 0;
    for kind in MethodKind::ALL {
        let s = &params[kind.name()];
        assert_eq!(
            s["additionalProperties"], false,
            "{kind}: unknown keys are refused"
        );
        let props = s["properties"].as_object().unwrap();
        assert!(!props.is_empty(), "{kind}");
        let defs = s.get("$defs").cloned().unwrap_or(Value::Null);
        // every key alone (with the required ones) deserialises: the schema names no key serde refuses, and
        // its types are the types serde reads
        let required: Vec<&str> = s
            .get("required")
            .and_then(Value::as_array)
            .map(|r| r.iter().map(|x| x.as_str().unwrap()).collect())
            .unwrap_or_default();
        for (key, p) in props {
            let mut t = serde_json::Map::new();
            t.insert("method".into(), json!(kind.name()));
            for r in &required {
                t.insert((*r).into(), sample(&props[*r], &defs));
            }
            t.insert(key.clone(), sample(p, &defs));
            let m: Result<Method, _> = serde_json::from_value(Value::Object(t.clone()));
            assert!(m.is_ok(), "{kind}.{key}: {t:?} refused: {}", m.unwrap_err());
            assert!(
                p.get("description")
                    .and_then(Value::as_str)
                    .is_some_and(|d| !d.is_empty()),
                "{kind}.{key} has no description"
            );
            keys += 1;
        }
        // a key outside the schema is refused by serde too
        let m: Result<Method, _> =
            serde_json::from_value(json!({"method": kind.name(), "no_such_key": 1}));
        assert!(m.unwrap_err().to_string().contains("no_such_key"), "{kind}");
    }
    eprintln!(
        "{keys} parameters of {} methods checked",
        MethodKind::ALL.len()
    );
    // a choice's values are its name table
    let rule = &params["tune"]["properties"]["rule"];
    let defs = &params["tune"]["$defs"];
    let r = sample(rule, defs);
    assert_eq!(r, "zn-ultimate");
}
