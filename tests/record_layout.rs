//! The shipped Foxglove layout points at topics and fields the recorder writes.

use spark_rover::record::{synthetic, topics};

#[test]
fn the_layout_refers_to_recorded_topics_and_scalars() {
    let text = include_str!("../assets/foxglove-layout.json");
    let layout: serde_json::Value = serde_json::from_str(text).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let frame = synthetic::frame(1);
    let mut plotted = 0;
    for (id, config) in panels {
        if let Some(t) = config["topics"].as_object() {
            for topic in t.keys() {
                assert!(topics::ALL.contains(&topic.as_str()), "{id}: {topic}");
            }
        }
        if let Some(paths) = config["paths"].as_array() {
            for p in paths {
                let value = p["value"].as_str().unwrap();
                let field = value
                    .strip_prefix(&format!("{}.", topics::SCALARS))
                    .unwrap_or_else(|| panic!("{id}: {value}"));
                assert!(frame.scalars.contains_key(field), "{id}: {field}");
                plotted += 1;
            }
        }
    }
    assert_eq!(plotted, 5);
    assert_eq!(
        panels["Image!pattern"]["imageMode"]["imageTopic"],
        topics::PATTERN
    );
    assert_eq!(panels["RosOut!events"]["topicToRender"], topics::EVENTS);
    assert_eq!(panels["3D!arena"]["followTf"], "rover");
}
