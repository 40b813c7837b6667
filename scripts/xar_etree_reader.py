#!/usr/bin/env python3
"""Read a Choregraphe `.xar` with Python's `xml.etree` and time it.

The Python side of `scripts/xar-parse-compare.sh`: it does the same work as
`stsc::read::xar::read` on a plain timeline (parse the XML, walk every
`ActuatorCurve`, turn each `Key` and its `Tangent`s into numbers, degrees to
radians) and prints the median and spread of several runs as JSON, and the
same for `xml.etree`'s parse alone.
"""

import json
import math
import statistics
import sys
import time
import xml.etree.ElementTree as ET

NS = "{http://www.aldebaran-robotics.com/schema/choregraphe/project.xsd}"


def read(path):
    root = ET.parse(path).getroot()
    curves = []
    for timeline in root.iter(NS + "Timeline"):
        fps = int(timeline.get("fps", "25"))
        # The curves of this timeline only (boxes inside it have their own).
        for curve in timeline.findall(NS + "ActuatorList/" + NS + "ActuatorCurve"):
            scale = math.pi / 180.0 if curve.get("unit", "0") == "0" else 1.0
            keys = []
            for key in curve.findall(NS + "Key"):
                handles = {}
                for tangent in key.findall(NS + "Tangent"):
                    handles[tangent.get("side")] = (
                        tangent.get("interpType"),
                        float(tangent.get("abscissaParam")) / fps,
                        float(tangent.get("ordinateParam")) * scale,
                    )
                keys.append((int(key.get("frame")) / fps, float(key.get("value")) * scale, handles))
            curves.append((curve.get("actuator"), keys))
    return curves


def main():
    path = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        curves = read(path)
        times.append(time.perf_counter() - start)
    # `xml.etree`'s parse alone, nothing done with the tree.
    parse_times = []
    for _ in range(runs):
        start = time.perf_counter()
        ET.parse(path)
        parse_times.append(time.perf_counter() - start)
    keys = sum(len(k) for _, k in curves)
    print(json.dumps({
        "reader": "python xml.etree",
        "python": sys.version.split()[0],
        "curves": len(curves),
        "keys": keys,
        "runs": runs,
        "median_ms": round(statistics.median(times) * 1e3, 2),
        "min_ms": round(min(times) * 1e3, 2),
        "max_ms": round(max(times) * 1e3, 2),
        "parse_median_ms": round(statistics.median(parse_times) * 1e3, 2),
        "parse_min_ms": round(min(parse_times) * 1e3, 2),
        "parse_max_ms": round(max(parse_times) * 1e3, 2),
    }))


if __name__ == "__main__":
    main()
