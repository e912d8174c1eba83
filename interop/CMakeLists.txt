# Other codes' files: LAMMPS (and LIGGGHTS) data files and dumps, plain sphere tables, extended
# XYZ (ASE, OVITO), and
# ParaView's VTK files. Above the DEM (it builds scenes), below the tools.
granmod_library(granmod_interop interop
  src/text_lines.cpp
  src/detect.cpp
  src/lammps_box.cpp
  src/lammps_data.cpp
  src/lammps_dump.cpp
  src/text_table.cpp
  src/extxyz.cpp
  src/force_column.cpp
  src/import.cpp
  src/lammps_deck.cpp
  src/vtk.cpp)
target_link_libraries(granmod_interop PUBLIC granmod::dem granmod::io)
