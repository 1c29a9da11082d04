# Run under ParaView's pvbatch (tests/cli/paraview_check.sh): opens a run's frames.xdmf with both of
# ParaView's XDMF readers and checks, frame by frame, that what ParaView builds is what frames.h5
# holds: one vertex cell per particle with its fields, and every wall by name with its faces, its
# points where the wall stood (R x_body + t of the frame's pose).
import os, re, sys
import h5py, numpy as np
from paraview.simple import XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT
from paraview import servermanager as sm
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet
from vtkmodules.util.numpy_support import vtk_to_numpy

POSITION_TOLERANCE_M = 1e-12   # m: ParaView reads the stored doubles; only R x + t's rounding differs
TIME_TOLERANCE_S = 1e-12       # s: frames.xdmf writes each time to 17 digits, ParaView parses it back

run = os.path.abspath(sys.argv[1])
h = h5py.File(os.path.join(run, "frames.h5"), "r")
frames = [h["frames"][k] for k in sorted(h["frames"].keys())]
walls = [h["walls"][w] for w in sorted(h["walls"].keys())]
names = [w.attrs["name"].decode() if isinstance(w.attrs["name"], bytes) else str(w.attrs["name"]) for w in walls]
path = os.path.join(run, "frames.xdmf")
readers = (("XDMF Reader", XDMFReader(FileNames=[path])), ("Xdmf3ReaderT", Xdmf3ReaderT(FileName=[path])),
           ("Xdmf3ReaderS", Xdmf3ReaderS(FileName=[path])))
for label, reader in readers:
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    assert len(times) == len(frames), (label, len(times), len(frames))
    for k, (t, f) in enumerate(zip(times, frames)):
        assert abs(t - f.attrs["time"]) <= TIME_TOLERANCE_S, (label, k, t, f.attrs["time"])
        reader.UpdatePipeline(t)
        data = sm.Fetch(reader)
        blocks = {}
        it = data.NewIterator()
        it.InitTraversal()
        order = ["particles", *names]
        while not it.IsDoneWithTraversal():
            meta = it.GetCurrentMetaData()
            name = meta.Get(vtkCompositeDataSet.NAME()) if meta is not None else None
            # The XDMF Reader and Xdmf3ReaderT name frame k's blocks "particles[k]", "tank[k]" for
            # k > 0; Xdmf3ReaderS reads a spatial collection as unnamed pieces, in the index's order.
            name = re.sub(r"\[\d+\]$", "", name) if name is not None else order[len(blocks)]
            blocks[name] = it.GetCurrentDataObject()
            it.GoToNextItem()
        assert set(blocks) == {"particles", *names}, (label, k, sorted(blocks))
        p = blocks["particles"]
        n = f["pressure"].shape[0]
        assert p.GetNumberOfPoints() == n and p.GetNumberOfCells() == n, (label, k, p.GetNumberOfPoints(), p.GetNumberOfCells(), n)
        assert np.abs(vtk_to_numpy(p.GetPoints().GetData()) - f["position"][:]).max() <= POSITION_TOLERANCE_M, (label, k)
        assert (vtk_to_numpy(p.GetPointData().GetArray("pressure")) == f["pressure"][:]).all(), (label, k)
        for a in ("velocity", "type", "free_surface"):
            assert p.GetPointData().GetArray(a) is not None, (label, k, a)
        pose = f["wall_pose"][:]
        for w, (wall, name) in enumerate(zip(walls, names)):
            b = blocks[name]
            R, tr = pose[w, :9].reshape(3, 3), pose[w, 9:]
            want = wall["vertices"][:] @ R.T + tr
            got = vtk_to_numpy(b.GetPoints().GetData())
            assert b.GetNumberOfCells() == wall["faces"].shape[0], (label, k, name, b.GetNumberOfCells())
            assert np.abs(got - want).max() <= POSITION_TOLERANCE_M, (label, k, name, np.abs(got - want).max())
    print(f"ok   ParaView {label}: {len(frames)} frames of {n} particles (vertex cells, 4 fields) and walls {names} where they stood")
