# amsys-report: a python3 script (Debian's python3-matplotlib) installed as build/bin/amsys-report,
# and the matrix script that fills the table in docs/control.md.
configure_file(amsys_report.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/amsys-report COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
configure_file(matrix.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/amsys-matrix COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
