#!/usr/bin/env pvpython
"""Volumes of a collection's cells as a ParaView user gets them; prints JSON.

Usage: pvpython check_paraview_volumes.py FILE    (a .pvd or a .series)

Opens FILE with paraview.simple.OpenDataFile (the GUI's reader) and, at every
time step, reports per cell: epivm's `volume` array, `exact_volume` from the
README's Programmable Filter recipe (scripts/paraview_cell_volume.py, run
unchanged), and the `Volume` of ParaView's Cell Size filter, Python
Calculator's volume() and Integrate Variables' total, for the record.
"""

import json
import os
import sys

from paraview import servermanager, simple

from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

# pvpython sends sys.stdout through the VTK output window once it is
# replaced: the JSON goes straight to file descriptor 1.
MESSAGES = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(MESSAGES)
RECIPE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paraview_cell_volume.py")


def cell_array(source, time, name):
    source.UpdatePipeline(time)
    data = servermanager.Fetch(source)
    if data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    array = data.GetCellData().GetArray(name)
    return [array.GetValue(i) for i in range(array.GetNumberOfTuples())]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    reader = simple.OpenDataFile(sys.argv[1])
    with open(RECIPE, encoding="utf-8") as f:
        recipe = simple.ProgrammableFilter(Input=reader, Script=f.read())
    cell_size = simple.CellSize(Input=reader)
    # The reader's arrays are names in the calculator: `volume` is epivm's, so the function is
    # reached through its module.
    calculator = simple.PythonCalculator(
        Input=reader, ArrayAssociation="Cell Data", ArrayName="calculator_volume",
        Expression="__import__('vtkmodules.numpy_interface.algorithms',"
        " fromlist=['volume']).volume(inputs[0])")
    integrate = simple.IntegrateVariables(Input=reader)
    steps = []
    for t in reader.TimestepValues:
        steps.append({
            "time": t,
            "volume": cell_array(reader, t, "volume"),
            "exact_volume": cell_array(recipe, t, "exact_volume"),
            "cell_size_volume": cell_array(cell_size, t, "Volume"),
            "calculator_volume": cell_array(calculator, t, "calculator_volume"),
            "integrated_volume": cell_array(integrate, t, "Volume")[0],
        })
    result = {
        "paraview_version": servermanager.vtkSMProxyManager.GetParaViewSourceVersion(),
        "reader": reader.GetXMLName(),
        "steps": steps,
        "messages": [line for line in MESSAGES.GetOutput().splitlines() if line.strip()],
    }
    os.write(1, (json.dumps(result) + "\n").encode())


if __name__ == "__main__":
    main()
