#!/usr/bin/env python3
"""Optional check of a spark-rover recording with Foxglove's published Python packages.

Decodes every message of FILE.mcap: protobuf channels with the schema carried in the file
(mcap-protobuf-support) and again with the `foxglove_schemas_protobuf` classes Foxglove
publishes, JSON channels against their JSON schema's top-level shape. Not part of the build
or the tests; needs `pip install mcap mcap-protobuf-support foxglove-schemas-protobuf`.

    python3 tools/check_recording.py FILE.mcap
"""
import collections
import importlib
import json
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

FOXGLOVE = {
    "foxglove.SceneUpdate": "SceneUpdate",
    "foxglove.FrameTransform": "FrameTransform",
    "foxglove.RawImage": "RawImage",
    "foxglove.Log": "Log",
}


def published_class(name):
    short = FOXGLOVE[name]
    module = importlib.import_module(f"foxglove_schemas_protobuf.{short}_pb2")
    return getattr(module, short)


def main(path):
    counts = collections.Counter()
    last_time = -1
    factory = DecoderFactory()
    decoders = {}
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes, "no summary / chunk index"
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert message.log_time >= last_time, "log time went back"
            last_time = message.log_time
            if schema.encoding == "protobuf":
                dec = decoders.setdefault(channel.id, factory.decoder_for(channel.message_encoding, schema))
                from_file = dec(message.data)
                cls = published_class(schema.name)
                published = cls()
                published.ParseFromString(message.data)
                assert published.SerializeToString() == from_file.SerializeToString()
                if schema.name == "foxglove.RawImage":
                    assert len(published.data) == published.step * published.height
                if schema.name == "foxglove.Log":
                    t = published.timestamp
                    assert t.seconds * 1_000_000_000 + t.nanos == message.log_time
            elif schema.encoding == "jsonschema":
                assert channel.message_encoding == "json"
                js = json.loads(schema.data)
                doc = json.loads(message.data)
                assert js["type"] == "object" and isinstance(doc, dict)
                for key in js.get("properties", {}):
                    assert key in doc, (channel.topic, key)
            else:
                raise AssertionError(f"unexpected schema encoding {schema.encoding}")
            counts[(channel.topic, schema.name)] += 1
    for (topic, name), n in sorted(counts.items()):
        print(f"{topic:<22} {n:>7}  {name}")
    print("metadata:", metadata)
    print(f"OK: {sum(counts.values())} messages decoded")


if __name__ == "__main__":
    main(sys.argv[1])
