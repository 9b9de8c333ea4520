"""An independent DDS peer (Eclipse Cyclone DDS) for survfuse's node set.

Its Python types are generated from msg/*.msg (no second copy of the definitions), named as
ROS 2 names them on the wire (survfuse_msgs::msg::dds_::Name_, std_msgs::msg::dds_::Header_,
builtin_interfaces::msg::dds_::Time_), all final (XCDR1). Cyclone is confined to loopback:
interface 127.0.0.1, multicast off, unicast peer 127.0.0.1.

  cyclone_peer.py MSG_DIR DOMAIN listen SECONDS
      subscribes rt/surveillance/adsb/latency, rt/surveillance/radar/bias and
      rt/surveillance/status; prints one JSON object per sample; stops when it has seen the
      end of stream of adsb_latency_corrector, or after SECONDS.
  cyclone_peer.py MSG_DIR DOMAIN publish FILE SECONDS
      publishes FILE (raw ASTERIX) block by block as AsterixPacket on rt/asterix/packets once
      a reader matches, then a StreamStatus end of stream as node "replay".
"""
import dataclasses
import json
import os
import sys
import time

os.environ["CYCLONEDDS_URI"] = (
    "<CycloneDDS><Domain id='any'><General><Interfaces><NetworkInterface address='127.0.0.1'/>"
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address='127.0.0.1'/></Peers></Discovery></Domain></CycloneDDS>"
)

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import make_idl_struct  # noqa: E402
import cyclonedds.idl.types as t  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

PRIMITIVES = {
    "bool": bool, "byte": t.byte, "char": t.char, "int8": t.int8, "uint8": t.uint8,
    "int16": t.int16, "uint16": t.uint16, "int32": t.int32, "uint32": t.uint32,
    "int64": t.int64, "uint64": t.uint64, "float32": t.float32, "float64": t.float64, "string": str,
}


def parse(text):
    fields = []
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if not line:
            continue
        ty, name = line.split()[:2]
        if "=" in name:
            continue
        fields.append((ty, name))
    return fields


def load_types(msg_dir):
    defs = {
        "builtin_interfaces/Time": parse("int32 sec\nuint32 nanosec\n"),
        "builtin_interfaces/Duration": parse("int32 sec\nuint32 nanosec\n"),
        "std_msgs/Header": parse("builtin_interfaces/Time stamp\nstring frame_id\n"),
    }
    for f in sorted(os.listdir(msg_dir)):
        if f.endswith(".msg"):
            defs["survfuse_msgs/" + f[:-4]] = parse(open(os.path.join(msg_dir, f)).read())
    classes = {}

    def resolve(full):
        if full in classes:
            return classes[full]
        pkg, name = full.split("/")
        annotations = {}
        for ty, fname in defs[full]:
            base, arr = (ty.split("[", 1) + [None])[:2]
            if base == "Header":
                base = "std_msgs/Header"
            if base in PRIMITIVES:
                py = PRIMITIVES[base]
            else:
                py = resolve(base if "/" in base else pkg + "/" + base)
            if arr is not None:
                n = arr.rstrip("]")
                py = t.sequence[py] if n == "" or n.startswith("<=") else t.array[py, int(n)]
            annotations[fname] = py
        cls = make_idl_struct(name + "_", f"{pkg}::msg::dds_::{name}_", annotations)
        classes[full] = cls
        return cls

    for full in defs:
        resolve(full)
    return classes


def as_dict(sample):
    def conv(v):
        if dataclasses.is_dataclass(v):
            return {f.name: conv(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, (list, tuple)):
            return [conv(x) for x in v]
        if isinstance(v, bytes):
            return list(v)
        return v
    return conv(sample)


def qos(latched=False, depth=1000):
    return Qos(
        Policy.Reliability.Reliable(duration(seconds=5)),
        Policy.History.KeepLast(depth),
        Policy.Durability.TransientLocal if latched else Policy.Durability.Volatile,
    )


def listen(types, domain, seconds):
    dp = DomainParticipant(domain)
    readers = {
        "latency": DataReader(dp, Topic(dp, "rt/surveillance/adsb/latency", types["survfuse_msgs/LatencyEstimate"]), qos=qos()),
        "bias": DataReader(dp, Topic(dp, "rt/surveillance/radar/bias", types["survfuse_msgs/SensorBias"]), qos=qos(latched=True, depth=1)),
        "status": DataReader(dp, Topic(dp, "rt/surveillance/status", types["survfuse_msgs/StreamStatus"]), qos=qos(depth=100)),
    }
    print(json.dumps({"ready": True}), flush=True)
    end = time.time() + seconds
    done_at = None
    while time.time() < end:
        got = False
        for kind, r in readers.items():
            for s in r.take(N=100):
                got = True
                d = as_dict(s)
                print(json.dumps({"topic": kind, "sample": d}), flush=True)
                if kind == "status" and d["end_of_stream"] and d["node"].endswith("adsb_latency_corrector") and done_at is None:
                    done_at = time.time()
        if done_at is not None and time.time() - done_at > 1.0:
            break
        if not got:
            time.sleep(0.02)


def publish(types, domain, path, seconds):
    dp = DomainParticipant(domain)
    Packet = types["survfuse_msgs/AsterixPacket"]
    Status = types["survfuse_msgs/StreamStatus"]
    Header = types["std_msgs/Header"]
    Time = types["builtin_interfaces/Time"]
    w = DataWriter(dp, Topic(dp, "rt/asterix/packets", Packet), qos=qos(depth=100000))
    ws = DataWriter(dp, Topic(dp, "rt/surveillance/status", Status), qos=qos(depth=100))
    end = time.time() + seconds
    while time.time() < end and len(w.get_matched_subscriptions()) < 1:
        time.sleep(0.05)
    if not w.get_matched_subscriptions():
        sys.exit("no survfuse reader matched rt/asterix/packets")
    time.sleep(0.5)
    data = open(path, "rb").read()
    pos, n = 0, 0
    while pos + 3 <= len(data):
        ln = int.from_bytes(data[pos + 1:pos + 3], "big")
        w.write(Packet(header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""), source="cyclone_peer", sequence=n, data=list(data[pos:pos + ln])))
        pos += ln
        n += 1
    status = Status(
        header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""), node="replay", topics_in=[], counts_in=[],
        topics_out=["/asterix/packets"], counts_out=[n], first_activity=Time(sec=0, nanosec=0), last_activity=Time(sec=0, nanosec=0), dropped=0, errors=0, progress=1.0, end_of_stream=True, message="cyclone peer done",
    )
    for _ in range(6):
        ws.write(status)
        time.sleep(0.5)
    print(json.dumps({"published": n}), flush=True)


if __name__ == "__main__":
    types = load_types(sys.argv[1])
    domain = int(sys.argv[2])
    if sys.argv[3] == "listen":
        listen(types, domain, float(sys.argv[4]))
    elif sys.argv[3] == "publish":
        publish(types, domain, sys.argv[4], float(sys.argv[5]))
    else:
        sys.exit("usage: cyclone_peer.py MSG_DIR DOMAIN listen SECONDS | publish FILE SECONDS")
