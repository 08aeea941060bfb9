//! What a viewer does with a recording, done here in Rust so the tests can check it (issue 15):
//!
//! - every message is decoded through the schema embedded in its channel, as Foxglove and
//!   Lichtblick do: protobuf channels with the file's own `FileDescriptorSet` (`prost-reflect`),
//!   JSON channels with the viewers' JSON-schema parser, ported rule for rule below
//!   ([`parse_json_schema`]: `schema.properties` walked, only the types it accepts);
//! - the shipped layout's panels are resolved against the file: every panel's topic present,
//!   every plot path declared in its topic's schema and giving a number in every message;
//! - a seek is simulated: the 3D panel is cleared and gets back the last message of each topic
//!   at or before the seek time (the players' "backfill"); the scene that shows then must hold
//!   the floor, the walls, every obstacle and every target, and equal what playing the file
//!   from its start up to that time shows;
//! - every frame a message names is in the transform tree rooted at `world`.
//!
//! [`check`] runs all of it and returns the problems found and a few lines of findings.

#![allow(dead_code)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use prost_reflect::{DescriptorPool, DynamicMessage, SerializeOptions};
use rand::{Rng, SeedableRng};
use serde_json::Value;

/// One decoded message.
#[derive(Debug, Clone)]
pub struct Message {
    pub topic: String,
    pub log_time: u64,
    /// Protobuf messages in their JSON mapping with the proto field names, every field present
    /// (defaults included), enums as numbers; JSON messages as they are.
    pub value: Value,
}

/// A field of a datatype, as the viewers' message definitions have it.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub name: String,
    /// `float64`, `uint32`, `bool`, `string`, `uint8`, or the name of a nested datatype.
    pub kind: String,
    pub is_complex: bool,
    pub is_array: bool,
}

/// Datatype name → its fields.
pub type Datatypes = BTreeMap<String, Vec<Field>>;

/// A recording as a viewer has it after loading it.
#[derive(Debug, Default)]
pub struct Recording {
    /// In log-time order (the file's order for equal times).
    pub messages: Vec<Message>,
    /// Topic → (root datatype name, datatypes) for the topics the viewer kept.
    pub datatypes: BTreeMap<String, (String, Datatypes)>,
    /// Topic → schema name.
    pub schemas: BTreeMap<String, String>,
    /// What a viewer would report (a topic dropped, a message that does not decode, …).
    pub problems: BTreeSet<String>,
}

impl Recording {
    pub fn topics(&self) -> BTreeSet<&str> {
        self.datatypes.keys().map(String::as_str).collect()
    }

    pub fn on(&self, topic: &str) -> impl Iterator<Item = &Message> + '_ {
        let topic = topic.to_string();
        self.messages.iter().filter(move |m| m.topic == topic)
    }
}

