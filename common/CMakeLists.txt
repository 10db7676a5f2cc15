# common: what every part shares (units and constants, vectors, random
# streams, the state archive, the YAML reader); depends on nothing here.
add_library(common INTERFACE)
target_include_directories(common INTERFACE ${PROJECT_SOURCE_DIR})
