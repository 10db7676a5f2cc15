# formats: every file format in one place. `lab_formats` (LabVIEW .lvm and HBM
# catman CSV) needs only the common basics, so sensors can read lab logs
# without seeing grains; `formats` writes the run's own files (checkpoints,
# run.h5, ParaView frames) from the rig's and the DEM's types.
add_library(lab_formats lvm.cpp catman_csv.cpp)
target_link_libraries(lab_formats PUBLIC common)
add_library(formats checkpoint_file.cpp run_archive.cpp vtk_output.cpp)
target_link_libraries(formats PUBLIC lab_formats rig_model sim PRIVATE ${HDF5_CXX_LIBRARIES})
target_include_directories(formats PRIVATE ${HDF5_INCLUDE_DIRS})