/// The viewers' JSON-schema parser (Foxglove Studio's and Lichtblick's `parseJsonSchema`),
/// rule for rule: the root and every nested object must say `"type": "object"` and have
/// `properties` (the viewers call `Object.entries(schema.properties)`, which throws "Cannot
/// convert undefined or null to object" without it; `additionalProperties` is never read);
/// a field is `boolean`, `string` (with no or base64 `contentEncoding`), `number` or
/// `integer` (float64), a nested `object`, an `array` of those, or a `oneOf` of numeric
/// consts. Anything else (a list of types such as `["number", "null"]`, `"null"`) throws.
pub fn parse_json_schema(schema: &Value, root: &str) -> Result<Datatypes, String> {
    fn walk(
        schema: &Value,
        type_name: &str,
        key_path: &[String],
        out: &mut Datatypes,
    ) -> Result<(), String> {
        if schema.get("type") != Some(&Value::from("object")) {
            return Err(format!(
                "Expected \"type\": \"object\" for schema {type_name}, got {}",
                schema
                    .get("type")
                    .map_or("undefined".into(), |t| t.to_string())
            ));
        }
        let properties = match schema.get("properties") {
            Some(Value::Object(p)) => p,
            None | Some(Value::Null) => {
                return Err("Cannot convert undefined or null to object".into());
            }
            Some(_) => return Err(format!("{type_name}: properties is not an object")),
        };
        let mut fields = Vec::new();
        for (name, field) in properties {
            let path = || {
                let mut p = key_path.to_vec();
                p.push(name.clone());
                p.join(".")
            };
            let simple = |kind: &str, is_array: bool| Field {
                name: name.clone(),
                kind: kind.to_string(),
                is_complex: false,
                is_array,
            };
            if let Some(one_of) = field.get("oneOf").and_then(Value::as_array) {
                if one_of
                    .iter()
                    .all(|a| a.get("const").is_some_and(Value::is_number))
                {
                    fields.push(simple("uint32", false));
                    continue;
                }
                return Err(format!(
                    "Unsupported type for {}: oneOf alternatives must have number values",
                    path()
                ));
            }
            let nested = format!("{type_name}.{name}");
            let mut sub_path = key_path.to_vec();
            sub_path.push(name.clone());
            match field.get("type").and_then(Value::as_str) {
                Some("boolean") => fields.push(simple("bool", false)),
                Some("string") => match field.get("contentEncoding").and_then(Value::as_str) {
                    None => fields.push(simple("string", false)),
                    Some("base64") => fields.push(simple("uint8", true)),
                    Some(e) => {
                        return Err(format!("Unsupported contentEncoding {e:?} in {}", path()))
                    }
                },
                Some("number") | Some("integer") => fields.push(simple("float64", false)),
                Some("object") => {
                    walk(field, &nested, &sub_path, out)?;
                    fields.push(Field {
                        name: name.clone(),
                        kind: nested,
                        is_complex: true,
                        is_array: false,
                    });
                }
                Some("array") => {
                    let items = field.get("items").cloned().unwrap_or(Value::Null);
                    match items.get("type").and_then(Value::as_str) {
                        Some("boolean") => fields.push(simple("bool", true)),
                        Some("string") => fields.push(simple("string", true)),
                        Some("number") | Some("integer") => fields.push(simple("float64", true)),
                        Some("object") => {
                            walk(&items, &nested, &sub_path, out)?;
                            fields.push(Field {
                                name: name.clone(),
                                kind: nested,
                                is_complex: true,
                                is_array: true,
                            });
                        }
                        _ => {
                            return Err(format!(
                                "Unsupported type {} for array item {}",
                                items
                                    .get("type")
                                    .map_or("undefined".into(), |t| t.to_string()),
                                path()
                            ))
                        }
                    }
                }
                _ => {
                    return Err(format!(
                        "Unsupported type {} for {}",
                        field
                            .get("type")
                            .map_or("undefined".into(), |t| t.to_string()),
                        path()
                    ))
                }
            }
        }
        out.insert(type_name.to_string(), fields);
        Ok(())
    }
    let mut out = Datatypes::new();
    walk(schema, root, &[], &mut out)?;
    Ok(out)
}

/// The fields of `value` (a JSON message of datatype `type_name`) that `datatypes` does not
/// declare, or declares with another type, as `a.b.c: why`.
fn undeclared(
    value: &Value,
    type_name: &str,
    datatypes: &Datatypes,
    at: &str,
    out: &mut BTreeSet<String>,
) {
    let Some(fields) = datatypes.get(type_name) else {
        out.insert(format!("{at}: no datatype {type_name}"));
        return;
    };
    let Value::Object(map) = value else {
        out.insert(format!("{at}: not an object"));
        return;
    };
    for (key, v) in map {
        let here = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        let Some(field) = fields.iter().find(|f| &f.name == key) else {
            out.insert(format!("{here}: not declared in the schema"));
            continue;
        };
        let items: Vec<&Value> = match (field.is_array, v) {
            (true, Value::Array(a)) => a.iter().collect(),
            (true, Value::String(_)) if field.kind == "uint8" => continue,
            (true, _) => {
                out.insert(format!("{here}: declared an array"));
                continue;
            }
            (false, v) => vec![v],
        };
        for item in items {
            let ok = match field.kind.as_str() {
                // JSON has no NaN: a non-finite number is written null (counted by the plots).
                "float64" | "uint32" => item.is_number() || item.is_null(),
                "bool" => item.is_boolean(),
                "string" => item.is_string(),
                _ => {
                    undeclared(item, &field.kind, datatypes, &here, out);
                    true
                }
            };
            if !ok {
                out.insert(format!("{here}: declared {}, holds {item}", field.kind));
            }
        }
    }
}

