"""Independent readers of survfuse bags, for tests/bag.rs.

  bag_peer.py rosbags BAG MSG_DIR   every message through the `rosbags` package (types
                                    registered from msg/*.msg), as JSON lines, then a summary
  bag_peer.py mcap FILE             the `mcap` package's reader with CRC checks: summary and
                                    per-topic counts, as one JSON object
  bag_peer.py mcap-partial FILE     messages the `mcap` stream reader gets from a file that
                                    may be cut short, until it stops, as one JSON object
  bag_peer.py write OUT MSG_DIR AST rosbag2 (version 9, MCAP) bag written by `rosbags`: the
                                    datagrams of a raw ASTERIX file on /asterix/packets, and
                                    std_msgs/String on /chatter
"""

import json
import sys
from pathlib import Path


def to_plain(v, store=None):
    """A message as plain JSON values: its fields (with a type store: not its constants)."""
    import dataclasses

    import numpy as np

    if isinstance(v, np.ndarray):
        return [to_plain(x, store) for x in v.tolist()]
    if isinstance(v, (list, tuple)):
        return [to_plain(x, store) for x in v]
    if dataclasses.is_dataclass(v):
        names = [k for k in v.__dataclass_fields__ if k != "__msgtype__"]
        if store is not None and hasattr(v, "__msgtype__"):
            names = [name for name, _ in store.fielddefs[v.__msgtype__][1]]
        return {k: to_plain(getattr(v, k), store) for k in names}
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    return v


def rosbags(bag, msg_dir):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(Path(msg_dir).glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"survfuse_msgs/msg/{f.stem}"))
    store.register(types)
    counts = {}
    hashes = {}
    with Reader(bag) as reader:
        # a topic recorded with no message counts as 0, as metadata.yaml says
        counts = {c.topic: 0 for c in reader.connections}
        for c in reader.connections:
            hashes[c.topic] = {"metadata": c.digest, "rosbags": store.hash_rihs01(c.msgtype)}
        for conn, t, raw in reader.messages():
            msg = store.deserialize_cdr(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            print(json.dumps({"topic": conn.topic, "log_time_ns": t,
                              "message": to_plain(msg, store)}))
        meta = {c.topic: c.msgcount for c in reader.connections}
        print(json.dumps({"summary": {"counts": counts, "metadata_counts": meta, "hashes": hashes,
                                      "message_count": reader.message_count,
                                      "duration_ns": reader.duration}}))


def mcap_check(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        r = make_reader(f, validate_crcs=True)
        header = r.get_header()
        summary = r.get_summary()
        # every channel of the summary, with no message: 0
        counts = {c.topic: 0 for c in summary.channels.values()}
        for schema, channel, message in r.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        schemas = {s.name: s.encoding for s in summary.schemas.values()}
        channels = {c.topic: {"encoding": c.message_encoding, "metadata": dict(c.metadata)}
                    for c in summary.channels.values()}
        print(json.dumps({
            "profile": header.profile, "counts": counts, "schemas": schemas, "channels": channels,
            "chunks": len(summary.chunk_indexes),
            "compression": sorted({c.compression for c in summary.chunk_indexes}),
            "statistics_count": summary.statistics.message_count,
        }))


def mcap_partial(path):
    from mcap.records import Channel, Chunk, Message
    from mcap.stream_reader import StreamReader

    n = 0
    sequences = []
    error = None
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=False, validate_crcs=True).records:
                if isinstance(record, Message):
                    n += 1
        except Exception as e:  # the file is cut short: stop where the reader stops
            error = f"{type(e).__name__}: {e}"
    print(json.dumps({"messages": n, "error": error}))


def write(out, msg_dir, ast):
    import numpy as np
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(Path(msg_dir).glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"survfuse_msgs/msg/{f.stem}"))
    store.register(types)
    Packet = store.types["survfuse_msgs/msg/AsterixPacket"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    String = store.types["std_msgs/msg/String"]
    data = Path(ast).read_bytes()
    t0 = 1_772_438_400 * 10**9
    n = 0
    with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        pc = w.add_connection("/asterix/packets", "survfuse_msgs/msg/AsterixPacket", typestore=store)
        sc = w.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        pos = 0
        while pos + 3 <= len(data):
            ln = int.from_bytes(data[pos + 1:pos + 3], "big")
            t = t0 + n * 250_000_000
            msg = Packet(header=Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9), frame_id=""),
                         source="rosbags", sequence=n,
                         data=np.frombuffer(data[pos:pos + ln], dtype=np.uint8))
            w.write(pc, t, store.serialize_cdr(msg, "survfuse_msgs/msg/AsterixPacket"))
            if n % 100 == 0:
                w.write(sc, t, store.serialize_cdr(String(data=f"hello {n}"), "std_msgs/msg/String"))
            pos += ln
            n += 1
    print(json.dumps({"packets": n}))


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "rosbags":
        rosbags(sys.argv[2], sys.argv[3])
    elif mode == "mcap":
        mcap_check(sys.argv[2])
    elif mode == "mcap-partial":
        mcap_partial(sys.argv[2])
    elif mode == "write":
        write(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit(f"unknown mode {mode}")
