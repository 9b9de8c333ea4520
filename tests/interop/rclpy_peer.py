"""A real ROS 2 node (rclpy, rmw_fastrtps_cpp) using the survfuse_msgs Python types that
rosidl generated from msg/*.msg in a colcon build (see ros2_workspace.py).

Fast DDS is confined to loopback by the profile ros2_workspace.py writes (UDPv4 on
127.0.0.1 only, no multicast, unicast peer 127.0.0.1), and ROS_AUTOMATIC_DISCOVERY_RANGE is
LOCALHOST.

  rclpy_peer.py listen SECONDS TOPICS_JSON
      TOPICS_JSON: [[topic, type, depth, latched, publishers], ...] (survfuse's topic table
      and how many writers each topic has in the run).
      Subscribes to every topic; once each subscription has matched its publishers (the
      reader's side of discovery: a volatile reader drops what a writer sends before), it
      announces itself on /surveillance/status as node "rclpy_listener" (a StreamStatus
      listing the topics it reads, so that survfuse's nodes, given it as a peer, wait until
      their writers have matched its readers before they send), and stops
      once every survfuse node that published has sent its end of stream and every message
      its final status counts has arrived (or after SECONDS). Prints one JSON object:
      per topic the number of messages and the first one; every LatencyEstimate and
      SensorBias; every final StreamStatus; the track numbers seen; and, to check the
      standard outputs against the reports they come from, every corrected ADS-B report,
      NavSatFix and traffic message, and the markers by namespace.
      Types: survfuse_msgs by name, standard ones as pkg/msg/Type (their wheels' Python
      types: sensor_msgs, visualization_msgs).
  rclpy_peer.py publish FILE SECONDS
      publishes FILE (raw ASTERIX) block by block as AsterixPacket on /asterix/packets once a
      reader matches, then an end of stream as node "replay".
"""
import importlib
import json
import sys
import time

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

import survfuse_msgs.msg as smsg


def qos(depth, latched):
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def msg_type(name):
    """survfuse_msgs/<Name> by its name, any other message as pkg/msg/Name."""
    if "/" not in name:
        return getattr(smsg, name)
    pkg, _, ty = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), ty)


def to_dict(m):
    if hasattr(m, "get_fields_and_field_types"):
        return {f: to_dict(getattr(m, f)) for f in m.get_fields_and_field_types()}
    if isinstance(m, (bytes, bytearray)):
        return list(m)
    if hasattr(m, "tolist"):  # numpy arrays of fixed-size numeric fields
        return m.tolist()
    if isinstance(m, (list, tuple)):
        return [to_dict(x) for x in m]
    return m


def status(node_name, topics_in, eos, message):
    s = smsg.StreamStatus()
    s.node = node_name
    s.topics_in = list(topics_in)
    s.counts_in = [0] * len(topics_in)
    s.end_of_stream = eos
    s.message = message
    return s


