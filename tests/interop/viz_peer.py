"""Independent reader of survfuse .rrd files, for tests/viz.rs: the Python rerun-sdk of the
same version as the Rust crate.

  viz_peer.py RRD    `rerun rrd verify`, then, as one JSON object: the stores (recordings,
                     blueprints), rows per entity path (temporal chunks, from the chunk
                     reader), the last value of every `latency/*` series and the last
                     `tracks` table (Markdown, when there is one) read back through a local
                     catalog server (rr.server.Server on 127.0.0.1)
"""

import json
import os
import subprocess
import sys
from pathlib import Path

# Rerun's tools send usage analytics unless told not to; this machine must not talk to
# anything but itself
os.environ["CI"] = "1"


def main(path):
    import rerun as rr

    rerun_bin = Path(sys.executable).with_name("rerun")
    v = subprocess.run([str(rerun_bin), "rrd", "verify", path], capture_output=True, text=True)
    if v.returncode != 0:
        print(json.dumps({"verify": False, "stderr": v.stderr[-4000:]}))
        return 1

    reader = rr.experimental.RrdReader(path)
    recordings = [s.application_id for s in reader.recordings()]
    blueprints = [s.application_id for s in reader.blueprints()]
    rows = {}
    static = {}
    for chunk in reader.stream():
        e = chunk.entity_path
        if chunk.is_static:
            static[e] = static.get(e, 0) + chunk.num_rows
        else:
            rows[e] = rows.get(e, 0) + chunk.num_rows

    # the last UL of each aircraft, through the catalog server and datafusion
    latency = {}
    server = rr.server.Server(host="127.0.0.1", datasets={"survfuse": [path]})
    try:
        ds = server.client().get_dataset("survfuse")
        table = ds.filter_contents(["/latency/**"]).reader(index="time").to_arrow_table()
        for name in table.column_names:
            if not name.endswith(":Scalars:scalars") or name.count("/") != 2:
                continue
            entity = name.split(":")[0]
            values = [v for v in table.column(name).to_pylist() if v]
            if values:
                latency[entity] = values[-1][0]
        tracks_table = None
        if "/tracks" in rows:
            t = ds.filter_contents(["/tracks"]).reader(index="time").to_arrow_table()
            for name in t.column_names:
                if name.startswith("/tracks:") and name.endswith(":text"):
                    docs = [v for v in t.column(name).to_pylist() if v]
                    if docs:
                        tracks_table = docs[-1][0]
    finally:
        server.shutdown()

    print(json.dumps({"verify": True, "recordings": recordings, "blueprints": blueprints,
                      "rows": rows, "static": static, "latency": latency,
                      "tracks_table": tracks_table}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
