# sensors: the strain-gauge chain, noise, acquisition formats. Knows forces and
# samples, never grains: it does not link sim.
add_library(sensors signal.cpp strain_gauge.cpp step_analysis.cpp calibration.cpp ring_down.cpp)
target_include_directories(sensors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sensors PUBLIC common lab_formats PkgConfig::FFTW3 PRIVATE Eigen3::Eigen)
