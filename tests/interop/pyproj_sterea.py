"""PROJ (through pyproj) as the oracle for survfuse's system plane.
stdin: {"lat_0": .., "lon_0": .., "points": [[lat, lon], ...], "plane": [[x, y], ...]}
stdout: {"forward": [[x, y], ...], "inverse": [[lat, lon], ...]}"""
import json
import sys

from pyproj import CRS, Transformer

req = json.load(sys.stdin)
crs = CRS.from_proj4(
    f"+proj=sterea +lat_0={req['lat_0']} +lon_0={req['lon_0']} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
)
fwd = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
inv = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
forward = [list(fwd.transform(lon, lat)) for lat, lon in req["points"]]
inverse = [[lat, lon] for lon, lat in (inv.transform(x, y) for x, y in req["plane"])]
json.dump({"forward": forward, "inverse": inverse, "proj": __import__("pyproj").proj_version_str}, sys.stdout)