fn datatypes_of_descriptor(desc: &prost_reflect::MessageDescriptor, out: &mut Datatypes) {
    if out.contains_key(desc.full_name()) {
        return;
    }
    out.insert(desc.full_name().to_string(), Vec::new());
    let mut fields = Vec::new();
    for f in desc.fields() {
        use prost_reflect::Kind;
        let (kind, complex) = match f.kind() {
            Kind::Message(m) => {
                datatypes_of_descriptor(&m, out);
                (m.full_name().to_string(), true)
            }
            Kind::Double | Kind::Float => ("float64".to_string(), false),
            Kind::Bool => ("bool".to_string(), false),
            Kind::String => ("string".to_string(), false),
            Kind::Bytes => ("uint8".to_string(), false),
            Kind::Enum(_) => ("int32".to_string(), false),
            _ => ("int64".to_string(), false),
        };
        fields.push(Field {
            name: f.name().to_string(),
            kind,
            is_complex: complex,
            is_array: f.is_list() || matches!(f.kind(), prost_reflect::Kind::Bytes),
        });
    }
    out.insert(desc.full_name().to_string(), fields);
}

/// Loads a recording as a viewer does: each channel's schema parsed, each message decoded
/// through it. Problems are what a viewer would report.
pub fn load(path: &Path) -> Recording {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rec = Recording::default();
    let mut decoders: BTreeMap<u16, Option<Decoder>> = BTreeMap::new();
    enum Decoder {
        Proto(prost_reflect::MessageDescriptor),
        Json(String),
    }
    let stream = match mcap::MessageStream::new(&data) {
        Ok(s) => s,
        Err(e) => {
            rec.problems.insert(format!("the file does not open: {e}"));
            return rec;
        }
    };
    for message in stream {
        let message = match message {
            Ok(m) => m,
            Err(e) => {
                rec.problems.insert(format!("the file does not read: {e}"));
                break;
            }
        };
        let channel = &message.channel;
        let topic = channel.topic.clone();
        let decoder = decoders.entry(channel.id).or_insert_with(|| {
            let Some(schema) = channel.schema.as_ref() else {
                rec.problems.insert(format!("{topic}: no schema"));
                return None;
            };
            rec.schemas.insert(topic.clone(), schema.name.clone());
            match (schema.encoding.as_str(), channel.message_encoding.as_str()) {
                ("protobuf", "protobuf") => {
                    let pool = match DescriptorPool::decode(schema.data.as_ref()) {
                        Ok(p) => p,
                        Err(e) => {
                            rec.problems
                                .insert(format!("{topic}: schema does not parse: {e}"));
                            return None;
                        }
                    };
                    let Some(desc) = pool.get_message_by_name(&schema.name) else {
                        rec.problems
                            .insert(format!("{topic}: {} not in its schema", schema.name));
                        return None;
                    };
                    let mut dt = Datatypes::new();
                    datatypes_of_descriptor(&desc, &mut dt);
                    rec.datatypes
                        .insert(topic.clone(), (desc.full_name().to_string(), dt));
                    Some(Decoder::Proto(desc))
                }
                ("jsonschema", "json") => {
                    let parsed = serde_json::from_slice::<Value>(&schema.data)
                        .map_err(|e| e.to_string())
                        .and_then(|s| parse_json_schema(&s, &schema.name));
                    match parsed {
                        Ok(dt) => {
                            rec.datatypes
                                .insert(topic.clone(), (schema.name.clone(), dt));
                            Some(Decoder::Json(schema.name.clone()))
                        }
                        Err(e) => {
                            rec.problems.insert(format!("Error in topic {topic}: {e}"));
                            None
                        }
                    }
                }
                (s, m) => {
                    rec.problems
                        .insert(format!("{topic}: schema encoding {s} with messages in {m}"));
                    None
                }
            }
        });
        let value = match decoder {
            None => continue,
            Some(Decoder::Proto(desc)) => {
                match DynamicMessage::decode(desc.clone(), message.data.as_ref()) {
                    Ok(m) => {
                        let options = SerializeOptions::new()
                            .use_proto_field_name(true)
                            .skip_default_fields(false)
                            .stringify_64_bit_integers(false)
                            .use_enum_numbers(true);
                        match m.serialize_with_options(serde_json::value::Serializer, &options) {
                            Ok(v) => v,
                            Err(e) => {
                                rec.problems.insert(format!("{topic}: {e}"));
                                continue;
                            }
                        }
                    }
                    Err(e) => {
                        rec.problems
                            .insert(format!("{topic}: a message does not decode: {e}"));
                        continue;
                    }
                }
            }
            Some(Decoder::Json(root)) => match serde_json::from_slice::<Value>(&message.data) {
                Ok(v) => {
                    let dt = &rec.datatypes[&topic].1;
                    let mut bad = BTreeSet::new();
                    undeclared(&v, root, dt, "", &mut bad);
                    for b in bad {
                        rec.problems.insert(format!("{topic}: {b}"));
                    }
                    v
                }
                Err(e) => {
                    rec.problems
                        .insert(format!("{topic}: a message is not JSON: {e}"));
                    continue;
                }
            },
        };
        rec.messages.push(Message {
            topic,
            log_time: message.log_time,
            value,
        });
    }
    rec.messages.sort_by_key(|m| m.log_time);
    rec
}

