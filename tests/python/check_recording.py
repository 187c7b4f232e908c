"""Reads a hydropos recording with the official Rerun Python SDK (rerun-sdk==0.36.3) and
checks it against the same run's CSV: z, p1 and p2 equal (to the CSV's 13 digits), and the
meshes, transforms, parameter document and quality factors present.

    python tests/python/check_recording.py RUN.rrd RUN.csv

Exit code 0 when every check holds; 1 with the failed check named otherwise.
"""

import csv
import sys

from rerun.experimental import RrdReader


def fail(msg):
    print(f"check_recording: FAILED: {msg}")
    sys.exit(1)


def main(rrd, csv_path):
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    store = RrdReader(rrd).stream().collect()
    df = store.reader(index="sim_time", contents="/signals/**").to_pandas()
    for name in ["z", "p1", "p2"]:
        col = f"/signals/{name}:Scalars:scalars"
        if col not in df.columns:
            fail(f"{col} missing; columns: {list(df.columns)}")
        values = [v[0] for v in df[col] if v is not None and len(v) > 0]
        if len(values) != len(rows):
            fail(f"{col}: {len(values)} values, CSV has {len(rows)} rows")
        for k, (v, r) in enumerate(zip(values, rows)):
            want = float(r[name])
            if abs(v - want) > 1e-11 * abs(want):
                fail(f"{col} row {k}: {v} vs CSV {want}")
    # Meshes and documents are static, transforms and quality factors temporal. Each entity is
    # read on its own: a dense read of everything repeats every static mesh on every row.
    def columns(contents):
        return set(store.reader(index="sim_time", contents=contents).to_pandas().columns)

    for contents, col in [
        ("/scene/piston", "/scene/piston:Mesh3D:vertex_positions"),
        ("/scene/piston", "/scene/piston:Transform3D:translation"),
        ("/scene/oil/chamber1", "/scene/oil/chamber1:Mesh3D:albedo_factor"),
        ("/docs/params", "/docs/params:TextDocument:text"),
        ("/quality/overshoot_pct", "/quality/overshoot_pct:Scalars:scalars"),
    ]:
        if col not in columns(contents):
            fail(f"{col} missing")
    print(f"check_recording: ok ({len(rows)} samples of z, p1, p2 equal to the CSV; meshes, "
          "transforms, parameters and quality factors present)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
