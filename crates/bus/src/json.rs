//! The bus messages as JSON, for tools that cannot read bincode (exports, MCAP viewers): a
//! message decoded to a JSON value, and the JSON Schema (draft 2020-12) of each topic's
//! type, generated from the Rust types so the two cannot drift apart.
//!
//! JSON has no NaN or infinity: serde writes a number that is not finite as `null`, so
//! every number in the schemas also admits `null`.

use schemars::JsonSchema;
use serde_json::Value;

use crate::codec::{BusMessage, CodecError, decode};
use crate::keys::Topic;
use crate::messages::*;

/// Calls `$f::<T>($args)` with `T` the message type of `$topic`.
macro_rules! for_type_of {
    ($topic:expr, $f:ident ( $($args:expr),* )) => {
        match $topic {
            Topic::FlightArrival => $f::<FlightAnnouncement>($($args),*),
            Topic::FlightUpdate => $f::<FlightUpdate>($($args),*),
            Topic::FlightCancel => $f::<FlightCancellation>($($args),*),
            Topic::Window => $f::<PlanningWindow>($($args),*),
            Topic::Recommended => $f::<RecommendedSchedule>($($args),*),
            Topic::Pareto => $f::<ParetoSet>($($args),*),
            Topic::Errors => $f::<Rejected>($($args),*),
            Topic::Clock => $f::<ClockTick>($($args),*),
            Topic::Feed => $f::<FeedBatch>($($args),*),
            Topic::Movement => $f::<RunwayMovement>($($args),*),
            Topic::RunwayConfig => $f::<RunwayConfigChange>($($args),*),
            Topic::Disruption => $f::<Disruption>($($args),*),
        }
    };
}

/// The message `data` of `topic`, decoded and as a JSON value (object keys sorted).
pub fn decode_json(topic: Topic, data: &[u8]) -> Result<Value, CodecError> {
    fn as_value<T: BusMessage>(data: &[u8]) -> Result<Value, CodecError> {
        decode::<T>(data).map(|m| serde_json::to_value(m).expect("bus messages serialise"))
    }
    for_type_of!(topic, as_value(data))
}

/// The message `data` of `topic` as JSON text, its fields in the order the type declares
/// them (the header first), as a viewer shows them.
pub fn json_bytes(topic: Topic, data: &[u8]) -> Result<Vec<u8>, CodecError> {
    fn as_bytes<T: BusMessage>(data: &[u8]) -> Result<Vec<u8>, CodecError> {
        decode::<T>(data).map(|m| serde_json::to_vec(&m).expect("bus messages serialise"))
    }
    for_type_of!(topic, as_bytes(data))
}

/// The JSON Schema of the messages on `topic`, every subschema inlined (viewers that do
/// not follow `$ref` still see every field), titled with the Rust type's name.
pub fn json_schema(topic: Topic) -> Value {
    fn of<T: JsonSchema>() -> Value {
        let generator = schemars::generate::SchemaSettings::draft2020_12()
            .with(|s| s.inline_subschemas = true)
            .into_generator();
        generator.into_root_schema_for::<T>().to_value()
    }
    let mut schema = for_type_of!(topic, of());
    admit_null_numbers(&mut schema);
    schema["title"] = Value::from(topic.type_name());
    schema
}

/// Lets every `"type": "number"` also be `null` (how a NaN or an infinity reaches JSON).
fn admit_null_numbers(schema: &mut Value) {
    match schema {
        Value::Object(map) => {
            if let Some(ty) = map.get_mut("type") {
                match ty {
                    Value::String(t) if t == "number" => {
                        *ty = serde_json::json!(["number", "null"]);
                    }
                    Value::Array(types)
                        if types.iter().any(|t| t == "number")
                            && !types.iter().any(|t| t == "null") =>
                    {
                        types.push(Value::from("null"));
                    }
                    _ => {}
                }
            }
            for (key, value) in map.iter_mut() {
                // Enum values and defaults are data, not schemas.
                if !matches!(key.as_str(), "enum" | "const" | "default" | "examples") {
                    admit_null_numbers(value);
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(admit_null_numbers),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_topic_has_an_object_schema_naming_its_fields() {
        for topic in Topic::ALL {
            let schema = json_schema(topic);
            assert_eq!(schema["type"], "object", "{topic:?}");
            assert_eq!(schema["title"], topic.type_name());
            let properties = schema["properties"].as_object().unwrap();
            assert!(properties.contains_key("header"), "{topic:?}");
            assert!(
                !schema.to_string().contains("$ref"),
                "{topic:?}: not inlined"
            );
        }
        let window = json_schema(Topic::Recommended);
        let slot = &window["properties"]["slots"]["items"]["properties"];
        assert!(slot["runway"]["type"] == "string", "{slot}");
        assert_eq!(
            window["properties"]["objectives"]["properties"]["makespan_s"]["type"],
            serde_json::json!(["number", "null"])
        );
    }

    #[test]
    fn a_message_decodes_to_json_with_its_fields_and_garbage_is_an_error() {
        let m = ClockTick {
            header: Header::at(1_000),
            final_tick: true,
        };
        let v = decode_json(Topic::Clock, &crate::encode(&m)).unwrap();
        assert_eq!(v["header"]["bus_time_ms"], 1_000);
        assert_eq!(v["final_tick"], true);
        assert!(decode_json(Topic::Window, &crate::encode(&m)).is_err());
        let text =
            String::from_utf8(json_bytes(Topic::Clock, &crate::encode(&m)).unwrap()).unwrap();
        assert!(text.starts_with(r#"{"header":{"schema":"#), "{text}");
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), v);
    }
}