/// The panel's topic-bearing settings: (topic, plot field path if a plot).
fn panel_uses(id: &str, config: &Value) -> Result<Vec<(String, Option<String>)>, String> {
    let kind = id.split('!').next().unwrap_or(id);
    let mut uses = Vec::new();
    match kind {
        "3D" => {
            for (topic, settings) in config["topics"].as_object().into_iter().flatten() {
                if settings["visible"] == true {
                    uses.push((topic.clone(), None));
                }
            }
        }
        "Image" => match config["imageMode"]["imageTopic"].as_str() {
            Some(t) => uses.push((t.to_string(), None)),
            None => return Err(format!("{id}: no imageMode.imageTopic")),
        },
        // The legacy Image panel (Foxglove Studio 1.x; newer viewers migrate it to "Image").
        "ImageViewPanel" => match config["cameraTopic"].as_str() {
            Some(t) => uses.push((t.to_string(), None)),
            None => return Err(format!("{id}: no cameraTopic")),
        },
        "Plot" => {
            for p in config["paths"].as_array().into_iter().flatten() {
                if p["enabled"] == false {
                    continue;
                }
                let value = p["value"]
                    .as_str()
                    .ok_or(format!("{id}: a path has no value"))?;
                if value.contains(['[', '{', '@', '$', '"']) {
                    return Err(format!("{id}: {value}: only plain paths are checked here"));
                }
                let (topic, field) = value
                    .split_once('.')
                    .ok_or(format!("{id}: {value} names no field"))?;
                uses.push((topic.to_string(), Some(field.to_string())));
            }
        }
        "RosOut" => match config["topicToRender"].as_str() {
            Some(t) => uses.push((t.to_string(), None)),
            None => return Err(format!("{id}: no topicToRender")),
        },
        _ => {
            return Err(format!(
                "{id}: panel type {kind} is not known to this check"
            ))
        }
    }
    Ok(uses)
}

/// The type the viewer's path editor finds at `field` (dotted) of `topic`, if it declares it.
fn declared_kind(rec: &Recording, topic: &str, field: &str) -> Option<String> {
    let (root, dt) = rec.datatypes.get(topic)?;
    let mut type_name = root.clone();
    let mut kind = None;
    for segment in field.split('.') {
        let f = dt.get(&type_name)?.iter().find(|f| f.name == segment)?;
        kind = Some(f.kind.clone());
        type_name = f.kind.clone();
    }
    kind
}

