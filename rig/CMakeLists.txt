# rig: geometry, load paths and mount dynamics. Reads the DEM wall tallies
# through sim's public types; never particle internals.
add_library(rig_model geometry.cpp mount.cpp sample_store.cpp load_path.cpp acquisition_spec.cpp acquisition_record.cpp acquisition.cpp step_noise.cpp bed_surface.cpp hanging_tube.cpp)
target_include_directories(rig_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rig_model PUBLIC sim sensors lab_formats)
