#!/usr/bin/env python3
"""Writes the committed seed corpora of fuzz/corpus/ (fuzz/README.md): small inputs in
the shapes the readers meet, taken from the project's test inputs and examples and
written here in every encoding a reader has. Real files from ../shared/data are not
copied into the tree: scripts/fuzz.sh adds them to the working corpus when present.
Run from anywhere: python3 fuzz/make_seeds.py"""
import json
import os
import shutil
import sqlite3
import struct
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def copy(target, src, name=None):
    with open(os.path.join(ROOT, src), "rb") as f:
        put(target, name or os.path.basename(src), f.read())


POINTS = [(0.0, 0.0, 0.0, 10.0), (1.0, 0.5, -0.25, 20.0), (2.5, 1.0, 3.0, 30.0), (-1.0, 4.0, 0.125, 40.0)]


def ply_points():
    head = "ply\nformat {fmt} 1.0\ncomment seed\nelement vertex 4\nproperty float x\nproperty float y\n" \
           "property float z\nproperty float intensity\n"
    put("points_ply", "ascii.ply", head.format(fmt="ascii") + "end_header\n" +
        "".join("%g %g %g %g\n" % p for p in POINTS))
    body = b"".join(struct.pack("<4f", *p) for p in POINTS)
    put("points_ply", "binary_le.ply", (head.format(fmt="binary_little_endian") + "end_header\n").encode() + body)
    body = b"".join(struct.pack(">4f", *p) for p in POINTS)
    put("points_ply", "binary_be.ply", (head.format(fmt="binary_big_endian") + "end_header\n").encode() + body)
    # A face element after the vertices, doubles and a uchar, as meshes and scanners write.
    put("points_ply", "faces_doubles.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
        "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 255\n1 0 0 0\n0 1 0 7\n3 0 1 2\n")
    put("points_ply", "normals.ply",
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\nend_header\n1 2 3 0 0 1\nnan 2 3 0 1 0\n")


def lzf_literals(data):
    """LZF as literal runs only (control byte n < 32: n + 1 literal bytes follow)."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_points():
    head = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n" \
           "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA {data}\n"
    put("points_pcd", "ascii.pcd", head.format(data="ascii") + "".join("%g %g %g %g\n" % p for p in POINTS))
    body = b"".join(struct.pack("<4f", *p) for p in POINTS)
    put("points_pcd", "binary.pcd", head.format(data="binary").encode() + body)
    # binary_compressed: sizes, then the LZF of the field-major (SoA) data.
    soa = b"".join(struct.pack("<4f", *[p[k] for p in POINTS]) for k in range(4))
    comp = lzf_literals(soa)
    put("points_pcd", "binary_compressed.pcd",
        head.format(data="binary_compressed").encode() + struct.pack("<II", len(comp), len(soa)) + comp)
    # An organized cloud with a NaN point and an rgb field, as PCL writes them.
    put("points_pcd", "organized_rgb.pcd",
        "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\n"
        "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n1 2 3 4278190080\nnan nan nan 0\n4 5 6 1\n7 8 9 2\n")


def xyz_points():
    put("points_xyz", "plain.xyz", "".join("%g %g %g\n" % p[:3] for p in POINTS))
    put("points_xyz", "intensity_comments.xyz", "# x y z intensity\n" +
        "".join("%g,%g,%g,%g\n" % p for p in POINTS) + "\n")


def maps():
    for f in sorted(os.listdir(os.path.join(ROOT, "test/data/maps"))):
        copy("site_map_geojson", "test/data/maps/" + f)
    copy("site_map_geojson", "examples/hallway/site.geojson", "hallway.geojson")
    copy("site_map_geojson", "test/data/mission_site/site.geojson", "mission_site.geojson")
    ring = lambda x, y, w, h: [[x, y], [x + w, y], [x + w, y + h], [x, y + h], [x, y]]
    put("site_map_geojson", "multipolygon_overlap.geojson", json.dumps({
        "type": "FeatureCollection", "features": [
            {"type": "Feature", "id": 7, "properties": {"kind": "building", "height": "12 m", "name": "A"},
             "geometry": {"type": "MultiPolygon", "coordinates": [[ring(0, 0, 10, 10), ring(2, 2, 2, 2)[::-1]],
                                                                   [ring(20, 0, 5, 5)]]}},
            {"type": "Feature", "properties": {"kind": "obstacle", "id": "o"},
             "geometry": {"type": "Polygon", "coordinates": [ring(5, 5, 10, 10)]}},
            {"type": "Feature", "properties": {"kind": "site"},
             "geometry": {"type": "Polygon", "coordinates": [ring(-20, -20, 70, 50)]}},
            {"type": "Feature", "properties": {"kind": "keepout"}, "geometry": None}]}))

    def osm(nodes, body):
        head = '<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="seed">\n' \
               ' <bounds minlat="65.0570" minlon="25.4620" maxlat="65.0617" maxlon="25.4732"/>\n'
        n = "".join(' <node id="%d" visible="true" version="1" lat="%.7f" lon="%.7f"/>\n' % (i, lat, lon)
                    for i, (lat, lon) in nodes.items())
        return head + n + body + "</osm>\n"
    sq = lambda base, lat, lon, d: {base + k: (lat + dy * d, lon + dx * d)
                                    for k, (dx, dy) in enumerate([(0, 0), (1, 0), (1, 1), (0, 1)])}
    nodes = {}
    nodes.update(sq(1, 65.058, 25.463, 0.0002))
    nodes.update(sq(11, 65.059, 25.465, 0.0004))
    nodes.update(sq(21, 65.05905, 25.46505, 0.0001))
    nodes.update(sq(31, 65.060, 25.467, 0.0001))
    way = lambda i, refs, tags: ' <way id="%d">\n' % i + "".join('  <nd ref="%d"/>\n' % r for r in refs) + \
        "".join('  <tag k="%s" v="%s"/>\n' % kv for kv in tags) + " </way>\n"
    body = way(100, [1, 2, 3, 4, 1], [("building", "yes"), ("height", "12.5 m"), ("name", "Hall")]) + \
        way(101, [11, 12, 13], []) + way(102, [13, 14, 11], []) + way(103, [21, 24, 23, 22, 21], []) + \
        way(104, [31, 32, 33, 34, 31], [("barrier", "wall")]) + way(105, [1, 31], [("highway", "footway")]) + \
        ' <relation id="900">\n  <member type="way" ref="101" role="outer"/>\n' \
        '  <member type="way" ref="102" role="outer"/>\n  <member type="way" ref="103" role="inner"/>\n' \
        '  <tag k="type" v="multipolygon"/>\n  <tag k="building" v="university"/>\n' \
        '  <tag k="building:levels" v="3"/>\n </relation>\n' \
        ' <relation id="901">\n  <member type="way" ref="999" role="outer"/>\n' \
        '  <tag k="type" v="multipolygon"/>\n  <tag k="building" v="yes"/>\n </relation>\n'
    put("site_map_osm", "campus.osm", osm(nodes, body))
    put("site_map_osm", "one_way.osm", osm(sq(1, 41.1530, -8.6230, 0.0001),
                                           way(7, [1, 2, 3, 4, 1], [("building", "house")])))


def tsplib():
    put("tsplib", "five.tsp", "NAME : five\nCOMMENT : seed\nTYPE : TSP\nDIMENSION : 5\nEDGE_WEIGHT_TYPE : EUC_2D\n"
        "NODE_COORD_SECTION\n1 0 0\n2 10 0\n3 10 10\n4 0 10\n5 5.5 5.25\nEOF\n")
    put("tsplib", "twelve.tsp", "NAME: twelve\nTYPE: TSP\nDIMENSION: 12\nEDGE_WEIGHT_TYPE: EUC_2D\n"
        "NODE_COORD_SECTION\n" + "".join("%d %d %d\n" % (i + 1, (i * 37) % 50, (i * 11) % 23) for i in range(12)) +
        "EOF\n")


def uji():
    cols = ["WAP%03d" % i for i in range(1, 6)] + ["LONGITUDE", "LATITUDE", "FLOOR", "BUILDINGID", "SPACEID",
                                                   "RELATIVEPOSITION", "USERID", "PHONEID", "TIMESTAMP"]
    rows = ["100,-75,-80,100,-91,-7541.2643,4864921.9045,2,1,106,2,2,23,1371713733",
            "-60,100,100,-99,100,-7536.6212,4864934.2267,2,1,106,2,2,23,1371713691",
            "100,100,-45,100,100,-7519.1524,4864949.4058,0,0,103,2,11,13,1369909710"]
    text = ",".join(cols) + "\n" + "\n".join(rows) + "\n"
    put("ujiindoorloc", "five_waps.csv", text.replace("\n", "\r\n"))
    put("ujiindoorloc", "five_waps.csv.gz", gzip_bytes(text))


def gzip_bytes(text):
    import gzip
    return gzip.compress(text.encode(), mtime=0)


OBJ = "# seed\nv 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1\nf -4 -2 -1\nf 1 3 4 2\n"
PLY_ASCII = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n" \
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0.5\n0 1 0\n" \
            "3 0 1 2\n4 0 1 2 3\n"


def scene():
    for src in ["examples/campus/scene.json", "examples/quad/scene.json", "test/data/mission_site/scene.json"]:
        copy("scene", src, src.split("/")[-2] + "_scene.json")
    mesh = lambda f: json.dumps({"seed": 3, "ground": {"amplitude": 0.2, "wavelength": 30},
                                 "trees": [{"id": "t", "at": [30, 30], "crown_radius": 2}],
                                 "walls": [{"from": [-10, -10], "to": [-10, 10], "height": 2}],
                                 "vehicles": [{"at": [40, 0], "heading": 30, "size": [4, 2, 1.5]}],
                                 "overhangs": [{"building": "b", "edge": 0, "depth": 2, "column_spacing": 4}],
                                 "meshes": [{"id": "m", "file": f, "offset": [30, 0, 0], "scale": 2,
                                             "heading": 45}],
                                 "access_points": [{"at": [1, 2, 3], "power": -20}],
                                 "generate": {"trees": 2, "vehicles": 1, "walls": 1, "overhangs": 0.5}})
    put("scene", "with_obj.txt", mesh("mesh.obj") + "\n%%MESH%%\n" + OBJ)
    put("scene", "with_ply.txt", mesh("mesh.ply") + "\n%%MESH%%\n" + PLY_ASCII)


def mesh_ply():
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0.5), (0, 1, 0)]
    tris = [(0, 1, 2), (0, 2, 3)]
    head = "ply\nformat binary_little_endian 1.0\ncomment vantage mesh (world frame, metres)\n" \
           "element vertex %d\nproperty float x\nproperty float y\nproperty float z\nelement face %d\n" \
           "property list uchar int vertex_indices\nend_header\n"
    body = b"".join(struct.pack("<3f", *v) for v in verts) + b"".join(struct.pack("<B3i", 3, *t) for t in tris)
    put("mesh_ply", "two_triangles.ply", (head % (4, 2)).encode() + body)
    put("mesh_ply", "empty.ply", (head % (0, 0)).encode())


def checkpoint_state():
    view = {"index": 0, "stage": 1, "target": [5.0, 5.0], "status": "scanned", "attempts": 1, "scan_id": 1,
            "distance_m": 12.5, "position_true": [5.01, 4.99], "position_estimated": [5.0, 5.0], "points": 1000,
            "region": {"true": "B0F1", "correct": True, "probability": 0.9},
            "registration": {"status": "registered", "rmse": 0.01, "inlier_fraction": 0.9},
            "pose_error": {"translation_m": 0.01, "rotation_deg": 0.1},
            "pose_error_initial": {"translation_m": 0.2, "rotation_deg": None}, "coverage_after": 0.5,
            "nbv": None, "map_match": {"rmse_m": 0.02, "strong": True, "accepted": True, "inliers": 90,
                                       "returns": 100}}
    skipped = dict(view, index=1, status="skipped", skip_reason="unreachable", scan_id=None, points=0,
                   registration=None, pose_error=None, pose_error_initial=None, map_match=None, region=None)
    return {"version": 2, "request_key": "seed=1 voxel=0.2 inject=", "phase": "stage2",
            "tour": [[0, 0], [5, 5], [10, 0]], "views_planned": 3, "next_tour": 2, "views": [view, skipped],
            "paths": [{"to_view": 0, "points": [[0, 0], [5, 5]], "status": "arrived", "length_m": 7.07}],
            "obstacles": [{"outline": [[1, 1], [2, 1], [2, 2]], "what": "vehicle", "note": "met"}],
            "injected": [{"at": [3, 3], "heading": 0.5}], "relocalizations": [],
            "pending_registration": [1], "distance_m": 12.5, "stage1_coverage": 0.5, "stop_reason": "",
            "sim": {"x": 5, "y": 5, "heading": 0.1, "time": 30.5, "odometry": [5, 5, 0.1, 12.5, 30.5],
                    "counters": [100, 1, 10, 10, 1], "scan_truth": [[20.0, 5, 5, 1.5, 0, 0, 0.05, 0.99875]]},
            "filter": {"x": 5, "y": 5, "heading": 0.1, "time": 30.5, "covariance": [0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.001],
                       "extra": {"gps_bias": [0, 0]}},
            "times": {"stage1": 10.5, "plan": None}, "faults": {"scanner_fail": 1}}


def checkpoint():
    put("checkpoint", "stage2.json", json.dumps(checkpoint_state()))
    s = checkpoint_state()
    s.update(phase="done", views=[], paths=[], obstacles=[], injected=[], pending_registration=[], next_tour=3)
    put("checkpoint", "done_empty.json", json.dumps(s, indent=1))


def store():
    """Real stores written by `vantage store import` (schema 2, two small scans, one with
    intensity; a mission checkpoint added), shrunk to 512-byte pages (the writer uses
    64 KiB ones; the reader takes any) in journal mode DELETE, so that a seed is a few
    KB. Needs the built CLI: $VANTAGE_CLI or build/cli/vantage."""
    cli = os.environ.get("VANTAGE_CLI", os.path.join(ROOT, "build", "cli", "vantage"))
    if not os.path.exists(cli):
        print("make_seeds: no vantage CLI at %s; scan_store seeds not written" % cli)
        return
    tmp = tempfile.mkdtemp()
    try:
        a, b = os.path.join(tmp, "a.xyz"), os.path.join(tmp, "b.ply")
        with open(a, "w") as f:
            f.write("".join("%g %g %g\n" % (i * 0.5, i % 3, 0.25 * i) for i in range(12)))
        with open(b, "w") as f:
            f.write("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nproperty float intensity\nend_header\n1 2 3 4\n5 6 7 8\n9 10 11 12\n")
        for name, files in [("two_scans", [a, b]), ("one_scan", [a])]:
            path = os.path.join(tmp, name + ".vantage")
            assert os.system("'%s' store import '%s' %s --pose 1,2,0,0,0,0,1 >/dev/null" %
                             (cli, path, " ".join(files))) == 0
            db = sqlite3.connect(path)
            if name == "two_scans":
                db.execute("INSERT INTO checkpoints(key, value, updated_at) VALUES ('mission', ?, 0)",
                           (json.dumps(checkpoint_state()).encode(),))
                db.commit()
            db.execute("PRAGMA journal_mode = DELETE")
            db.execute("PRAGMA page_size = 512")
            db.execute("VACUUM")
            db.close()
            with open(path, "rb") as f:
                put("scan_store", name + ".vantage", f.read())
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    ply_points()
    pcd_points()
    xyz_points()
    maps()
    tsplib()
    uji()
    scene()
    mesh_ply()
    checkpoint()
    store()
    put("specs", "pose", b"\x00" + b"1,2,0.5,0,0,0.7071068,0.7071068")
    put("specs", "from", b"\x01" + b"12.5,-3")
    put("specs", "at", b"\x02" + b"1,2,90")
    put("specs", "inject", b"\x03" + b"scanner-fail=0.2,scanner-timeout=0.05,gps-off=10:20;30.5:40")
    put("specs", "inject_all", b"\x07" + b"gps-off=all")
