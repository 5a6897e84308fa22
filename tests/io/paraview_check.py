"""ParaView opens a run: runs tests/io/xdmf_scene.lua with scree, opens the run's .xmf with
ParaView's Xdmf (XDMF 2) reader and with the reader ParaView picks for the file itself, and checks
at every time step what the scene printed: the time, the ball count, the ball attributes, the
clumps, the plane patches and the meshes' triangles, the body's plate moving with the body.

  pvpython --force-offscreen-rendering tests/io/paraview_check.py --scree build/scree [--out DIR]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

from paraview import servermanager
from paraview.simple import OpenDataFile, XDMFReader

BALL_ARRAYS = {"radius", "vel", "spin", "force", "material", "id", "clump"}


def fail(msg):
    print("paraview_check: FAIL: " + msg)
    sys.exit(1)


def blocks(reader, t):
    """The named leaf blocks of the reader's output at time t."""
    reader.UpdatePipeline(t)
    data = servermanager.Fetch(reader)
    out = {}
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        meta = it.GetCurrentMetaData()
        name = meta.Get(data.NAME()) if meta.Has(data.NAME()) else None
        name = re.sub(r"\[\d+\]$", "", name) if name else "block %d" % len(out)
        out[name] = it.GetCurrentDataObject()
        it.GoToNextItem()
    return out


def arrays(block):
    pd = block.GetPointData()
    return {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())}


def mean_z(block):
    pts = block.GetPoints()
    return sum(pts.GetPoint(i)[2] for i in range(pts.GetNumberOfPoints())) / pts.GetNumberOfPoints()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scree", required=True)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if a.out:
        check(a.scree, a.out)
    else:
        with tempfile.TemporaryDirectory(prefix="scree_paraview_") as out:
            check(a.scree, out)


def check(scree, out):
    here = os.path.dirname(os.path.abspath(__file__))
    run = subprocess.run([scree, "run", os.path.join(here, "xdmf_scene.lua"), "--quiet", "--out", out],
                         capture_output=True, text=True)
    if run.returncode != 0:
        fail("scree failed:\n" + run.stdout + run.stderr)
    frames = [dict((k, float(v)) for k, v in re.findall(r"(\w+)=(\S+)", line))
              for line in run.stdout.splitlines() if line.startswith("frame ")]
    xmf = os.path.join(out, "xdmf_scene.xmf")
    if not os.path.isfile(xmf):
        fail("no sidecar %s beside the run file (folder holds %s)" % (xmf, os.listdir(out)))

    # the XDMF 2 reader ("Xdmf Reader" in the GUI): everything, at every step
    r = XDMFReader(FileNames=[xmf])
    r.UpdatePipelineInformation()
    times = list(r.TimestepValues)
    if len(times) != len(frames):
        fail("%d time steps, expected %d" % (len(times), len(frames)))
    z0 = None
    for k, (t, f) in enumerate(zip(times, frames)):
        if abs(t - f["time"]) > 1e-12 * max(1.0, f["time"]):
            fail("step %d at time %r, the frame was written at %r" % (k, t, f["time"]))
        b = blocks(r, t)
        balls = b.get("balls")
        if balls is None:
            fail("step %d has no balls block (blocks: %s)" % (k, sorted(b)))
        if balls.GetNumberOfPoints() != int(f["balls"]):
            fail("step %d: %d balls, expected %d" % (k, balls.GetNumberOfPoints(), int(f["balls"])))
        if not BALL_ARRAYS <= arrays(balls):
            fail("step %d: ball arrays %s lack %s" % (k, sorted(arrays(balls)), sorted(BALL_ARRAYS - arrays(balls))))
        clump = balls.GetPointData().GetArray("clump")
        ids = {int(clump.GetValue(i)) for i in range(clump.GetNumberOfTuples())} - {-1}
        if len(ids) != int(f["clumps"]):
            fail("step %d: balls name %d clumps, expected %d" % (k, len(ids), int(f["clumps"])))
        clumps = b.get("clumps")
        if clumps is None or clumps.GetNumberOfPoints() != int(f["clumps"]) or "orientation" not in arrays(clumps):
            fail("step %d: clumps block missing or wrong (%s)" % (k, clumps))
        planes = b.get("planes")
        if planes is None or planes.GetNumberOfCells() != 2 * int(f["planes"]):
            fail("step %d: plane patches missing or not %d triangles" % (k, 2 * int(f["planes"])))
        meshes = {n: d for n, d in b.items() if n.startswith("mesh_")}
        tris = sorted(d.GetNumberOfCells() for d in meshes.values())
        if tris != [1, 2]:
            fail("step %d: mesh triangles %s, expected [1, 2] (blocks: %s)" % (k, tris, sorted(b)))
        plate = next(d for d in meshes.values() if d.GetNumberOfCells() == 2)
        if plate.GetCell(0).GetNumberOfPoints() != 3:
            fail("step %d: a mesh cell is not a triangle" % k)
        # the plate is posed at this frame: it rises with the body (no rotation: the body is locked)
        z = mean_z(plate)
        if z0 is None:
            z0 = z
        if abs((z - z0) - f["body_z"]) > 1e-9:
            fail("step %d: the plate rose %.9g m, the body %.9g m" % (k, z - z0, f["body_z"]))
        bodies = b.get("bodies")
        if bodies is None or bodies.GetNumberOfPoints() != 1 or abs(bodies.GetPoint(0)[2] - f["body_z"]) > 1e-12:
            fail("step %d: the body's pose is missing or wrong" % k)
        cables = b.get("cables")
        if cables is None or cables.GetNumberOfCells() != 1 or "tension" not in {
                cables.GetCellData().GetArrayName(i) for i in range(cables.GetCellData().GetNumberOfArrays())}:
            fail("step %d: the cable line is missing or has no tension" % k)

    # the reader ParaView picks for a .xmf by itself (the Xdmf3 reader): the same steps and balls
    d = OpenDataFile(xmf)
    d.UpdatePipelineInformation()
    if len(d.TimestepValues) != len(frames):
        fail("%s: %d time steps, expected %d" % (d.GetXMLName(), len(d.TimestepValues), len(frames)))
    last = blocks(d, d.TimestepValues[-1])
    counts = sorted(x.GetNumberOfPoints() for x in last.values())
    if int(frames[-1]["balls"]) not in counts:
        fail("%s: no block of %d points at the last step (%s)" % (d.GetXMLName(), int(frames[-1]["balls"]), counts))
    print("paraview_check: OK: %d time steps, balls %s, mesh triangles %s, plate rose %.4f m (%s and %s)"
          % (len(times), [int(f["balls"]) for f in frames], tris, frames[-1]["body_z"], "XDMFReader", d.GetXMLName()))


if __name__ == "__main__":
    main()
