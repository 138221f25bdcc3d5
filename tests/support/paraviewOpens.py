# pvpython paraviewOpens.py FOLDER: open every VTK file under FOLDER with the reader ParaView picks for
# it (as File > Open does) and print its points and cells. The calling test fails on any error line.
import os
import sys

from paraview.simple import OpenDataFile

folder = sys.argv[1]
opened = failed = 0
for base, _, files in sorted(os.walk(folder)):
    for name in sorted(files):
        if not name.endswith((".vtp", ".vtm", ".pvd")):
            continue
        path = os.path.join(base, name)
        reader = OpenDataFile(path)
        if reader is None:
            print("NOREADER", path)
            failed += 1
            continue
        reader.UpdatePipeline()
        info = reader.GetDataInformation()
        print("OPENED", os.path.relpath(path, folder), info.GetNumberOfPoints(), info.GetNumberOfCells())
        opened += 1
print("SUMMARY opened", opened, "failed", failed)
sys.exit(1 if failed else 0)
