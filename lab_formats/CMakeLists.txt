# lab_formats: the lab's acquisition files, LabVIEW .lvm and HBM catman CSV,
# their readers and writers. A leaf: it needs only the common basics, so the
# gauge chain (sensors) and the rig can read and write lab logs without
# seeing grains or the run's own files.
add_library(lab_formats lvm.cpp catman_csv.cpp)
target_include_directories(lab_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lab_formats PUBLIC common)
