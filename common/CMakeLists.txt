# common: what every part shares, depending on nothing here. `common` is the
# header-only basics (units and constants, vectors, random streams, the state
# archive); `common_input` the YAML reader every input file's reader uses.
add_library(common INTERFACE)
target_include_directories(common INTERFACE ${PROJECT_SOURCE_DIR})
add_library(common_input yaml_reader.cpp fields.cpp)
target_link_libraries(common_input PUBLIC common yaml-cpp)
