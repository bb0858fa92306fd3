#!/usr/bin/python3
"""Marching Cubes side by side: homotex (bench_extract), VTK's vtkFlyingEdges3D and vtkMarchingCubes,
and scikit-image's marching_cubes, on the same volume and iso, single-threaded and (where the
library threads) at 2 threads. Best of N runs each. Needs bench/setup-compare.

    /usr/bin/python3 bench/compare_mc.py VOLUME ISO [REPEATS]   (Debian's Python, where the packages are)
"""
import subprocess
import sys
import time
from pathlib import Path

import nibabel
import numpy as np


def best_of(n, fn):
    best, out = float("inf"), None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    path, iso = sys.argv[1], float(sys.argv[2])
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    exe = Path(__file__).resolve().parent.parent / "build" / "bench" / "bench_extract"
    print(subprocess.run([str(exe), path, str(iso), str(repeats)], check=True, capture_output=True, text=True).stdout, end="")

    data = np.asarray(nibabel.load(path).dataobj, dtype=np.float32)
    voxels = data.size

    import vtk
    from vtk.util import numpy_support

    img = vtk.vtkImageData()
    img.SetDimensions(*data.shape)
    arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(data.transpose(2, 1, 0)).ravel(), deep=True)
    img.GetPointData().SetScalars(arr)
    smp = vtk.vtkSMPTools
    for threads in (1, 2):
        smp.Initialize(threads)
        for name, cls in (("vtkFlyingEdges3D", vtk.vtkFlyingEdges3D), ("vtkMarchingCubes", vtk.vtkMarchingCubes)):
            def run():
                f = cls()
                f.SetInputData(img)
                f.SetValue(0, iso)
                f.ComputeNormalsOff()
                f.ComputeGradientsOff()
                f.ComputeScalarsOff()
                f.Update()
                return f.GetOutput().GetNumberOfPolys()
            t, tris = best_of(repeats, run)
            print(f"{name:24s} threads {threads} (SMP {smp.GetBackend()}): {t:.3f} s  {voxels / t / 1e6:.1f} Mvoxels/s  "
                  f"{tris / t / 1e6:.2f} Mtriangles/s  ({tris} triangles, best of {repeats})")

    from skimage import measure
    t, (verts, faces, _, _) = best_of(repeats, lambda: measure.marching_cubes(data, iso))
    print(f"{'skimage marching_cubes':24s} threads 1: {t:.3f} s  {voxels / t / 1e6:.1f} Mvoxels/s  "
          f"{len(faces) / t / 1e6:.2f} Mtriangles/s  ({len(faces)} triangles, best of {repeats})")


if __name__ == "__main__":
    main()
