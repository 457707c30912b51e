#!/usr/bin/python3
"""Regenerates fixtures/eclipse_*.json from the SlicerRT Eclipse RT structure set.

An explicit developer step (never run by the build or CI): needs Debian's python3-pydicom.
contessa reads RTSTRUCT files itself in a later issue; until then this turns the planning
system's contours into contour stacks (mm, patient coordinates, one slice per plane).

usage: scripts/rtss_to_contours.py ../shared/data/slicerrt-eclipse-prostate/RS.EclipseProstatePhantom.dcm fixtures
"""
import json
import sys
from collections import defaultdict

import pydicom

WANTED = {"Bladder": "eclipse_bladder", "PTV": "eclipse_ptv", "Rectum": "eclipse_rectum",
          "Femoral Head Lt": "eclipse_femoral_head_lt", "Femoral Head RT": "eclipse_femoral_head_rt"}


def main(rtss, outdir):
    ds = pydicom.dcmread(rtss)
    names = {r.ROINumber: r.ROIName for r in ds.StructureSetROISequence}
    for rc in ds.ROIContourSequence:
        name = names[rc.ReferencedROINumber]
        if name not in WANTED:
            continue
        planes = defaultdict(list)
        for c in rc.ContourSequence:
            if c.ContourGeometricType != "CLOSED_PLANAR":
                continue
            d = [float(v) for v in c.ContourData]
            pts = [[round(d[i], 4), round(d[i + 1], 4)] for i in range(0, len(d), 3)]
            planes[round(d[2], 4)].append({"points": pts})
        slices = [{"z": z, "contours": planes[z]} for z in sorted(planes)]
        doc = {"format": "contessa-contours", "version": 1, "units": "mm",
               "source": f"{rtss} ROI '{name}' (SlicerRT test data, MIT)", "slices": slices}
        path = f"{outdir}/{WANTED[name]}.json"
        with open(path, "w") as f:
            json.dump(doc, f, separators=(",", ":"))
            f.write("\n")
        print(path, len(slices), "slices")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