fn at_path<'a>(value: &'a Value, field: &str) -> Option<&'a Value> {
    field.split('.').try_fold(value, |v, k| v.get(k))
}

/// The frame tree of the file's `foxglove.FrameTransform`s: child → parent.
fn frame_parents(rec: &Recording) -> BTreeMap<String, String> {
    let mut parents = BTreeMap::new();
    for m in &rec.messages {
        if rec.schemas.get(&m.topic).map(String::as_str) == Some("foxglove.FrameTransform") {
            if let (Some(p), Some(c)) = (
                m.value["parent_frame_id"].as_str(),
                m.value["child_frame_id"].as_str(),
            ) {
                parents.insert(c.to_string(), p.to_string());
            }
        }
    }
    parents
}

fn reaches_world(frame: &str, parents: &BTreeMap<String, String>) -> bool {
    let mut f = frame;
    for _ in 0..=parents.len() {
        if f == "world" {
            return true;
        }
        match parents.get(f) {
            Some(p) => f = p,
            None => return false,
        }
    }
    false
}

/// Every frame named by a message (scene entities, images, transforms) and the layout's
/// `followTf`.
fn named_frames(rec: &Recording, layout: &Value) -> BTreeMap<String, BTreeSet<String>> {
    let mut frames: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for m in &rec.messages {
        let mut add = |f: Option<&str>| {
            if let Some(f) = f.filter(|f| !f.is_empty()) {
                frames
                    .entry(f.to_string())
                    .or_default()
                    .insert(m.topic.clone());
            }
        };
        match rec.schemas.get(&m.topic).map(String::as_str) {
            Some("foxglove.SceneUpdate") => {
                for e in m.value["entities"].as_array().into_iter().flatten() {
                    add(e["frame_id"].as_str());
                }
            }
            Some("foxglove.FrameTransform") => {
                add(m.value["parent_frame_id"].as_str());
                add(m.value["child_frame_id"].as_str());
            }
            Some(_) => add(m.value.get("frame_id").and_then(Value::as_str)),
            None => {}
        }
    }
    for (id, config) in layout["configById"].as_object().into_iter().flatten() {
        if let Some(f) = config["followTf"].as_str() {
            frames
                .entry(f.to_string())
                .or_default()
                .insert(format!("layout {id}"));
        }
    }
    frames
}

/// What the arena holds, from its file: the scene at any seek must show all of it.
#[derive(Debug, Clone)]
pub struct ExpectedScene {
    /// Wall boxes: the 4 border walls and the arena's own.
    pub walls: usize,
    pub obstacles: usize,
    pub targets: Vec<u32>,
}

impl ExpectedScene {
    pub fn of_arena(arena: &spark_rover::sim::Arena) -> Self {
        Self {
            walls: 4 + arena.walls.len(),
            obstacles: arena.obstacles.len(),
            targets: arena.targets.iter().map(|t| t.number).collect(),
        }
    }
}

/// A scene: entity id → the entity without its timestamp.
type Scene = BTreeMap<String, Value>;

/// Applies a `foxglove.SceneUpdate` to `scene` as the 3D panel does: deletions first (type 0
/// by id, 1 everything), then each entity replaces the one of its id.
fn apply(scene: &mut Scene, update: &Value) {
    for d in update["deletions"].as_array().into_iter().flatten() {
        match d["type"].as_i64() {
            Some(1) => scene.clear(),
            _ => {
                if let Some(id) = d["id"].as_str() {
                    scene.remove(id);
                }
            }
        }
    }
    for e in update["entities"].as_array().into_iter().flatten() {
        let mut e = e.clone();
        e.as_object_mut().map(|o| o.remove("timestamp"));
        let id = e["id"].as_str().unwrap_or_default().to_string();
        scene.insert(id, e);
    }
}

/// The findings of [`check`].
#[derive(Debug, Default)]
pub struct Report {
    pub problems: Vec<String>,
    pub lines: Vec<String>,
}

