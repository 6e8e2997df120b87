"""Opens a gbm XDMF snapshot with ParaView's XDMF reader and prints what it read.

Usage: pvbatch tests/apps/paraview_open.py SNAPSHOT.xdmf   (or pvpython)

Prints one line of JSON: the number of cells and points of every block ("zones", "cracks"), and
the names of the cell and point arrays.
"""
import json
import sys

from paraview import servermanager
from paraview.simple import XDMFReader

reader = XDMFReader(FileNames=[sys.argv[1]])
reader.UpdatePipeline()
data = servermanager.Fetch(reader)
blocks = {}
if data.IsA("vtkMultiBlockDataSet"):
    for i in range(data.GetNumberOfBlocks()):
        block = data.GetBlock(i)
        name = data.GetMetaData(i).Get(data.NAME()) if data.HasMetaData(i) else str(i)
        blocks[name] = {"cells": block.GetNumberOfCells(), "points": block.GetNumberOfPoints()}
else:
    blocks["zones"] = {"cells": data.GetNumberOfCells(), "points": data.GetNumberOfPoints()}
print(json.dumps({
    "blocks": blocks,
    "cell_arrays": sorted(reader.CellData.keys()),
    "point_arrays": sorted(reader.PointData.keys()),
}))
