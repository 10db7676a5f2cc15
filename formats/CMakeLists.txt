# formats: the run's files (the acquisition's lab files, checkpoints, run.h5,
# ParaView frames), written from the rig's and the DEM's types; the LVM and
# catman formats themselves are in lab_formats/.
add_library(formats acquisition_files.cpp checkpoint_file.cpp run_archive.cpp vtk_output.cpp)
target_link_libraries(formats PUBLIC lab_formats rig_model sim PRIVATE ${HDF5_CXX_LIBRARIES})
target_include_directories(formats PRIVATE ${HDF5_INCLUDE_DIRS})