def listen(seconds, topics):
    node = rclpy.create_node("rclpy_listener")
    counts = {t[0]: 0 for t in topics}
    first = {}
    latency, bias, tracks = [], [], set()
    finals = {}
    corrected, fixes, traffic = [], [], []
    markers = {}

    data_at = []

    def on(topic):
        def cb(m):
            counts[topic] += 1
            if not data_at and topic != "/surveillance/status":
                data_at.append(time.time())
            if topic not in first:
                first[topic] = to_dict(m)
            if isinstance(m, smsg.LatencyEstimate):
                latency.append(to_dict(m))
            elif isinstance(m, smsg.SensorBias):
                bias.append(to_dict(m))
            elif isinstance(m, smsg.SystemTrack):
                tracks.add(m.track_number)
            elif isinstance(m, smsg.CorrectedAdsbReport):
                corrected.append(to_dict(m))
            elif isinstance(m, smsg.AdsbVehicle):
                traffic.append(to_dict(m))
            elif topic == "/surveillance/adsb/fix":
                fixes.append(to_dict(m))
            elif topic == "/surveillance/markers":
                for k in m.markers:
                    e = markers.setdefault(k.ns, {"count": 0, "ids": set(), "actions": set(),
                                                  "types": set(), "texts": set()})
                    e["count"] += 1
                    e["ids"].add(k.id)
                    e["actions"].add(k.action)
                    e["types"].add(k.type)
                    if k.text:
                        e["texts"].add(k.text)
            elif isinstance(m, smsg.StreamStatus) and m.end_of_stream and m.node != "rclpy_listener":
                finals[m.node] = to_dict(m)
        return cb

    subs = {
        t: (node.create_subscription(msg_type(ty), t, on(t), qos(depth, latched)), writers)
        for t, ty, depth, latched, writers in topics
    }
    announce = node.create_publisher(smsg.StreamStatus, "/surveillance/status", qos(100, False))
    names = [t[0] for t in topics]
    end = time.time() + seconds
    matched_by = time.time() + 60
    while True:
        short = {t: (s.get_publisher_count(), n) for t, (s, n) in subs.items()
                 if s.get_publisher_count() < n}
        if not short:
            break
        if time.time() > matched_by:
            print(f"rclpy_listener: publishers not matched after 60 s: {short}", file=sys.stderr)
            break
        rclpy.spin_once(node, timeout_sec=0.05)
    next_announce = 0.0
    done_at = None
    while time.time() < end:
        # announced for start-up matching only: once data flows it would keep the nodes'
        # "nothing more came" end-of-stream timers from running out
        if time.time() >= next_announce and (not data_at or time.time() - data_at[0] < 1.0):
            announce.publish(status("rclpy_listener", names, False, "listening"))
            next_announce = time.time() + 0.3
        rclpy.spin_once(node, timeout_sec=0.05)
        if done_at is None and finals and all_arrived(finals, counts):
            done_at = time.time()
        if done_at is not None and time.time() - done_at > 1.0:
            break
    out = {
        "counts": counts,
        "first": first,
        "latency": latency,
        "sensor_bias": bias,
        "finals": finals,
        "track_numbers": sorted(tracks),
        "corrected_adsb": corrected,
        "fixes": fixes,
        "traffic": traffic,
        "markers": {ns: {k: (sorted(v) if isinstance(v, set) else v) for k, v in e.items()}
                    for ns, e in markers.items()},
    }
    print(json.dumps(out), flush=True)
    del subs
    node.destroy_node()


def all_arrived(finals, counts):
    """Every message the ended nodes say they published has arrived, and the nodes that
    publish the last results (the corrector, the tracker, the standard outputs) have ended."""
    names = {n.split("/")[-1] for n in finals}
    if not {"adsb_latency_corrector", "fusion_tracker", "standard_outputs"} <= names:
        return False
    for f in finals.values():
        for t, n in zip(f["topics_out"], f["counts_out"]):
            if t in counts and t != "/surveillance/status" and counts[t] < n:
                return False
    return True


def publish(path, seconds):
    node = rclpy.create_node("rclpy_publisher")
    w = node.create_publisher(smsg.AsterixPacket, "/asterix/packets", qos(100000, False))
    ws = node.create_publisher(smsg.StreamStatus, "/surveillance/status", qos(100, False))
    end = time.time() + seconds
    while time.time() < end and w.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    if w.get_subscription_count() < 1:
        sys.exit("no survfuse reader matched /asterix/packets")
    time.sleep(0.5)
    data = open(path, "rb").read()
    pos, n = 0, 0
    while pos + 3 <= len(data):
        ln = int.from_bytes(data[pos + 1:pos + 3], "big")
        m = smsg.AsterixPacket()
        m.source = "rclpy_peer"
        m.sequence = n
        m.data = data[pos:pos + ln]
        w.publish(m)
        pos += ln
        n += 1
    s = status("replay", [], True, "rclpy peer done")
    s.topics_out = ["/asterix/packets"]
    s.counts_out = [n]
    s.progress = 1.0
    for _ in range(6):
        ws.publish(s)
        rclpy.spin_once(node, timeout_sec=0.5)
    print(json.dumps({"published": n}), flush=True)
    node.destroy_node()


if __name__ == "__main__":
    rclpy.init()
    try:
        if sys.argv[1] == "listen":
            listen(float(sys.argv[2]), json.loads(sys.argv[3]))
        elif sys.argv[1] == "publish":
            publish(sys.argv[2], float(sys.argv[3]))
        else:
            sys.exit("usage: rclpy_peer.py listen SECONDS TOPICS_JSON | publish FILE SECONDS")
    finally:
        rclpy.try_shutdown()