/// Everything above for one file: `controller` picks the layout's panels that do not apply
/// to it (`excepted`: their title must say so), `expected` what every seek must show.
pub fn check(
    path: &Path,
    layout: &Value,
    expected: &ExpectedScene,
    excepted: &[&str],
    controller: &str,
    seeks: usize,
) -> Report {
    let rec = load(path);
    let mut report = Report::default();
    let mut problems: Vec<String> = rec.problems.iter().cloned().collect();
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    report.lines.push(format!(
        "{name} ({controller}): {} messages on {} topics, every one decoded through its embedded schema{}",
        rec.messages.len(),
        rec.datatypes.len(),
        if rec.problems.is_empty() { "" } else { " (with problems)" }
    ));

    // The layout.
    let panels = layout["configById"]
        .as_object()
        .cloned()
        .unwrap_or_default();
    for (id, config) in &panels {
        let uses = match panel_uses(id, config) {
            Ok(u) => u,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        if excepted.contains(&id.as_str()) {
            let title = config["foxglovePanelTitle"]
                .as_str()
                .or(config["lichtblickPanelTitle"].as_str())
                .unwrap_or_default();
            if !title.contains(controller) {
                problems.push(format!(
                    "{id} does not apply to {controller}, and its title {title:?} does not say so"
                ));
            }
            // Excepted means there is nothing to show: no such topic, no such field.
            for (topic, field) in &uses {
                let shown = match field {
                    None => rec.on(topic).next().is_some(),
                    Some(f) => rec.on(topic).any(|m| at_path(&m.value, f).is_some()),
                };
                if shown {
                    let what = field
                        .as_ref()
                        .map_or(topic.clone(), |f| format!("{topic}.{f}"));
                    problems.push(format!(
                        "{id}: excepted for {controller}, yet {what} is there"
                    ));
                }
            }
            report
                .lines
                .push(format!("  {id}: not for {controller} (its title says so)"));
            continue;
        }
        let mut shown = Vec::new();
        for (topic, field) in uses {
            let n = rec.on(&topic).count();
            // One topic of a panel excepted ("PANEL TOPIC"): it has nothing to show.
            if excepted.contains(&format!("{id} {topic}").as_str()) {
                if n > 0 {
                    problems.push(format!(
                        "{id}: {topic} excepted for {controller}, yet it is there"
                    ));
                } else {
                    shown.push(format!("{topic} (none for {controller})"));
                }
                continue;
            }
            if n == 0 {
                problems.push(format!("{id}: topic {topic} has no message"));
                continue;
            }
            match field {
                None => shown.push(format!("{topic} ({n} messages)")),
                Some(field) => {
                    match declared_kind(&rec, &topic, &field).as_deref() {
                        Some("float64") | Some("uint32") => {}
                        Some(k) => {
                            problems.push(format!("{id}: {topic}.{field} is {k}, not a number"))
                        }
                        None => problems.push(format!(
                            "{id}: {topic}.{field} is not declared in the topic's schema"
                        )),
                    }
                    let valued = rec
                        .on(&topic)
                        .filter(|m| at_path(&m.value, &field).is_some_and(Value::is_number))
                        .count();
                    if valued != n {
                        problems.push(format!(
                            "{id}: {topic}.{field} gives a value in {valued} of {n} messages"
                        ));
                    }
                    shown.push(format!("{topic}.{field} {valued}/{n}"));
                }
            }
        }
        report.lines.push(format!("  {id}: {}", shown.join(", ")));
    }

    // The frames.
    let parents = frame_parents(&rec);
    let frames = named_frames(&rec, layout);
    let mut outside = 0;
    for (frame, users) in &frames {
        if !reaches_world(frame, &parents) {
            outside += 1;
            problems.push(format!(
                "frame {frame} (used by {}) is in no transform tree rooted at world",
                users.iter().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    report.lines.push(format!(
        "  frames named: {}; {outside} outside the tree rooted at world",
        frames.keys().cloned().collect::<Vec<_>>().join(", ")
    ));

    // The first trajectory.
    let first_trajectory = rec.on("/rover/trajectory").next();
    if let Some(first) = first_trajectory {
        let points = first.value["entities"][0]["lines"][0]["points"]
            .as_array()
            .map_or(0, Vec::len);
        if points < 2 {
            problems.push(format!("the first /rover/trajectory has {points} point(s)"));
        }
    }

    // Seeks.
    let (Some(start), Some(end)) = (
        rec.messages.first().map(|m| m.log_time),
        rec.messages.last().map(|m| m.log_time),
    ) else {
        problems.push("no messages".into());
        report.problems = problems;
        return report;
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
    let mut times: Vec<u64> = (0..seeks).map(|_| rng.random_range(start..=end)).collect();
    times.sort_unstable();
    let mut complete = 0;
    for &t in &times {
        let mut bad = Vec::new();
        let last = |topic: &str| rec.on(topic).take_while(|m| m.log_time <= t).last();
        // What the 3D panel shows after the seek: the last /arena message alone.
        let mut seen = Scene::new();
        if let Some(m) = last("/arena") {
            apply(&mut seen, &m.value);
        }
        // What it shows when played from the start up to t.
        let mut played = Scene::new();
        for m in rec.on("/arena").take_while(|m| m.log_time <= t) {
            apply(&mut played, &m.value);
        }
        let mut want: Vec<String> = vec!["floor".into(), "walls".into()];
        want.extend((0..expected.obstacles).map(|i| format!("obstacle/{i}")));
        want.extend(expected.targets.iter().map(|n| format!("target/{n}")));
        let missing: Vec<&String> = want.iter().filter(|id| !seen.contains_key(*id)).collect();
        if !missing.is_empty() {
            bad.push(format!("/arena lacks {missing:?}"));
        }
        let walls = seen
            .get("walls")
            .and_then(|w| w["cubes"].as_array())
            .map_or(0, Vec::len);
        if walls != expected.walls {
            bad.push(format!("{walls} wall boxes of {}", expected.walls));
        }
        if seen != played {
            let differ: Vec<&String> = played
                .keys()
                .chain(seen.keys())
                .filter(|k| seen.get(*k) != played.get(*k))
                .collect::<BTreeSet<_>>()
                .into_iter()
                .collect();
            bad.push(format!(
                "the seek shows {differ:?} otherwise than playing does"
            ));
        }
        for topic in ["/tf", "/rover", "/sensors/rays"] {
            if last(topic).is_none() {
                bad.push(format!("no {topic}"));
            }
        }
        if first_trajectory.is_some_and(|f| f.log_time <= t) {
            let points = last("/rover/trajectory")
                .and_then(|m| {
                    m.value["entities"][0]["lines"][0]["points"]
                        .as_array()
                        .map(Vec::len)
                })
                .unwrap_or(0);
            if points < 2 {
                bad.push(format!("the trajectory has {points} point(s)"));
            }
        }
        if bad.is_empty() {
            complete += 1;
        } else {
            problems.push(format!(
                "seek to {:.3} s: {}",
                t as f64 * 1e-9,
                bad.join("; ")
            ));
        }
    }
    report.lines.push(format!(
        "  {complete} of {} seeks ({:.1}–{:.1} s) show floor, {} wall boxes, {} obstacles, targets {:?}, as played",
        times.len(),
        times.first().copied().unwrap_or(0) as f64 * 1e-9,
        times.last().copied().unwrap_or(0) as f64 * 1e-9,
        expected.walls,
        expected.obstacles,
        expected.targets
    ));
    report.problems = problems;
    report
}

/// The file's [`spark_rover::record::METADATA_NAME`] metadata record.
pub fn metadata(path: &Path) -> BTreeMap<String, String> {
    let data = std::fs::read(path).unwrap();
    for record in mcap::read::LinearReader::new(&data).unwrap() {
        if let mcap::records::Record::Metadata(m) = record.unwrap() {
            if m.name == spark_rover::record::METADATA_NAME {
                return m.metadata;
            }
        }
    }
    panic!("{}: no metadata record", path.display());
}
