# ParaView Programmable Filter: the exact volume of every cell of epivm's output, as the cell
# array `exact_volume` (Filters > Programmable Filter, paste this into Script, Apply).
# Divergence theorem with each face triangulated about its vertex mean: exactly epivm's volume
# for the default fan output and for `faces: "polygon"` alike. No sum() or max(): the filter's
# namespace replaces them with numpy versions.
from vtkmodules.vtkCommonCore import vtkDoubleArray

grid = self.GetInputDataObject(0, 0)
out = self.GetOutputDataObject(0)
out.ShallowCopy(grid)
volumes = vtkDoubleArray()
volumes.SetName("exact_volume")
for i in range(grid.GetNumberOfCells()):
    cell = grid.GetCell(i)
    volume = 0.0
    for j in range(cell.GetNumberOfFaces()):
        face = cell.GetFace(j).GetPoints()
        n = face.GetNumberOfPoints()
        ps = [face.GetPoint(k) for k in range(n)]
        c = [0.0, 0.0, 0.0]
        for p in ps:
            c = [c[0] + p[0] / n, c[1] + p[1] / n, c[2] + p[2] / n]
        for a, b in zip(ps, ps[1:] + ps[:1]):
            volume += (c[0] * (a[1] * b[2] - a[2] * b[1]) + c[1] * (a[2] * b[0] - a[0] * b[2])
                       + c[2] * (a[0] * b[1] - a[1] * b[0])) / 6.0
    volumes.InsertNextValue(volume)
out.GetCellData().AddArray(volumes)
